// Errors the CLI raises itself, in the engine's error kinds so that one mapping gives exit codes.
#pragma once

#include <string>

#include "subdiv/error.hpp"

namespace subdiv::host {

// A run-time failure outside the device (a write that failed, a missing examples folder): exit 3.
class RunTimeError : public Error {
 public:
  explicit RunTimeError(const std::string& message) : Error(ErrorKind::Device, message) {}
};

// The exit codes of the subdiv program.
namespace exit_code {
inline constexpr int ok = 0;
inline constexpr int over_tolerance = 1;
inline constexpr int bad_input = 2;
inline constexpr int runtime_failure = 3;
}  // namespace exit_code

// The exit code for an engine or CLI error kind.
inline int exit_code_for(ErrorKind kind) {
  return kind == ErrorKind::InvalidInput ? exit_code::bad_input : exit_code::runtime_failure;
}

}  // namespace subdiv::host
