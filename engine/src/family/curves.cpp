#include "family/curves.hpp"

#include <cmath>
#include <string>

#include "family/checks.hpp"
#include "result_range.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

namespace {

constexpr std::uint64_t kDouble = sizeof(double);

std::uint64_t batch_bytes(const CurveBatch& b) {
  return b.coords.size() * kDouble + b.offsets.size() * sizeof(std::size_t) + b.closed.size();
}

void check_batch(const CurveBatch& b) {
  if (b.dim < 1 || b.dim > 4)
    throw InputError("curves: dimension must be 1..4, got " + std::to_string(b.dim));
  if (b.offsets.empty() || b.offsets.front() != 0 || b.offsets.size() != b.closed.size() + 1)
    throw InputError("curves: offsets must start at 0 and hold one entry per curve plus one");
  for (std::size_t c = 0; c < b.curve_count(); ++c)
    if (b.offsets[c + 1] <= b.offsets[c])
      throw InputError("curves[" + std::to_string(c) + "]: a curve needs at least one point");
  if (b.coords.size() != b.point_count() * static_cast<std::size_t>(b.dim))
    throw InputError("curves: " + std::to_string(b.coords.size()) + " coordinates for " +
                     std::to_string(b.point_count()) + " points of dimension " +
                     std::to_string(b.dim));
  check_finite(b.coords, "curves");
}

// The outputs of a job over all its levels (for its kernel choice, which its chunks take).
std::uint64_t outputs_over_levels(const MaskScheme& scheme, const CurveBatch& curves, int levels) {
  double total = 0;  // sizes saturate at 2^62: summed in floating point
  for (int l = 1; l <= levels; ++l) total += Curves::outputs(scheme, curves, l);
  return saturating_u64(total);
}

// The split level's sizes and flags, no coordinates: what chunk_batch plans from.
CurveBatch split_sizes(const CurveStreamPlan& plan, const CurveBatch& input) {
  CurveBatch split;
  split.dim = input.dim;
  split.closed = input.closed;
  split.offsets.assign(1, 0);
  for (std::uint64_t n : plan.split_sizes) split.offsets.push_back(split.offsets.back() + n);
  return split;
}

// The batch a chunk refines, cut from the split level (coordinates included, or only the sizes
// and flags when `with_coords` is false, for measuring).
CurveBatch chunk_batch(const CurveChunk& chunk, const CurveBatch& split, bool with_coords = true) {
  CurveBatch batch;
  batch.dim = split.dim;
  const auto dim = static_cast<std::size_t>(split.dim);
  for (const CurvePart& part : chunk.parts) {
    const auto c = static_cast<std::size_t>(part.curve);
    const std::size_t n = split.curve_size(c);
    const bool closed = split.closed[c] != 0;
    const std::size_t count = part.window ? part.count : n;
    batch.offsets.push_back(batch.offsets.back() + count);
    batch.closed.push_back(part.window ? 0 : static_cast<std::uint8_t>(closed));
    if (!with_coords) continue;
    const std::span<const double> curve = split.curve(c);
    if (!part.window) {
      batch.coords.insert(batch.coords.end(), curve.begin(), curve.end());
      continue;
    }
    // A window's points; a closed curve's wrap around (a true modulo, first may be negative).
    const auto period = static_cast<std::int64_t>(n);
    for (std::size_t i = 0; i < count; ++i) {
      const std::int64_t at = part.first + static_cast<std::int64_t>(i);
      const auto src = static_cast<std::size_t>(((at % period) + period) % period);
      batch.coords.insert(batch.coords.end(),
                          curve.begin() + static_cast<std::ptrdiff_t>(src * dim),
                          curve.begin() + static_cast<std::ptrdiff_t>((src + 1) * dim));
    }
  }
  return batch;
}

}  // namespace

