// cli-refine-small: `subdiv refine` end to end, this program run as a child process, checked
// against the reference and timed with the GPU and with --backend cpu.
#pragma once

#include <string>

#include "bench/cases.hpp"
#include "bench/timing.hpp"

namespace subdiv::host {

// `device`: --device for the child ("" for the default).
void run_cli_case(const BenchCase& c, const std::string& device, CaseResult& r);

}  // namespace subdiv::host
