// The curve family: batches of open and closed curves refined by a mask (b_m = sum_n s_{m-2n}
// a_n). What it contributes to the shared machinery (family.hpp): level sizes, the device plan
// (plan.hpp), the cut into runs of whole curves and windows with a halo (stream_plan.hpp), its
// kernels and its reference.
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

struct Curves {
  using Scheme = MaskScheme;
  using Batch = CurveBatch;
  using Plan = MaskPlan;
  using StreamPlan = CurveStreamPlan;
  using Chunk = CurveChunk;
  using Result = CurveResult;
  static constexpr const char* kUnit = "points";  // what a stream counts
  static constexpr std::uint64_t kSmallestChunk = 64;

  // The job's scheme and batch, before anything is planned (InputError naming the field).
  static void check(const Scheme& scheme, const Batch& batch, const RefineOptions& options);
  // Whether every curve can be refined `levels` times (an open curve may shrink away).
  static void check_levels_fit(const Scheme& scheme, const Batch& batch, int levels);

  // Points of the last level (sizes saturate at 2^62 a curve: summed in floating point).
  static double outputs(const Scheme& scheme, const Batch& batch, int levels);
  static double output_points(const Scheme& scheme, const Batch& batch, int levels) {
    return outputs(scheme, batch, levels);
  }
  static std::uint64_t input_bytes(const Batch& batch);
  static std::uint64_t unit_scalars(const Batch& batch) {
    return static_cast<std::uint64_t>(batch.dim);
  }
  static std::uint64_t chunk_cap(std::uint64_t max_points, const Batch&) { return max_points; }

  // The device plan, or why it does not fit the limits.
  static PlanOutcome<Plan> plan(const Scheme& scheme, const Batch& batch, int levels,
                                Precision precision, const PlanLimits& limits,
                                const KernelChoice& choice, const KernelPolicy& policy);
  static std::uint64_t device_bytes(const Plan& plan) { return plan.device_bytes; }
  // What a plan takes on the host: its per-curve and per-dispatch tables.
  static std::uint64_t plan_host_bytes(const Plan& plan);
  // What a plan depends on of a batch: its sizes and flags (a chunk's plan is reused for a
  // chunk of the same shape).
  struct ShapeKey {
    int dim = 0;
    std::vector<std::size_t> offsets;
    std::vector<std::uint8_t> closed;
    bool operator==(const ShapeKey&) const = default;
  };
  static ShapeKey shape_key(const Batch& batch) { return {batch.dim, batch.offsets, batch.closed}; }
  // One row of a summary from level `l` of a plan of the job held whole.
  static JobSummary::Level summary_level(const Plan& plan, std::size_t l);
  static std::uint64_t points(const Plan& plan, std::size_t l) { return plan.levels[l].points; }
  // The output points of a job held whole (its one chunk).
  static std::uint64_t last_points(const Plan& plan, const Batch&) {
    return plan.levels.back().points;
  }
  // A row of a streamed job's summary: level `l`'s points, in `scalar_bytes` a coordinate.
  static JobSummary::Level stream_level(const Scheme& scheme, const Batch& batch, int l,
                                        std::uint64_t scalar_bytes);

  // Which jobs may stream: every job but one that returns every level.
  static bool streamable(const RefineOptions& options) { return !options.all_levels; }
  // Streaming (stream_plan.hpp): chunks of at most `chunk_points` outputs.
  static PlanOutcome<StreamPlan> cut(const Scheme& scheme, const Batch& batch, int levels,
                                     std::uint64_t chunk_points, int step_levels);
  static int split_level(const StreamPlan& plan) { return plan.split_level; }
  static std::size_t chunk_count(const StreamPlan& plan) { return plan.chunks.size(); }
  // The split level's sizes and flags, no coordinates (what chunks are measured from), and the
  // bytes it is held in from its run to the last chunk.
  static Batch split_shape(const StreamPlan& plan, const Batch& input);
  static std::uint64_t split_bytes(const StreamPlan& plan, const Batch& split_shape);
  // A chunk's batch: sizes only, or with its coordinates cut from the refined split level.
  static Batch chunk_shape(const StreamPlan& plan, const Chunk& chunk, const Batch& split_shape);
  static Batch chunk_input(const StreamPlan& plan, const Chunk& chunk, const Batch& split);
  // What a chunk holds on the host besides the backend's memory: its input, two results, and
  // its plan's tables.
  static std::uint64_t chunk_host_bytes(const StreamPlan& plan, const Chunk& chunk,
                                        const Batch& shape, int levels);
  // Chunks of the same cost are measured once (windows and runs of curves all differ).
  static bool same_cost(const Chunk&, const Chunk&) { return false; }
  static std::uint64_t chunk_points(const StreamPlan&, const Chunk& chunk, const Batch&) {
    return chunk.produced;
  }
  static ResultLayout layout(const StreamPlan& plan, const Batch& input);
  // Hands a chunk's kept outputs to the sink, in order.
  static void deliver(const Chunk& chunk, const Batch& result, ResultSink& sink);
  // The shape a streamed result announces, given to the batch that collects it.
  static void shape(Batch& batch, const ResultLayout& layout, const Batch& input);

  // The kernels a job would run and which of them it compiles (process_memory.hpp).
  static bool fuse(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                   const KernelPolicy& policy, bool repeated, bool on_device);
  struct KernelTraits {
    bool unroll = false;
    KernelClass unrolled = KernelClass::MaskUnrolled, fused = KernelClass::MaskFused;
    // Two pipelines a step (a batch's, a single curve's); fused: the group's and the rest's.
    PipelineCounts pipelines{2, 2, 4};
    bool can_fuse = true;  // fuse() has said all there is
  };
  static KernelTraits kernel_traits(const Scheme& scheme, const Batch& batch,
                                    const RefineOptions& options, const KernelPolicy& policy);
  // A job prepared to run many times: the unrolled kernel from the policy's threshold for such.
  static std::optional<bool> repeated_unroll(const Scheme& scheme, const Batch& batch,
                                             const RefineOptions& options,
                                             const KernelPolicy& policy);
  // The levels one dispatch makes at most, which a split keeps whole.
  static int step_levels(const Scheme& scheme, const Batch& batch, bool fuse,
                         const KernelPolicy& policy);

  static std::vector<Batch> reference(const Scheme& scheme, const Batch& batch, int levels,
                                      bool all_levels);
};

}  // namespace subdiv
