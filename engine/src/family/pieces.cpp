#include "family/pieces.hpp"

#include <string>

#include "family/checks.hpp"
#include "result_range.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

namespace {

constexpr std::uint64_t kDouble = sizeof(double);

std::uint64_t piece_bytes(const PieceBatch& b) {
  return static_cast<std::uint64_t>(b.tuple_size) * static_cast<std::uint64_t>(b.dim) * kDouble;
}

void check_batch(const IfsScheme& scheme, const PieceBatch& b) {
  if (b.dim < 1 || b.dim > 4)
    throw InputError("pieces: dimension must be 1..4, got " + std::to_string(b.dim));
  if (b.tuple_size != scheme.tuple_size)
    throw InputError("pieces: the scheme takes tuples of " + std::to_string(scheme.tuple_size) +
                     " points, the pieces have " + std::to_string(b.tuple_size));
  if (b.coords.size() % (static_cast<std::size_t>(b.tuple_size) * b.dim) != 0)
    throw InputError("pieces: the coordinates do not make whole pieces");
  check_finite(b.coords, "pieces");
}

std::uint64_t subtree(const PieceStreamPlan& plan) {
  return plan.split_pieces > 0 ? plan.pieces / plan.split_pieces : 1;
}

}  // namespace

void Pieces::check(const Scheme& scheme, const Batch& batch, const RefineOptions& options) {
  if (options.indexed && options.all_levels)
    throw InputError("indexed: an indexed mesh holds the last level only, not all levels");
  scheme.validate();
  check_batch(scheme, batch);
  check_input_range(batch, options.precision);
  if (!options.allow_non_affine && !scheme.is_affine())
    throw InputError("scheme: " + scheme.name +
                     " is not affine (every row must sum to 1); use allow_non_affine to "
                     "refine anyway");
}

double Pieces::outputs(const Scheme& scheme, const Batch& batch, int levels) {
  double total = static_cast<double>(batch.piece_count());
  for (int l = 0; l < levels; ++l) total *= scheme.map_count();
  return total;
}

double Pieces::output_points(const Scheme& scheme, const Batch& batch, int levels) {
  double points = static_cast<double>(batch.coords.size()) / batch.dim;
  for (int l = 0; l < levels; ++l) points *= scheme.map_count();
  return points;
}

std::uint64_t Pieces::input_bytes(const Batch& batch) { return batch.coords.size() * kDouble; }

std::uint64_t Pieces::chunk_cap(std::uint64_t max_points, const Batch& batch) {
  if (max_points == 0) return 0;
  return std::max<std::uint64_t>(1, max_points / static_cast<std::uint64_t>(batch.tuple_size));
}

PlanOutcome<IfsPlan> Pieces::plan(const Scheme& scheme, const Batch& batch, int levels,
                                  Precision precision, const PlanLimits& limits,
                                  const KernelChoice& choice, const KernelPolicy& policy) {
  // Pairs of levels fuse where the two-level scheme fits the unrolled kernel (never when every
  // level is returned: each must exist).
  std::optional<IfsScheme> two;
  if (choice.fuse && !choice.all_levels && levels >= 2) two = fusable_two_levels(scheme, policy);
  return try_plan_ifs(scheme, batch, levels, precision, limits, choice.indexed,
                      two ? &*two : nullptr, choice.unroll.value_or(true));
}

JobSummary::Level Pieces::summary_level(const Plan& plan, std::size_t l) {
  const IfsLevelPlan& lp = plan.levels[l];
  return {points(plan, l),      lp.pieces, lp.stored ? lp.device_scalars * plan.scalar_bytes : 0,
          lp.dispatches.size(), 1,         !lp.stored};
}

JobSummary::Level Pieces::stream_level(const Scheme& scheme, const Batch& batch, int l,
                                       std::uint64_t scalar_bytes) {
  std::uint64_t pieces = batch.piece_count();
  for (int i = 0; i < l; ++i) pieces *= static_cast<std::uint64_t>(scheme.map_count());
  const auto r = static_cast<std::uint64_t>(batch.tuple_size);
  return {pieces * r, pieces, pieces * r * static_cast<std::uint64_t>(batch.dim) * scalar_bytes, 0,
          1};
}

