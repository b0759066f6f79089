// The vocabulary of a job: which backend and precision, the options of a Refiner and of one
// job, and what a job returns.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "subdiv/geometry.hpp"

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
  // Streaming: memory_limit bounds the whole process (the CLI's --memory-limit), so the Vulkan
  // driver's base and the peak of compiling the job's pipelines count against it before the
  // data, and cheaper kernels (no fused levels, the plain kernel) are chosen where those fit
  // better; CapacityError when even they leave no room (docs/memory.md).
  bool limit_covers_process = false;
  // IFS: the last level as an indexed mesh (Refiner::refine_indexed, PreparedJob::indexed).
  bool indexed = false;
  // Streaming only: the most output points one chunk may hold (0: as many as memory allows).
  std::uint64_t max_chunk_points = 0;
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

// How long one run of a job took on the device.
struct RunTiming {
  double wall_ms = 0;  // from submit to the fence
  double gpu_ms = 0;   // between timestamps around all levels (0 if the queue has none)
};

}  // namespace subdiv
