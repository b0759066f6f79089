// Refining a batch: the one-call functions and the Refiner that keeps its device and pipelines.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "subdiv/device.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv {

enum class Backend { Vulkan, Cpu };
enum class Precision { F32, F64 };

// How a Refiner finds and drives its device.
struct RefinerOptions {
  Backend backend = Backend::Vulkan;
  std::string device;  // "INDEX" or a name substring; empty: SUBDIV_DEVICE, else the default order
  bool need_float64 = false;     // reject devices without shaderFloat64
  bool validation = false;       // enable VK_LAYER_KHRONOS_validation (throws if it is missing)
  bool sync_validation = false;  // also enable synchronization validation
  // Where the pipeline cache lives; empty: $XDG_CACHE_HOME/subdiv (or ~/.cache/subdiv); "-": none.
  std::string pipeline_cache_dir;
};

// One job's settings.
struct RefineOptions {
  int levels = 1;                             // 0..64; 0 returns the input
  Precision precision = Precision::F32;       // F64 needs shaderFloat64 on Vulkan
  bool all_levels = false;                    // return every level, the input first
  bool allow_non_affine = false;              // accept masks / maps that are not affine
  std::optional<std::uint64_t> memory_limit;  // bytes the job may hold (device and host)
};

// Results: one batch per level returned (only the last unless all_levels).
struct CurveResult {
  std::vector<CurveBatch> levels;
  const CurveBatch& last() const { return levels.back(); }
};
struct PieceResult {
  std::vector<PieceBatch> levels;
  const PieceBatch& last() const { return levels.back(); }
};

// Validation messages (warnings and errors) seen by a Refiner with validation on.
struct ValidationReport {
  int warnings = 0;
  int errors = 0;
  std::vector<std::string> messages;  // the first few, for test output
};

// What a job will do, planned without running it (for `subdiv refine --dry-run`).
struct JobSummary {
  struct Level {
    std::uint64_t points = 0;  // output points (curves) or vertices (pieces x r)
    std::uint64_t pieces = 0;  // IFS only
    std::uint64_t bytes = 0;   // the level's buffer on the device, ghosts and padding
                               // included (on the CPU: the reference's array of doubles)
    std::uint64_t dispatches =
        0;  // compute dispatches that make it (0 for the input and on the CPU)
  };
  std::vector<Level> levels;       // the input first
  std::uint64_t device_bytes = 0;  // everything the job allocates on the device (CPU: in memory)
  std::string device;              // the device it would run on ("CPU reference" on the CPU)
};

// How long one run of a job took on the device.
struct RunTiming {
  double wall_ms = 0;  // from submit to the fence
  double gpu_ms = 0;   // between timestamps around all levels (0 if the queue has none)
};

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
  std::uint64_t device_bytes() const;  // what the job holds on the device

  class Impl;
  explicit PreparedJob(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

// One measured ceiling of the device: what a trivial kernel or a copy reaches, counting the
// bytes read plus the bytes written.
struct DeviceCeiling {
  std::string name;     // "copy_shader_4_vec4_contiguous", "expand_shader", "copy_buffer", ...
  double gbps = 0;      // from the median wall time of the runs
  double gpu_gbps = 0;  // from the median timestamp interval (0 without timestamps)
};

// Keeps a Vulkan device, its pipelines and its pipeline cache across jobs.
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

  // Sets a job up on the device without running it (Vulkan backend; throws on the CPU one).
  PreparedJob prepare(const MaskScheme& scheme, const CurveBatch& curves,
                      const RefineOptions& options = {});
  PreparedJob prepare(const IfsScheme& scheme, const PieceBatch& pieces,
                      const RefineOptions& options = {});
  // Plans a job as refine() would, checks it, and describes it without running it.
  JobSummary summarize(const MaskScheme& scheme, const CurveBatch& curves,
                       const RefineOptions& options = {});
  JobSummary summarize(const IfsScheme& scheme, const PieceBatch& pieces,
                       const RefineOptions& options = {});
  // Measures copy kernels and vkCmdCopyBuffer over a source of `bytes` (Vulkan backend only):
  // the ceilings benchmarks compare kernels with. Each is the median of `runs` after a warm-up.
  std::vector<DeviceCeiling> measure_ceilings(std::uint64_t bytes, int runs);
  // Timing of the last job run through refine() on the Vulkan backend.
  RunTiming last_timing() const;

  Backend backend() const;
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