PlanOutcome<PieceStreamPlan> Pieces::cut(const Scheme& scheme, const Batch& batch, int levels,
                                         std::uint64_t chunk_pieces, int) {
  return try_plan_piece_stream(batch.piece_count(), scheme.map_count(), levels, chunk_pieces);
}

Pieces::Batch Pieces::split_shape(const StreamPlan&, const Batch& input) {
  PieceBatch shape;
  shape.dim = input.dim;
  shape.tuple_size = input.tuple_size;
  return shape;
}

std::uint64_t Pieces::split_bytes(const StreamPlan& plan, const Batch& split) {
  return plan.split_pieces * piece_bytes(split);
}

Pieces::Batch Pieces::chunk_shape(const StreamPlan&, const Chunk& chunk, const Batch& split) {
  PieceBatch batch = split;
  batch.coords.assign(chunk.count * static_cast<std::uint64_t>(split.tuple_size) *
                          static_cast<std::uint64_t>(split.dim),
                      0.0);
  return batch;
}

Pieces::Batch Pieces::chunk_input(const StreamPlan&, const Chunk& chunk, const Batch& split) {
  PieceBatch batch;
  batch.dim = split.dim;
  batch.tuple_size = split.tuple_size;
  const std::size_t scalars = static_cast<std::size_t>(split.tuple_size) * split.dim;
  batch.coords.assign(
      split.coords.begin() + static_cast<std::ptrdiff_t>(chunk.first * scalars),
      split.coords.begin() + static_cast<std::ptrdiff_t>((chunk.first + chunk.count) * scalars));
  return batch;
}

std::uint64_t Pieces::plan_host_bytes(const Plan& plan) {
  const auto bytes = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  std::uint64_t total = sizeof(Plan) + bytes(plan.levels) + bytes(plan.slots);
  for (const IfsLevelPlan& level : plan.levels) total += bytes(level.dispatches);
  return total;
}

std::uint64_t Pieces::chunk_host_bytes(const StreamPlan& plan, const Chunk& chunk,
                                       const Batch& shape, int) {
  return chunk.count * piece_bytes(shape) + 2 * chunk.count * subtree(plan) * piece_bytes(shape);
}

std::uint64_t Pieces::chunk_points(const StreamPlan& plan, const Chunk& chunk, const Batch& input) {
  return chunk.count * subtree(plan) * static_cast<std::uint64_t>(input.tuple_size);
}

ResultLayout Pieces::layout(const StreamPlan& plan, const Batch& input) {
  ResultLayout layout;
  layout.dim = input.dim;
  layout.tuple_size = input.tuple_size;
  layout.pieces = plan.pieces;
  layout.roots = input.piece_count();
  layout.points = plan.pieces * static_cast<std::uint64_t>(input.tuple_size);
  return layout;
}

void Pieces::deliver(const Chunk&, const Batch& result, ResultSink& sink) {
  sink.write(result.coords);
}

void Pieces::shape(Batch& batch, const ResultLayout& layout, const Batch&) {
  batch.tuple_size = layout.tuple_size;
}

bool Pieces::fuse(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                  const KernelPolicy& policy, bool repeated, bool on_device) {
  if (policy.force_fuse_ifs) return *policy.force_fuse_ifs;
  if (!on_device) return false;
  const double points = output_points(scheme, batch, options.levels);
  return repeated || points >= policy.fuse_ifs_from;
}

Pieces::KernelTraits Pieces::kernel_traits(const Scheme& scheme, const Batch& batch,
                                           const RefineOptions& options,
                                           const KernelPolicy& policy) {
  PieceBatch one;  // the unrolled kernel's choice depends on the scheme and the shape alone
  one.dim = batch.dim;
  one.tuple_size = batch.tuple_size;
  one.coords.assign(static_cast<std::size_t>(batch.tuple_size * batch.dim), 0.0);
  KernelTraits traits;
  traits.unroll = plan_ifs(scheme, one, 1, options.precision, PlanLimits::unlimited()).group > 0;
  traits.can_fuse =
      traits.unroll && options.levels >= 2 && fusable_two_levels(scheme, policy).has_value();
  return traits;
}

int Pieces::step_levels(const Scheme&, const Batch&, bool, const KernelPolicy&) { return 1; }

std::vector<Pieces::Batch> Pieces::reference(const Scheme& scheme, const Batch& batch, int levels,
                                             bool all_levels) {
  return reference::refine_pieces(scheme, batch, levels, all_levels);
}

}  // namespace subdiv
