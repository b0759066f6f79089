// Streaming: how a job whose output does not fit in memory at once is cut into independent
// chunks that are refined one after another and delivered in output order.
//
// A job of L levels is first refined whole up to a *split level* e (small: its points are at
// most a few per cent of a chunk's output), then every chunk refines a part of level e the
// remaining L - e levels:
// - curves: a chunk is a run of whole curves, or a *window* of one long curve: the points
//   first .. first+count-1 of level e (indices wrap around a closed curve) refined as an open
//   curve, of whose outputs `skip` are dropped and the next `keep` kept. An open refinement keeps
//   exactly the outputs whose mask lies on its points, so a window with a halo of K - 2 points
//   around the outputs it keeps reproduces them: the same sums of the same numbers in the same
//   order, hence bit-identical to the unstreamed job;
// - IFS: a chunk is a run of level-e pieces, whose subtrees are a contiguous run of the output
//   (child j of piece t is piece t*m + j).
// The chunking depends on the sizes alone, so it is planned up front and is the same on every
// backend.
#pragma once

#include <cstdint>
#include <vector>

#include "refusal.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv {

// One curve of a chunk's batch.
struct CurvePart {
  std::uint64_t curve = 0;  // the curve (of the split level and of the result)
  bool window = false;      // a window (an open curve) rather than the whole curve
  std::int64_t first = 0;   // window: its first point, an index of the split level's curve
  std::uint64_t count = 0;  // window: its points
  std::uint64_t skip = 0;   // outputs dropped before the kept ones
  std::uint64_t keep = 0;   // outputs kept: the next points of the result, in order
};

struct CurveChunk {
  std::vector<CurvePart> parts;
  std::uint64_t points = 0;    // outputs it keeps (the sum of keep)
  std::uint64_t produced = 0;  // outputs it computes (kept and dropped)
};

struct CurveStreamPlan {
  int split_level = 0;                     // e: levels refined whole before the chunks
  std::vector<std::uint64_t> split_sizes;  // points per curve at the split level
  std::vector<std::uint64_t> offsets;      // the result's layout: curve c is offsets[c]..[c+1]-1
  std::vector<CurveChunk> chunks;
};

// Plans chunks of at most `chunk_points` outputs (at least 64) for curves of `sizes` points,
// `closed` flags, a mask of `support` K, refined `levels` times; when split, a multiple of
// min(step_levels, levels) levels lie below the split level, so that chunks fuse the same groups of
// levels as the whole job (MaskPlan::steps groups them from the last; `step_levels` is its G).
// Throws InputError when an open curve is too short to refine; refused when `chunk_points` is
// too small to hold the outputs of one point of the deepest split level there can be, or the
// stream would be too large to list (plan_curve_stream: CapacityError).
PlanOutcome<CurveStreamPlan> try_plan_curve_stream(const std::vector<std::uint64_t>& sizes,
                                                   const std::vector<std::uint8_t>& closed,
                                                   int support, int levels,
                                                   std::uint64_t chunk_points, int step_levels = 1);
inline CurveStreamPlan plan_curve_stream(const std::vector<std::uint64_t>& sizes,
                                         const std::vector<std::uint8_t>& closed, int support,
                                         int levels, std::uint64_t chunk_points,
                                         int step_levels = 1) {
  return plan_or_throw(
      try_plan_curve_stream(sizes, closed, support, levels, chunk_points, step_levels));
}

struct PieceChunk {
  std::uint64_t first = 0;  // the first piece of the split level
  std::uint64_t count = 0;  // pieces of the split level
};

struct PieceStreamPlan {
  int split_level = 0;
  std::uint64_t split_pieces = 0;  // pieces at the split level
  std::uint64_t pieces = 0;        // pieces of the result
  std::vector<PieceChunk> chunks;
};

// The most output points a stream plans (2^44: 140 TB of 2-D float32) and the most pieces or
// points of one curve it counts (sizes saturate there).
inline constexpr double kMaxStreamPoints = 17592186044416.0;
inline constexpr std::uint64_t kSaturated = kMaxRefinedSize;

// Plans chunks of at most `chunk_pieces` output pieces for `roots` pieces under `maps` maps
// refined `levels` times. When split, an even number of levels lies below the split level, so
// that a chunk's fused pairs of levels are the whole job's.
PlanOutcome<PieceStreamPlan> try_plan_piece_stream(std::uint64_t roots, int maps, int levels,
                                                   std::uint64_t chunk_pieces);
inline PieceStreamPlan plan_piece_stream(std::uint64_t roots, int maps, int levels,
                                         std::uint64_t chunk_pieces) {
  return plan_or_throw(try_plan_piece_stream(roots, maps, levels, chunk_pieces));
}

}  // namespace subdiv
