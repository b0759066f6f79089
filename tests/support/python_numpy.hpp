// Python with NumPy in a subprocess, for tests that check files against an independent reader.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace subdiv::test {

// The interpreter that has numpy: Debian's /usr/bin/python3 first (a pyenv python3 on PATH may
// lack it), then python3 on PATH. Empty if neither imports numpy.
inline const std::string& numpy_python() {
  static const std::string python = [] {
    for (const char* candidate : {"/usr/bin/python3", "python3"}) {
      const std::string command = std::string(candidate) + " -c 'import numpy' >/dev/null 2>&1";
      if (std::system(command.c_str()) == 0) return std::string(candidate);
    }
    return std::string();
  }();
  return python;
}

struct PythonOutput {
  int status = -1;
  std::string output;  // stdout and stderr together
};

// Runs a Python script in `dir` (fails the test, never skips, when numpy is missing).
inline PythonOutput python_in(const std::filesystem::path& dir, const std::string& script) {
  PythonOutput run;
  const std::string& python = numpy_python();
  if (python.empty()) {
    ADD_FAILURE() << "python3 with numpy is needed (setup.sh installs python3-numpy)";
    return run;
  }
  const std::filesystem::path file = write_file(dir / "script.py", script);
  const std::string command =
      "cd '" + dir.string() + "' && " + python + " '" + file.string() + "' 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) {
    ADD_FAILURE() << "popen failed";
    return run;
  }
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) run.output.append(buffer, n);
  run.status = ::pclose(pipe);
  return run;
}

}  // namespace subdiv::test
