// Shared helpers for the test suite: seeds, random data, the validated GPU refiner, the CLI.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::test {

// A fresh seed per call (or SUBDIV_TEST_SEED if set); log it with SCOPED_TRACE(seed_note(s)).
std::uint64_t fresh_seed();
std::string seed_note(std::uint64_t seed);

// Random curves: sizes in [min_points, max_points], coordinates uniform in centre +- scale.
CurveBatch random_curves(std::mt19937_64& rng, int dim, int count, int min_points, int max_points,
                         double closed_fraction, double centre = 0.0, double scale = 1.0);
// Random root pieces of tuple size r.
PieceBatch random_pieces(std::mt19937_64& rng, int dim, int tuple_size, int count,
                         double centre = 0.0, double scale = 1.0);

// The largest |a - b| over two equally long coordinate arrays (fails the test if sizes differ).
double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b);
double max_abs(const std::vector<double>& a);

// A fixture for GPU tests: Refiners with the Khronos validation layer on (synchronization
// validation too when SUBDIV_SYNC_VALIDATION=1), one per process for each state of the SUBDIV_*
// environment, since a Refiner reads its settings once, when it is made: a test that sets one
// (ScopedEnv) gets a Refiner made with it. Fails, never skips, when no Vulkan device exists.
// After each test, fails if any of them reported a validation warning or error.
class GpuTest : public ::testing::Test {
 protected:
  static Refiner& gpu();
  void SetUp() override;
  void TearDown() override;

 private:
  std::map<std::string, ValidationReport> before_;  // by SUBDIV_* environment
};

// Sets an environment variable for one scope (the limit overrides, SUBDIV_FORCE_STAGING).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value, 1);
  }
  // Restores what the variable was (the ctest variants set some for the whole process).
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// Whether `text` contains `part`, with both shown on failure.
inline ::testing::AssertionResult HasSubstr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// Runs `body`, expects an InputError and returns its message ("" and a failure otherwise).
template <typename Body>
std::string input_error(Body body) {
  try {
    body();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

// Runs the subdiv CLI with the given arguments (no shell), capturing both streams, with
// SUBDIV_VALIDATION=1 (the Khronos validation layer; any message fails the run) unless `env`
// ("NAME=value" entries) says otherwise.
struct CliResult {
  int exit_code = -1;
  std::string out;
  std::string err;
  long peak_rss_kib = 0;  // the process's peak resident memory (getrusage's ru_maxrss)
};
CliResult run_cli(const std::vector<std::string>& args, const std::filesystem::path& cwd = {},
                  const std::vector<std::string>& env = {});

// A new empty folder under the build tree's Testing/tmp, unique per call.
std::filesystem::path temp_dir();
// Writes text to a file (creating folders), returns its path.
std::filesystem::path write_file(const std::filesystem::path& path, const std::string& text);
std::string read_file(const std::filesystem::path& path);
// The names in a folder, sorted (to see that no output or temporary file was left behind).
std::vector<std::string> names_in(const std::filesystem::path& dir);

}  // namespace subdiv::test
