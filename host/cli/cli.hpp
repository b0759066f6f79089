// The subdiv command line: subcommands, options, and errors turned into one line on stderr
// ("subdiv: error: ...") and an exit code (0 ok, 1 check over tolerance, 2 bad input or usage,
// 3 device or run-time failure; 130 / 143 after SIGINT / SIGTERM).
#pragma once

namespace subdiv::host {

int run_cli(int argc, char** argv);

}  // namespace subdiv::host
