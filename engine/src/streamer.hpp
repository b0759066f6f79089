// Running a job in chunks, for every family alike (family.hpp): choosing the chunk size that
// keeps the job within its memory, then refining the split level and every chunk through a
// backend, and handing the kept outputs to the sink in order from a writer thread while the
// next chunk is refined. The CPU reference and the Vulkan backend stream through the same code.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "refusal.hpp"
#include "subdiv/stream.hpp"
#include "subdiv/types.hpp"

namespace subdiv {

// What a job may hold at once, host and device together.
struct StreamMemory {
  std::uint64_t limit = 0;  // bytes
  // Kept free within the limit for what the accounting does not see: the driver's and the
  // allocator's working memory (threads, command buffers, malloc arenas).
  std::uint64_t reserve = 0;
  std::uint64_t held = 0;  // held throughout by the caller (the input, a result)
  // Held throughout by the process when the limit bounds it: the driver and the compiled
  // kernels (process_memory.hpp).
  std::uint64_t fixed = 0;
  std::size_t scalar_bytes = 4;        // of the backend's levels
  std::uint64_t max_chunk_points = 0;  // 0: no cap beyond memory
  bool limited = false;                // `limit` was given (else it is all there is)

  // What the job's data may take.
  std::uint64_t budget() const { return limit - std::min(reserve + fixed, limit); }
};

// What a backend would hold for a batch: the device bytes of its plan, or why it cannot hold it.
struct Measured {
  std::uint64_t bytes = 0;
  std::optional<PlanRefusal> refusal;
  bool fits() const { return !refusal; }
};

// A plan measured for a batch, kept to run that batch: a chunk is planned once.
template <typename F>
struct MeasuredPlan {
  Measured measured;
  std::shared_ptr<const typename F::Plan> plan;  // set when it fits
};

// A family's job as the streamer runs it, on one backend: `measure` plans a batch of `levels`
// levels without running it, within `may_hold` bytes; `refine` puts the last level of a batch
// into `out` (reusing its storage where it can: a stream alternates two result batches, so
// that chunk after chunk neither allocates nor fragments memory), running the plan measured
// for it, or planning it there when none was kept. `step_levels`: the levels one dispatch makes
// at most, which a split keeps whole. Every chunk runs the whole job's kernels.
template <typename F>
struct ChunkRunner {
  using PlanPtr = std::shared_ptr<const typename F::Plan>;
  std::function<MeasuredPlan<F>(const typename F::Batch& batch, int levels, std::uint64_t may_hold)>
      measure;
  std::function<void(const typename F::Batch& batch, int levels, PlanPtr plan,
                     typename F::Batch& out)>
      refine;
  // The host bytes a plan takes while it is kept for its chunk.
  std::function<std::uint64_t(const typename F::Plan& plan)> plan_bytes;
  int step_levels = 1;
};

// The runner of the same job with `levels` levels (its fusion and kernels depend on them), for
// the search of the most levels that fit; empty: the job's own runner.
template <typename F>
using RunnerAt = std::function<ChunkRunner<F>(int levels)>;

// The memory a plan holds at its peak, by the same accounting stream_job checks.
struct StreamPeak {
  std::uint64_t total = 0;   // host and device, the input and results included
  std::uint64_t device = 0;  // the largest backend job (the split level or one chunk)
};

// A stream plan whose every chunk, and the split level, fits `memory`, with its peak; a job
// that fits at once is one chunk. CapacityError when none fits, naming the levels when fewer
// of them would fit ("levels: 40 levels make more than 2^62 pieces; at most 39 fit in 11.8
// GiB").
template <typename F>
struct PlannedStream {
  typename F::StreamPlan plan;
  StreamPeak peak;
  // The plans measured for the split level and for each chunk, kept to run them while they fit
  // in what the peak leaves of the memory (and kKeptPlanBytes); an empty one is planned again
  // when its chunk runs.
  std::shared_ptr<const typename F::Plan> split_plan;
  std::vector<std::shared_ptr<const typename F::Plan>> chunk_plans;
  bool whole() const { return F::chunk_count(plan) <= 1 && F::split_level(plan) == 0; }
};
template <typename F>
PlannedStream<F> plan_stream(const typename F::Scheme& scheme, const typename F::Batch& input,
                             int levels, const StreamMemory& memory, const ChunkRunner<F>& runner,
                             const RunnerAt<F>& runner_at = {});

// The most host memory the measured plans of a stream are kept in for their chunks: beyond it
// (streams of millions of curves), a chunk is planned again when it runs.
constexpr std::uint64_t kKeptPlanBytes = std::uint64_t{64} << 20;

// Runs a planned stream: the split level, then every chunk, the last level to `sink` in order.
// Each kept plan is released once its chunk has run.
template <typename F>
StreamReport run_stream(PlannedStream<F> planned, const typename F::Batch& input, int levels,
                        const ChunkRunner<F>& runner, ResultSink& sink);

}  // namespace subdiv
