// The piece family: batches of tuples of r points refined by IFS matrices (each piece's m
// children, child j of piece t being piece t*m + j): fractals and Bezier curves split by de
// Casteljau. What it contributes to the shared machinery (family.hpp): level sizes, the device
// plan (plan.hpp), the cut into subtrees (stream_plan.hpp), its kernels and its reference.
#pragma once

#include <cstdint>
#include <vector>

#include "family/family.hpp"
#include "plan.hpp"
#include "process_memory.hpp"
#include "stream_plan.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/scheme.hpp"
#include "subdiv/stream.hpp"
#include "subdiv/summary.hpp"
#include "subdiv/types.hpp"

namespace subdiv {

struct Pieces {
  using Scheme = IfsScheme;
  using Batch = PieceBatch;
  using Plan = IfsPlan;
  using StreamPlan = PieceStreamPlan;
  using Chunk = PieceChunk;
  using Result = PieceResult;
  static constexpr const char* kUnit = "pieces";  // what a stream counts
  static constexpr std::uint64_t kSmallestChunk = 1;

  // The job's scheme and batch, before anything is planned (InputError naming the field).
  static void check(const Scheme& scheme, const Batch& batch, const RefineOptions& options);
  static void check_levels_fit(const Scheme&, const Batch&, int) {}  // every piece can

  // Pieces and points of the last level, in floating point (they grow as m^levels).
  static double outputs(const Scheme& scheme, const Batch& batch, int levels);
  static double output_points(const Scheme& scheme, const Batch& batch, int levels);
  static std::uint64_t input_bytes(const Batch& batch);
  static std::uint64_t unit_scalars(const Batch& batch) {
    return static_cast<std::uint64_t>(batch.tuple_size) * static_cast<std::uint64_t>(batch.dim);
  }
  // A cap on points as a cap on pieces (r points each).
  static std::uint64_t chunk_cap(std::uint64_t max_points, const Batch& batch);

  // The device plan, or why it does not fit the limits.
  static PlanOutcome<Plan> plan(const Scheme& scheme, const Batch& batch, int levels,
                                Precision precision, const PlanLimits& limits,
                                const KernelChoice& choice, const KernelPolicy& policy);
  static std::uint64_t device_bytes(const Plan& plan) { return plan.device_bytes; }
  // What a plan takes on the host: its per-level tables.
  static std::uint64_t plan_host_bytes(const Plan& plan);
  // What a plan depends on of a batch: its shape and how many pieces.
  struct ShapeKey {
    int dim = 0, tuple_size = 0;
    std::size_t scalars = 0;
    bool operator==(const ShapeKey&) const = default;
  };
  static ShapeKey shape_key(const Batch& batch) {
    return {batch.dim, batch.tuple_size, batch.coords.size()};
  }
  // One row of a summary from level `l` of a plan of the job held whole.
  static JobSummary::Level summary_level(const Plan& plan, std::size_t l);
  static std::uint64_t points(const Plan& plan, std::size_t l) {
    return plan.levels[l].pieces * static_cast<std::uint64_t>(plan.levels[l].tuple);
  }
  // The output points of a job held whole (its one chunk), r a piece.
  static std::uint64_t last_points(const Plan& plan, const Batch& batch) {
    return plan.levels.back().pieces * static_cast<std::uint64_t>(batch.tuple_size);
  }
  // A row of a streamed job's summary: level `l`'s pieces, in `scalar_bytes` a coordinate.
  static JobSummary::Level stream_level(const Scheme& scheme, const Batch& batch, int l,
                                        std::uint64_t scalar_bytes);

  // Which jobs may stream: not every level, nor an indexed mesh (held whole).
  static bool streamable(const RefineOptions& options) {
    return !options.all_levels && !options.indexed;
  }
  // Streaming (stream_plan.hpp): chunks of at most `chunk_pieces` output pieces.
  static PlanOutcome<StreamPlan> cut(const Scheme& scheme, const Batch& batch, int levels,
                                     std::uint64_t chunk_pieces, int step_levels);
  static int split_level(const StreamPlan& plan) { return plan.split_level; }
  static std::size_t chunk_count(const StreamPlan& plan) { return plan.chunks.size(); }
  // The split level's shape, no coordinates, and the bytes it is held in from its run to the
  // last chunk.
  static Batch split_shape(const StreamPlan& plan, const Batch& input);
  static std::uint64_t split_bytes(const StreamPlan& plan, const Batch& split_shape);
  // A chunk's batch: its pieces (zeros, for measuring), or cut from the refined split level.
  static Batch chunk_shape(const StreamPlan& plan, const Chunk& chunk, const Batch& split_shape);
  static Batch chunk_input(const StreamPlan& plan, const Chunk& chunk, const Batch& split);
  // What a chunk holds on the host besides the backend's memory: its input and two results.
  static std::uint64_t chunk_host_bytes(const StreamPlan& plan, const Chunk& chunk,
                                        const Batch& shape, int levels);
  // Chunks of as many pieces cost the same: measured once (all chunks but the last are alike).
  static bool same_cost(const Chunk& a, const Chunk& b) { return a.count == b.count; }
  static std::uint64_t chunk_points(const StreamPlan& plan, const Chunk& chunk, const Batch& input);
  static ResultLayout layout(const StreamPlan& plan, const Batch& input);
  // Hands a chunk's pieces to the sink: its subtrees are the next run of the output.
  static void deliver(const Chunk& chunk, const Batch& result, ResultSink& sink);
  // The shape a streamed result announces, given to the batch that collects it.
  static void shape(Batch& batch, const ResultLayout& layout, const Batch& input);

  // The kernels a job would run and which of them it compiles (process_memory.hpp).
  static bool fuse(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                   const KernelPolicy& policy, bool repeated, bool on_device);
  struct KernelTraits {
    bool unroll = false;
    KernelClass unrolled = KernelClass::IfsUnrolled, fused = KernelClass::IfsFused;
    // The level's pipeline; unrolled, a large last level's too (whole lines); fused, a pair's.
    PipelineCounts pipelines{1, 2, 3};
    bool can_fuse = false;  // the scheme's two-level form fits the unrolled kernel
  };
  static KernelTraits kernel_traits(const Scheme& scheme, const Batch& batch,
                                    const RefineOptions& options, const KernelPolicy& policy);
  // A job prepared to run many times: the plan's own choice (the unrolled kernel where it fits).
  static std::optional<bool> repeated_unroll(const Scheme&, const Batch&, const RefineOptions&,
                                             const KernelPolicy&) {
    return std::nullopt;
  }
  // The levels one dispatch makes at most (1, or 2 for fused pairs; streams below a split keep an
  // even number of levels on their own, plan_piece_stream).
  static int step_levels(const Scheme& scheme, const Batch& batch, bool fuse,
                         const KernelPolicy& policy);

  static std::vector<Batch> reference(const Scheme& scheme, const Batch& batch, int levels,
                                      bool all_levels);
};

}  // namespace subdiv