void Curves::check(const Scheme& scheme, const Batch& batch, const RefineOptions& options) {
  check_batch(batch);
  check_input_range(batch, options.precision);
  if (scheme.coefficients.empty()) throw InputError("scheme: the mask is empty");
  check_finite(scheme.coefficients, "scheme.mask");
  if (!options.allow_non_affine && !scheme.is_affine())
    throw InputError("scheme: " + scheme.name +
                     " is not affine (its even and its odd coefficients must each sum to 1); "
                     "use allow_non_affine to refine anyway");
}

void Curves::check_levels_fit(const Scheme& scheme, const Batch& batch, int levels) {
  check_open_curves(scheme, batch, levels);
}

double Curves::outputs(const Scheme& scheme, const Batch& batch, int levels) {
  double outputs = 0;
  for (std::size_t c = 0; c < batch.curve_count(); ++c)
    outputs += static_cast<double>(
        refined_size(batch.curve_size(c), batch.closed[c] != 0, scheme.support(), levels));
  return outputs;
}

std::uint64_t Curves::input_bytes(const Batch& batch) { return batch_bytes(batch); }

PlanOutcome<MaskPlan> Curves::plan(const Scheme& scheme, const Batch& batch, int levels,
                                   Precision precision, const PlanLimits& limits,
                                   const KernelChoice& choice, const KernelPolicy& policy) {
  PlanOutcome<MaskPlan> outcome =
      try_plan_mask(scheme, batch, levels, precision, limits, choice.fuse, policy);
  if (auto* plan = std::get_if<MaskPlan>(&outcome); plan && choice.unroll)
    plan->unrolled = *choice.unroll;
  return outcome;
}

JobSummary::Level Curves::summary_level(const Plan& plan, std::size_t l) {
  const MaskLevelPlan& lp = plan.levels[l];
  return {lp.points, 0, lp.device_points * plan.dim * plan.scalar_bytes, lp.dispatches.size(), 1,
          !lp.stored};
}

JobSummary::Level Curves::stream_level(const Scheme& scheme, const Batch& batch, int l,
                                       std::uint64_t scalar_bytes) {
  std::uint64_t points = 0;
  for (std::size_t c = 0; c < batch.curve_count(); ++c)
    points += refined_size(batch.curve_size(c), batch.closed[c] != 0, scheme.support(), l);
  return {points, 0, points * static_cast<std::uint64_t>(batch.dim) * scalar_bytes, 0, 1};
}

PlanOutcome<CurveStreamPlan> Curves::cut(const Scheme& scheme, const Batch& batch, int levels,
                                         std::uint64_t chunk_points, int step_levels) {
  std::vector<std::uint64_t> sizes(batch.curve_count());
  for (std::size_t c = 0; c < sizes.size(); ++c) sizes[c] = batch.curve_size(c);
  return try_plan_curve_stream(sizes, batch.closed, scheme.support(), levels, chunk_points,
                               step_levels);
}

Curves::Batch Curves::split_shape(const StreamPlan& plan, const Batch& input) {
  return split_sizes(plan, input);
}

std::uint64_t Curves::split_bytes(const StreamPlan&, const Batch& split) {
  return split.offsets.back() * static_cast<std::uint64_t>(split.dim) * kDouble +
         batch_bytes(split);
}

std::uint64_t Curves::plan_host_bytes(const Plan& plan) {
  const auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::uint64_t total = sizeof(Plan) + bytes(plan.closed) + bytes(plan.steps) + bytes(plan.levels);
  for (const MaskStep& step : plan.steps) total += bytes(step.mask);
  for (const MaskLevelPlan& level : plan.levels)
    total += bytes(level.offsets) + bytes(level.starts) + bytes(level.block_base) +
             bytes(level.blocks) + bytes(level.dispatches);
  return total;
}

Curves::Batch Curves::chunk_shape(const StreamPlan&, const Chunk& chunk, const Batch& split) {
  return chunk_batch(chunk, split, false);
}

Curves::Batch Curves::chunk_input(const StreamPlan&, const Chunk& chunk, const Batch& split) {
  return chunk_batch(chunk, split);
}

