#include "stream_plan.hpp"

#include <algorithm>
#include <optional>
#include <string>

#include "subdiv/error.hpp"

namespace subdiv {

namespace {

constexpr double kMaxChunks = 16777216.0;  // 2^24

// floor(a / b) for b > 0 and a of either sign.
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}

std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return -floor_div(-a, b); }

// Levels below the split: as many as `levels` allows while one split-level item expands to at
// most `max_expansion` outputs (growth^below). Returns them and sets `expansion`.
int levels_below_split(int levels, std::uint64_t growth, std::uint64_t max_expansion,
                       std::uint64_t& expansion) {
  int below = 0;
  expansion = 1;
  while (below < levels && growth > 1 && expansion <= max_expansion / growth) {
    expansion *= growth;
    ++below;
  }
  if (growth <= 1) below = levels;
  return below;
}

// Refuses a job whose output or number of chunks is beyond what a plan can list.
std::optional<PlanRefusal> stream_size_refusal(double outputs, std::uint64_t chunk) {
  if (outputs > kMaxStreamPoints)
    return PlanRefusal{
        "the output would have " + std::to_string(outputs) + " points; subdiv streams at most 2^44",
        ~std::uint64_t{0}};
  if (outputs / static_cast<double>(chunk) > kMaxChunks)
    return PlanRefusal{"chunks of " + std::to_string(chunk) + " points would be over 2^24 of them",
                       static_cast<std::uint64_t>(outputs)};
  return std::nullopt;
}

// Windows of one curve, each keeping at most `span` outputs: the outputs [i0, i1) of a curve of
// n points (closed or open) under a mask of support K refined `levels` (>= 1) times.
CurvePart window_part(std::uint64_t curve, std::uint64_t n, bool closed, int support, int levels,
                      std::int64_t i0, std::int64_t i1) {
  const std::int64_t expansion = std::int64_t{1} << levels;  // E = 2^levels
  // Level `levels` output m of an open refinement of points [first, end) is
  // sum over its mask of those points; the first one kept is m = E*first + (K-2)(E-1).
  const std::int64_t halo = static_cast<std::int64_t>(support - 2) * (expansion - 1);
  CurvePart part;
  part.curve = curve;
  part.window = true;
  std::int64_t end = 0;
  if (closed) {
    // Output i of the closed curve is m = i; its points wrap with period n.
    part.first = floor_div(i0 - halo, expansion);
    end = ceil_div(i1, expansion);
  } else {
    // Output i of the open curve is m = i + (K-2)(E-1).
    part.first = floor_div(i0, expansion);
    end = std::min<std::int64_t>(ceil_div(i1 + halo, expansion), static_cast<std::int64_t>(n));
  }
  const std::int64_t origin = closed ? 0 : halo;  // m of output 0
  part.count = static_cast<std::uint64_t>(end - part.first);
  part.skip = static_cast<std::uint64_t>(i0 + origin - (expansion * part.first + halo));
  part.keep = static_cast<std::uint64_t>(i1 - i0);
  return part;
}

}  // namespace

