// Refining a batch: the one-call functions and the Refiner that keeps its device and pipelines.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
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

// What a job will do, planned without running it (for `subdiv refine --dry-run`).
struct JobSummary {
  struct Level {
    std::uint64_t points = 0;  // output points (curves) or vertices (pieces x r)
    std::uint64_t pieces = 0;  // IFS only
    std::uint64_t bytes = 0;   // the level's buffer on the device, ghosts and padding
                               // included (on the CPU: the reference's array of doubles)
    // Compute dispatches that make it (0 for the input and on the CPU); when streamed, those
    // of one chunk (the first, the largest) for the levels past the split.
    std::uint64_t dispatches = 0;
    std::uint64_t chunks = 1;  // chunks that make it, one after another (streamed levels)
    bool fused = false;        // made in one dispatch with a later level: never held
  };
  std::vector<Level> levels;       // the input first
  std::uint64_t device_bytes = 0;  // everything the job allocates on the device (CPU: in memory)
  std::string device;              // the device it would run on ("CPU reference" on the CPU)
  // The kernel its levels run on the device, e.g. "mask_level_f32w" (f32w: float32 moved in
  // 64-bit words, on CPU devices), "ifs_unrolled_f32", "ifs_level_f64"; empty on the CPU and
  // for streamed jobs.
  std::string kernel;
  // Streaming (Refiner::stream): how the job is cut, and the memory it holds at its peak. When
  // streamed, levels past the split list their logical bytes (points x dim x scalar) and
  // device_bytes is the largest of the split level's and the chunks' device jobs.
  std::uint64_t chunks = 1;             // 1: the job runs whole
  int split_level = 0;                  // levels refined whole before the chunks
  std::uint64_t chunk_points = 0;       // the most output points one chunk computes
  std::uint64_t stream_peak_bytes = 0;  // device and host bytes held at once, results included
  // The whole process at its peak: the job's data at once (stream_peak_bytes, or for a job held
  // whole its device memory, its result in doubles and its input) plus the fixed costs: the
  // Vulkan driver (measured when the Refiner made its device) and compiling the kernels
  // `kernels` names (figures measured on lavapipe, docs/memory.md).
  std::uint64_t driver_bytes = 0;
  std::uint64_t compile_bytes = 0;
  std::string kernels;  // "the plain kernel", "the unrolled mask kernel", ...; empty on the CPU
  std::uint64_t process_peak_bytes = 0;
};

// The shape of a job's last level, known before it runs: what a streamed job will deliver.
struct ResultLayout {
  int dim = 2;
  std::uint64_t points = 0;            // points of the last level (pieces x r for IFS)
  std::vector<std::uint64_t> offsets;  // curves: curve c is points offsets[c] .. offsets[c+1]-1
  int tuple_size = 0;                  // IFS: points per piece (0 for curves)
  std::uint64_t pieces = 0;            // IFS: pieces of the last level
  std::uint64_t roots = 0;             // IFS: root pieces (pieces / roots per root)
};

// Where a streamed job delivers its last level: begin() once with the layout, then write() with
// the coordinates (dim per point) of consecutive points, in order, in parts of whole points,
// until layout.points have come. write() runs on a thread of the job's own while the next chunk
// is refined; an exception it throws stops the job and is rethrown by Refiner::stream.
class ResultSink {
 public:
  virtual ~ResultSink() = default;
  virtual void begin(const ResultLayout& layout) = 0;
  virtual void write(std::span<const double> coords) = 0;
  // For progress reports: once with done = 0 right after begin(), then after the writes of
  // each chunk: `done` of `total` chunks.
  virtual void chunk_done(std::uint64_t done, std::uint64_t total) {
    static_cast<void>(done);
    static_cast<void>(total);
  }
};

// How a streamed job was cut (see JobSummary for the plan before it runs).
struct StreamReport {
  std::uint64_t chunks = 0;             // chunks refined one after another
  int split_level = 0;                  // levels refined whole before the chunks
  std::uint64_t peak_chunk_points = 0;  // the most output points one chunk computed
  double wall_ms = 0;                   // the whole job, from the first level to the last write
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
  IndexedPieces indexed() const;       // after run(), for an IFS job prepared with indexed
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
  std::string access;   // of a shader: "vec4", "u64x2" (vec4s as 64-bit words), "dvec4"
  double gbps = 0;      // from the median wall time of the runs
  double gpu_gbps = 0;  // from the median timestamp interval (0 without timestamps)
  std::uint64_t bytes_moved = 0;  // by one run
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
