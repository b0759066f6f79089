// subdiv bench's timing: the machine's ceilings, and the cases prepared, verified and timed
// family by family, their runs taking turns with the bar (the best copy shader).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bench/cases.hpp"
#include "bench/host_ceilings.hpp"
#include "bench/verification.hpp"
#include "commands/commands.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

using BenchClock = std::chrono::steady_clock;

inline double ms_since(BenchClock::time_point start) {
  return std::chrono::duration<double, std::milli>(BenchClock::now() - start).count();
}

inline constexpr std::uint64_t kMiB = std::uint64_t{1} << 20;

struct Spread {
  double median = 0, min = 0, max = 0;
};

Spread spread_of(std::vector<double> values);

// The fastest of a set of ceiling shaders.
struct BestShader {
  std::string name;
  double gbps = 0;                // by GPU time where the device has timestamps
  double wall_gbps = 0;           // by wall time
  std::uint64_t bytes_moved = 0;  // by one run of it
};

struct Ceilings {
  HostCeilings host;
  std::vector<DeviceCeiling> device;
  std::uint64_t bytes = 0;
  BestShader best;       // of every copy and expand shader: the bar cases are held to
  BestShader best_vec4;  // of those that move vec4s as four floats
  // Of the 1:2 expand shaders: the ceiling of a level's shape, which reads half what it writes
  // (the bar's copy reads as much as it writes, so a level's logical bytes count less a store).
  BestShader best_expand;
  bool best_by_gpu = false;
  double copy_buffer_gbps = 0;
};

// The host's memcpy and the device's copy shaders over a source of 128 MiB (--quick) or 512.
Ceilings measure_ceilings(Refiner& refiner, bool quick, int runs);

struct CaseResult {
  const BenchCase* c = nullptr;
  std::string status = "ok";  // "ok", "failed", "skipped", "error"
  std::string reason;
  std::size_t items = 0;
  std::uint64_t points = 0;
  std::uint64_t pieces = 0;  // IFS
  double bytes_moved = 0;
  std::uint64_t device_bytes = 0;
  std::string kernel;  // the device kernel of its levels, as JobSummary::kernel
  int runs = 0;
  Spread wall;
  double gpu_ms = 0;
  std::optional<double> mpts, gbps, ratio_copy, ratio_vec4, ratio_expand, ratio_memcpy, speedup;
  std::optional<double> bar_gbps;     // the best copy shader, run beside the case's family
  std::optional<double> ratio_sweep;  // to the same shader as the sweep measured it
  Verification verification;
  bool timed() const { return status == "ok"; }
};

// Runs cases[first, last), one family or a single case: each prepared and verified, then the
// verified jobs timed together with the bar, then each finished; appends their results. The
// bar, the best copy shader of the sweep, takes turns with the family's jobs, so that each
// case's ratio to it compares runs of the same minutes: the machine's speed drifts by more than
// the targets' margins between the sweep and a case timed minutes later.
void run_cases(Refiner& refiner, const std::vector<const BenchCase*>& cases, std::size_t first,
               std::size_t last, const BenchCommand& command, const Ceilings& ceilings,
               std::optional<PreparedJob>& bar, VerifyMode mode, std::vector<CaseResult>& results);

}  // namespace subdiv::host