std::uint64_t Curves::chunk_host_bytes(const StreamPlan&, const Chunk& chunk, const Batch& shape,
                                       int levels) {
  const auto dim = static_cast<std::uint64_t>(shape.dim);
  const std::uint64_t per_curve = sizeof(std::size_t) + 1;
  // The chunk's plan on the host: per level and curve its offsets, start, block base and
  // blocks (4 x 4 bytes), counted twice, and 8 bytes per output block. That is generous (block
  // starts go straight into device or staging memory, which the backend counts), and it keeps
  // the chunk sizes the StreamedMemory tests measured.
  const std::uint64_t plan = chunk.parts.size() * static_cast<std::uint64_t>(levels + 1) * 32 +
                             2 * chunk.produced / 16 * 4;
  return batch_bytes(shape) + plan +
         2 * (chunk.produced * dim * kDouble + chunk.parts.size() * per_curve) +
         shape.point_count() * dim * kDouble;  // the chunk's input, cut from the split level
}

ResultLayout Curves::layout(const StreamPlan& plan, const Batch& input) {
  ResultLayout layout;
  layout.dim = input.dim;
  layout.offsets = plan.offsets;
  layout.points = plan.offsets.back();
  return layout;
}

void Curves::deliver(const Chunk& chunk, const Batch& result, ResultSink& sink) {
  const auto dim = static_cast<std::size_t>(result.dim);
  for (std::size_t i = 0; i < chunk.parts.size(); ++i) {
    const CurvePart& part = chunk.parts[i];
    sink.write(result.curve(i).subspan(part.skip * dim, part.keep * dim));
  }
}

void Curves::shape(Batch& batch, const ResultLayout& layout, const Batch& input) {
  batch.offsets.assign(layout.offsets.begin(), layout.offsets.end());
  batch.closed = input.closed;  // the layout does not carry them
}

bool Curves::fuse(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                  const KernelPolicy& policy, bool repeated, bool on_device) {
  if (!on_device || options.all_levels || options.levels < 2 ||
      mask_fusion_levels(scheme, batch.dim, policy) < 2)
    return false;
  if (policy.force_fuse_masks) return *policy.force_fuse_masks;
  const std::uint64_t outputs = outputs_over_levels(scheme, batch, options.levels);
  if (!unroll_mask_kernel(scheme.support(), outputs, policy)) return false;
  return repeated || outputs >= policy.fuse_masks_from;
}

Curves::KernelTraits Curves::kernel_traits(const Scheme& scheme, const Batch& batch,
                                           const RefineOptions& options,
                                           const KernelPolicy& policy) {
  KernelTraits traits;
  traits.unroll = unroll_mask_kernel(scheme.support(),
                                     outputs_over_levels(scheme, batch, options.levels), policy);
  // Blocks of 24 outputs in 2-D compile dearest of the one-level kernels (docs/memory.md).
  const bool wide =
      batch.dim == 2 && one_level_block(scheme.support(), 2, options.precision) > min_mask_block(2);
  if (wide) traits.unrolled = KernelClass::MaskWide;
  return traits;
}

std::optional<bool> Curves::repeated_unroll(const Scheme& scheme, const Batch& batch,
                                            const RefineOptions& options,
                                            const KernelPolicy& policy) {
  KernelPolicy repeated = policy;
  repeated.unroll_from = policy.repeated_unroll_from;
  return unroll_mask_kernel(scheme.support(), outputs_over_levels(scheme, batch, options.levels),
                            repeated);
}

int Curves::step_levels(const Scheme& scheme, const Batch& batch, bool fuse,
                        const KernelPolicy& policy) {
  return fuse ? mask_fusion_levels(scheme, batch.dim, policy) : 1;
}

std::vector<Curves::Batch> Curves::reference(const Scheme& scheme, const Batch& batch, int levels,
                                             bool all_levels) {
  return reference::refine_curves(scheme, batch, levels, all_levels);
}

}  // namespace subdiv
