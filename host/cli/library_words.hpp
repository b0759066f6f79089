// The library's messages name its options in its own words (allow_non_affine, Backend::Cpu,
// memory_limit, Precision::F32); the command line says them as its flags.
#pragma once

#include <string>

namespace subdiv::host {

// `message` with each of the library's option words replaced by the flag that sets it.
std::string in_cli_words(std::string message);

}  // namespace subdiv::host