PlanOutcome<CurveStreamPlan> try_plan_curve_stream(const std::vector<std::uint64_t>& sizes,
                                                   const std::vector<std::uint8_t>& closed,
                                                   int support, int levels,
                                                   std::uint64_t chunk_points, int step_levels) {
  if (chunk_points < 64)
    return PlanRefusal{"a chunk must hold at least 64 points, got " + std::to_string(chunk_points),
                       64};
  CurveStreamPlan plan;
  // Only curves too long for one chunk are cut into windows; then one point's outputs stay
  // within 1/32 of a chunk, so that a window's halo wastes little.
  bool windows = false;
  for (std::size_t c = 0; c < sizes.size(); ++c)
    windows |= refined_size(sizes[c], closed[c] != 0, support, levels) > chunk_points;
  std::uint64_t grown = 1;  // 2^below (only windows use it)
  int below = windows ? levels_below_split(levels, 2, chunk_points / 32, grown) : levels;
  // A multiple of G levels below the split (or none above it), so that chunks fuse the same
  // groups of levels as the whole job (MaskPlan::steps groups them from the last). Down, except
  // below G, where windows would then cover no level at all: up to G, whose 2^G <= 16 outputs
  // per point a chunk of at least 64 still holds.
  const int g = std::max(1, std::min(step_levels, levels));
  if (below < levels && below % g != 0) {
    below = below < g ? g : below - below % g;
    grown = std::uint64_t{1} << below;
  }
  plan.split_level = levels - below;
  const auto expansion = static_cast<std::int64_t>(grown);

  // Bounded before anything is built: the plan lists every chunk.
  double outputs_total = 0;
  for (std::size_t c = 0; c < sizes.size(); ++c)
    outputs_total += static_cast<double>(refined_size(sizes[c], closed[c] != 0, support, levels));
  if (auto refusal = stream_size_refusal(outputs_total, chunk_points)) return *refusal;
  plan.offsets.push_back(0);
  for (std::size_t c = 0; c < sizes.size(); ++c) {
    const bool is_closed = closed[c] != 0;
    const std::uint64_t split = refined_size(sizes[c], is_closed, support, plan.split_level);
    plan.split_sizes.push_back(split);
    plan.offsets.push_back(plan.offsets.back() + refined_size(split, is_closed, support, below));
  }

  CurveChunk current;
  const auto close_chunk = [&] {
    if (!current.parts.empty()) plan.chunks.push_back(std::move(current));
    current = CurveChunk{};
  };
  const auto add = [&](const CurvePart& part, std::uint64_t produced) {
    if (!current.parts.empty() && current.produced + produced > chunk_points) close_chunk();
    current.parts.push_back(part);
    current.points += part.keep;
    current.produced += produced;
  };
  for (std::size_t c = 0; c < sizes.size(); ++c) {
    const std::uint64_t outputs = plan.offsets[c + 1] - plan.offsets[c];
    if (outputs <= chunk_points) {
      CurvePart whole;
      whole.curve = c;
      whole.count = plan.split_sizes[c];
      whole.keep = outputs;
      add(whole, outputs);
      continue;
    }
    // A window computes at most 2E outputs it drops (its halo's), so it keeps chunk - 2E, in
    // windows of equal size: none is so short that its points could not be refined (each keeps
    // more than half a chunk, far more than E outputs, so it has more than K - 2 points).
    const auto span = static_cast<std::int64_t>(chunk_points) - 2 * expansion;
    const auto total = static_cast<std::int64_t>(outputs);
    const std::int64_t windows = (total + span - 1) / span;
    const std::int64_t size = total / windows, longer = total % windows;  // no overflow
    const auto start = [&](std::int64_t w) { return w * size + std::min(w, longer); };
    for (std::int64_t w = 0; w < windows; ++w) {
      const std::int64_t i0 = start(w), i1 = start(w + 1);
      const CurvePart part =
          window_part(c, plan.split_sizes[c], closed[c] != 0, support, below, i0, i1);
      const std::uint64_t produced =
          static_cast<std::uint64_t>(expansion) * part.count -
          static_cast<std::uint64_t>(support - 2) * static_cast<std::uint64_t>(expansion - 1);
      add(part, produced);
    }
  }
  close_chunk();
  return plan;
}

PlanOutcome<PieceStreamPlan> try_plan_piece_stream(std::uint64_t roots, int maps, int levels,
                                                   std::uint64_t chunk_pieces) {
  if (chunk_pieces < 1) return PlanRefusal{"a chunk must hold at least one piece", 1};
  const auto m = static_cast<std::uint64_t>(maps);
  PieceStreamPlan plan;
  // The smallest split level whose subtrees fit a chunk: m^(levels - e) <= chunk_pieces.
  std::uint64_t subtree = 1;
  int below = levels_below_split(levels, m, chunk_pieces, subtree);
  // An even number of levels below the split (or none above it), so that chunks fuse the same
  // pairs of levels as the whole job (IfsPlan::two_levels pairs them from the last).
  if (below < levels && below % 2 == 1) {
    --below;
    subtree /= m;
  }
  plan.split_level = levels - below;
  plan.split_pieces = roots;
  for (int l = 0; l < plan.split_level; ++l) {
    if (plan.split_pieces > kSaturated / m)
      return PlanRefusal{"the job has more than 2^62 pieces", kSaturated};
    plan.split_pieces *= m;
  }
  if (plan.split_pieces > kSaturated / subtree)
    return PlanRefusal{"the job has more than 2^62 pieces", kSaturated};
  plan.pieces = plan.split_pieces * subtree;
  if (auto refusal = stream_size_refusal(static_cast<double>(plan.pieces), chunk_pieces))
    return *refusal;
  const std::uint64_t per_chunk = std::max<std::uint64_t>(1, chunk_pieces / subtree);
  for (std::uint64_t first = 0; first < plan.split_pieces; first += per_chunk)
    plan.chunks.push_back({first, std::min(per_chunk, plan.split_pieces - first)});
  return plan;
}

}  // namespace subdiv
