// Running a job in chunks (stream_plan.hpp): choosing the chunk size that keeps the job within
// its memory, then refining the split level and every chunk through a backend, and handing the
// kept outputs to the sink in order from a writer thread while the next chunk is refined.
// Backends enter as two functions, so that the CPU reference and the Vulkan backend stream
// through the same code.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>

#include "stream_plan.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/scheme.hpp"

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

// A backend seen by the streamer: `refine` puts the last of `levels` levels of a batch into
// `out` (reusing its storage where it can: a stream alternates two result batches, so that
// chunk after chunk neither allocates nor fragments memory); `measure` plans the same without
// running and returns the bytes the backend would hold for it, throwing CapacityError when that
// exceeds `may_hold` or a device limit.
// `group`: the levels one dispatch of a mask job makes at most (mask_fusion_levels when the job
// fuses levels, else 1), which a split keeps whole (plan_curve_stream).
template <typename Batch>
struct StreamBackend {
  std::function<void(const Batch& batch, int levels, Batch& out)> refine;
  std::function<std::uint64_t(const Batch& batch, int levels, std::uint64_t may_hold)> measure;
  int group = 1;
};

// A plan whose every chunk, and the split level, fits `memory`; CapacityError when none does,
// which names the levels when fewer of them would fit ("levels: 40 levels make more than 2^62
// pieces; at most 39 fit in 11.8 GiB"). `backend_at(l)`: the backend of the same job with l
// levels (its fusion and kernels depend on them), for that search; empty: `backend`.
template <typename Batch>
using BackendAt = std::function<StreamBackend<Batch>(int levels)>;
CurveStreamPlan plan_curve_job(const MaskScheme& scheme, const CurveBatch& input, int levels,
                               const StreamMemory& memory, const StreamBackend<CurveBatch>& backend,
                               const BackendAt<CurveBatch>& backend_at = {});
PieceStreamPlan plan_piece_job(const IfsScheme& scheme, const PieceBatch& input, int levels,
                               const StreamMemory& memory, const StreamBackend<PieceBatch>& backend,
                               const BackendAt<PieceBatch>& backend_at = {});

// The memory a plan holds at its peak, by the same accounting plan_*_job checks.
struct StreamPeak {
  std::uint64_t total = 0;   // host and device, the input and results included
  std::uint64_t device = 0;  // the largest backend job (the split level or one chunk)
};
StreamPeak stream_peak(const CurveStreamPlan& plan, const CurveBatch& input, int levels,
                       const StreamMemory& memory, const StreamBackend<CurveBatch>& backend);
StreamPeak stream_peak(const PieceStreamPlan& plan, const PieceBatch& input, int levels,
                       const StreamMemory& memory, const StreamBackend<PieceBatch>& backend);

StreamReport run_curve_stream(const CurveStreamPlan& plan, const CurveBatch& input, int levels,
                              const StreamBackend<CurveBatch>& backend, ResultSink& sink);
StreamReport run_piece_stream(const PieceStreamPlan& plan, const PieceBatch& input, int levels,
                              const StreamBackend<PieceBatch>& backend, ResultSink& sink);

// The split level's sizes and flags, no coordinates: what chunk_batch plans from.
CurveBatch split_sizes(const CurveStreamPlan& plan, const CurveBatch& input);

// The batch a chunk refines, cut from the split level (coordinates included, or only the sizes
// and flags when `with_coords` is false, for planning).
CurveBatch chunk_batch(const CurveChunk& chunk, const CurveBatch& split, bool with_coords = true);

}  // namespace subdiv
