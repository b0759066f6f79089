// Refining a batch: the one-call functions and the Refiner that keeps its device and pipelines.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "subdiv/ceilings.hpp"
#include "subdiv/device.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/scheme.hpp"
#include "subdiv/stream.hpp"
#include "subdiv/summary.hpp"
#include "subdiv/types.hpp"

namespace subdiv {

// A job set up on the device once (plan, buffers, the recorded command buffer) that can be run
// any number of times, e.g. by benchmarks. Made by Refiner::prepare (Vulkan backend only).
class PreparedJob {
 public:
  PreparedJob(PreparedJob&&) noexcept;
  PreparedJob& operator=(PreparedJob&&) noexcept;
  ~PreparedJob();

  RunTiming run();
  CurveResult curves() const;          // after run(), for a mask job: the returned levels
  PieceResult pieces() const;          // after run(), for an IFS job
  IndexedPieces indexed() const;       // after run(), for an IFS job prepared with indexed
  std::uint64_t device_bytes() const;  // what the job holds on the device

  class Impl;
  explicit PreparedJob(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

// Keeps a Vulkan device, its pipelines and its pipeline cache across jobs. It reads the SUBDIV_*
// environment variables once, when it is made (docs/settings.md).
class Refiner {
 public:
  explicit Refiner(const RefinerOptions& options = {});
  ~Refiner();
  Refiner(Refiner&&) noexcept;
  Refiner& operator=(Refiner&&) noexcept;
  Refiner(const Refiner&) = delete;
  Refiner& operator=(const Refiner&) = delete;

  CurveResult refine(const MaskScheme& scheme, const CurveBatch& curves,
                     const RefineOptions& options = {});
  PieceResult refine(const IfsScheme& scheme, const PieceBatch& pieces,
                     const RefineOptions& options = {});

  // The last level as an indexed mesh: per parent piece its p distinct new points, with the
  // pieces as indices into them (fewer points than m*r per parent, e.g. 9 instead of 12 for the
  // four maps with thirds). Levels >= 1. On Vulkan the scheme must fit the unrolled kernel
  // (p*r <= 64 weights, m*r <= 64 slots); held whole (not streamed).
  IndexedPieces refine_indexed(const IfsScheme& scheme, const PieceBatch& pieces,
                               const RefineOptions& options = {});

  // Refines a job of any size with bounded memory: cut into chunks (windows of curves with a
  // halo, IFS subtrees) when it does not fit the device or options.memory_limit at once, each
  // refined in turn while the previous one is written; the last level goes to `sink` in order,
  // bit-identical to refine()'s. Throws CapacityError up front when not even one chunk fits.
  StreamReport stream(const MaskScheme& scheme, const CurveBatch& curves,
                      const RefineOptions& options, ResultSink& sink);
  StreamReport stream(const IfsScheme& scheme, const PieceBatch& pieces,
                      const RefineOptions& options, ResultSink& sink);

  // Sets a job up on the device without running it (Vulkan backend; throws on the CPU one).
  PreparedJob prepare(const MaskScheme& scheme, const CurveBatch& curves,
                      const RefineOptions& options = {});
  PreparedJob prepare(const IfsScheme& scheme, const PieceBatch& pieces,
                      const RefineOptions& options = {});
  // Plans a job as stream() would, checks it, and describes it without running it.
  JobSummary summarize(const MaskScheme& scheme, const CurveBatch& curves,
                       const RefineOptions& options = {});
  JobSummary summarize(const IfsScheme& scheme, const PieceBatch& pieces,
                       const RefineOptions& options = {});
  // Measures copy kernels and vkCmdCopyBuffer over a source of `bytes` (Vulkan backend only):
  // the ceilings benchmarks compare kernels with. A warm-up run of each, then `runs` rounds of
  // one run of each (a drift of the machine's speed affects all alike); each is the median.
  std::vector<DeviceCeiling> measure_ceilings(std::uint64_t bytes, int runs);
  // One shader of those ceilings, by name, over a source of `bytes`, as a job of its own (no
  // output to read): run beside other jobs, round by round, it is the bar at the same moment.
  PreparedJob prepare_ceiling(const std::string& name, std::uint64_t bytes);
  // Timing of the last job run through refine() on the Vulkan backend.
  RunTiming last_timing() const;

  Backend backend() const;
  // The kernel variants jobs run with, in one line, and whether they come from wisdom (its
  // file) or the built-in defaults (subdiv/tune.hpp); "" on the CPU.
  std::string kernel_policy() const;
  // The device jobs run on (Vulkan backend only).
  const DeviceInfo* device() const;
  ValidationReport validation_report() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// One-off use: creates a Refiner, runs one job, releases everything.
CurveResult refine(const MaskScheme& scheme, const CurveBatch& curves,
                   const RefineOptions& options = {}, const RefinerOptions& refiner = {});
PieceResult refine(const IfsScheme& scheme, const PieceBatch& pieces,
                   const RefineOptions& options = {}, const RefinerOptions& refiner = {});

// The library's version, e.g. "0.1.0".
const char* version();

}  // namespace subdiv
