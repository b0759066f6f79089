// What the parts of test_cli (test_cli.<topic>.cpp, one executable) share.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace subdiv::test {

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A 1-D open or closed curve spec of the given points.
inline std::string curve_spec(const std::string& scheme, const std::string& points, bool closed,
                              int levels) {
  return R"({"scheme": )" + scheme + R"(, "levels": )" + std::to_string(levels) +
         R"(, "curves": [{"closed": )" + (closed ? "true" : "false") + R"(, "points": )" + points +
         "}]}";
}

inline const char* const kCubic = R"({"type": "bspline", "degree": 3})";

// Starts the CLI without waiting for it; returns its pid. `env`: NAME=VALUE settings added.
inline pid_t spawn_cli(const std::vector<std::string>& args, const std::filesystem::path& cwd,
                       std::vector<std::string> env = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    for (std::string& setting : env) ::putenv(setting.data());
    std::vector<std::string> copy = args;
    std::string program = SUBDIV_CLI;
    std::vector<char*> argv{program.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace subdiv::test
