// The subcommands of the subdiv program, each given its parsed options. They return the exit
// code and throw subdiv::Error (mapped to exit codes by the caller) on failure.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "cli/host_settings.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

// Settings shared by the commands that run jobs.
struct EngineSettings {
  Backend backend = Backend::Vulkan;
  Precision precision = Precision::F32;
  std::string device;        // --device: index or name substring; empty: default choice
  std::string memory_limit;  // --memory-limit text; empty: the default
};

RefinerOptions refiner_options(const EngineSettings& settings);
// A Refiner for the settings; a Vulkan start-up failure says that --backend cpu needs no Vulkan.
Refiner make_refiner(const EngineSettings& settings);
const char* precision_name(Precision precision);
// Throws DeviceError when the Vulkan validation layer (SUBDIV_VALIDATION=1) reported a warning
// or an error during the refiner's jobs: a validated run only succeeds when it is clean.
void check_validation(const Refiner& refiner);
// The chunk size streamed jobs get by default: 2^20 output points on CPU devices (lavapipe)
// and the CPU reference, where chunks that stay in cache stream fastest, and
// 2^26 on GPUs, where a chunk must be large to amortise its submit.
std::uint64_t default_chunk_points(const Refiner& refiner);
// "llvmpipe (LLVM 15.0.6, 256 bits) [cpu]" or "the CPU reference (double precision)".
std::string describe_backend(const Refiner& refiner);

struct RefineCommand {
  std::string spec;
  std::string output;
  std::optional<int> levels;
  std::optional<std::string> format;
  bool allow_non_affine = false;
  bool all_levels = false;
  bool dry_run = false;  // print the plan, run nothing, write nothing
  bool quiet = false;    // no progress line on stderr
  bool indexed = false;  // IFS to PLY: an indexed mesh (each parent's distinct points once)
  // The most output points one chunk of a streamed job holds (see README, streaming); empty:
  // default_chunk_points() of the device.
  std::optional<std::uint64_t> chunk_points;
  EngineSettings engine;
  HostSettings host;  // the CLI's environment variables, read once by run_cli
};
// Refines and writes the output; with dry_run prints the plan to `out` instead.
int run_refine(const RefineCommand& command, std::FILE* out = stdout);

struct CheckCommand {
  std::string spec;
  std::optional<int> levels;
  bool allow_non_affine = false;
  EngineSettings engine;  // the backend is ignored: check runs both
};
// Prints the per-level table to `out`; returns 1 when any level is over its tolerance.
int run_check(const CheckCommand& command, std::FILE* out);

// Prints every Vulkan device and its key limits.
int run_devices(std::FILE* out);

struct DemoCommand {
  std::string examples;  // --examples: the folder of specs; empty: found next to the program
  std::string out_dir = "out";
  EngineSettings engine;
};
// `program` is argv[0], a fallback for finding the executable.
int run_demo(const DemoCommand& command, const char* program, std::FILE* out);

struct BenchCommand {
  bool quick = false;              // --quick: a handful of smaller cases, smaller ceilings
  std::vector<std::string> cases;  // --case: names or glob patterns; empty: the default set
  bool list = false;               // --list: print the case names and exit
  std::string json;                // --json: also write every number to this file
  std::string device;              // --device
  int runs = 5;                    // --runs: timed runs per case after the warm-up
  std::string verify = "auto";     // --verify: auto, full or sample
};
// Measures the ceilings, then every selected case; prints one table to `out`. Returns 1 when a
// case failed its check against the CPU reference, 3 when one hit a device error.
int run_bench(const BenchCommand& command, std::FILE* out);

struct TuneCommand {
  std::string device;  // --device
};
// Measures the kernel variants the device offers and keeps the fastest as wisdom beside the
// pipeline cache (subdiv/tune.hpp); prints what it measured.
int run_tune(const TuneCommand& command, std::FILE* out);

}  // namespace subdiv::host
