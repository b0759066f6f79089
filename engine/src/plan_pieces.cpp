// The piece family's device plan: groups of parents, their levels and dispatches (plan.hpp).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "kernel_params.h"
#include "plan.hpp"
#include "plan_checks.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

using namespace plan_detail;

std::optional<IfsScheme> fusable_two_levels(const IfsScheme& scheme, const KernelPolicy& policy) {
  if (!policy.fuse_ifs) return std::nullopt;
  const int m = scheme.map_count();
  if (m * m * scheme.tuple_size > SUBDIV_IFS_MAX_UNROLLED_SLOTS) return std::nullopt;
  IfsScheme two = scheme.two_levels();
  if (two.row_count() * two.tuple_size > SUBDIV_IFS_MAX_UNROLLED_WEIGHTS) return std::nullopt;
  return two;
}

PlanOutcome<IfsPlan> try_plan_ifs(const IfsScheme& scheme, const PieceBatch& batch, int levels,
                                  Precision precision, const PlanLimits& limits, bool indexed,
                                  const IfsScheme* two_levels, bool unroll) {
  IfsPlan plan;
  plan.dim = batch.dim;
  plan.tuple_size = scheme.tuple_size;
  plan.map_count = scheme.map_count();
  plan.row_count = scheme.row_count();
  plan.scalar_bytes = precision == Precision::F32 ? 4 : 8;
  const std::uint64_t r = static_cast<std::uint64_t>(plan.tuple_size);
  const std::uint64_t m = static_cast<std::uint64_t>(plan.map_count);
  const std::uint64_t piece_bytes = r * static_cast<std::uint64_t>(plan.dim) * plan.scalar_bytes;

  // The slot table: for each row q, every child slot j*r + v whose map takes row q.
  std::vector<std::vector<std::uint32_t>> users(static_cast<std::size_t>(plan.row_count));
  for (int j = 0; j < plan.map_count; ++j)
    for (int v = 0; v < plan.tuple_size; ++v)
      users[static_cast<std::size_t>(scheme.maps[j][v])].push_back(
          static_cast<std::uint32_t>(j * plan.tuple_size + v));
  plan.slots.push_back(static_cast<std::uint32_t>(plan.row_count + 1));
  for (const auto& u : users)
    plan.slots.push_back(plan.slots.back() + static_cast<std::uint32_t>(u.size()));
  for (const auto& u : users) plan.slots.insert(plan.slots.end(), u.begin(), u.end());

  {
    double total = 0, n = static_cast<double>(batch.piece_count());
    for (int level = 0; level <= levels; ++level, n *= static_cast<double>(m)) total += n;
    if (auto refusal = total_estimate_refusal(total * static_cast<double>(piece_bytes), limits))
      return *refusal;
  }
  {
    const int r_dim = plan.tuple_size * plan.dim;
    const int group = 4 / std::gcd(r_dim, 4);
    const bool small = unroll &&
                       plan.row_count * plan.tuple_size <= SUBDIV_IFS_MAX_UNROLLED_WEIGHTS &&
                       plan.map_count * plan.tuple_size <= SUBDIV_IFS_MAX_UNROLLED_SLOTS &&
                       group * plan.map_count * r_dim <= 256;
    plan.group = small ? group : 0;
    if (indexed) {
      if (levels < 1) throw InputError("indexed: an indexed mesh needs levels >= 1");
      // The last level stores p points per parent: groups fill whole vec4s of those too.
      const int rows_dim = plan.row_count * plan.dim;
      const int lcm = std::lcm(group, 4 / std::gcd(rows_dim, 4));
      if (!small || lcm * rows_dim > 256)
        throw InputError("indexed: " + scheme.name + " is too large for the unrolled kernel (" +
                         std::to_string(plan.row_count) + " rows of " +
                         std::to_string(plan.tuple_size) +
                         "); an indexed mesh needs p*r <= 64 and m*r <= 64");
      plan.group = lcm;
      plan.indexed = true;
    }
    if (two_levels && small && levels >= 2) {
      const int maps2 = two_levels->map_count(), rows2 = two_levels->row_count();
      const int rows2_dim = rows2 * plan.dim;  // an indexed mesh's last step stores its rows
      if (rows2 * plan.tuple_size <= SUBDIV_IFS_MAX_UNROLLED_WEIGHTS &&
          maps2 * plan.tuple_size <= SUBDIV_IFS_MAX_UNROLLED_SLOTS &&
          plan.group * maps2 * r_dim <= 256 &&
          (!indexed || (plan.group * rows2_dim % 4 == 0 && plan.group * rows2_dim <= 256)))
        plan.two_levels = *two_levels;
    }
  }
  // Each level is made by whole groups of parents: the real ones and, in the last group, up to
  // group - 1 from the padding after them (zeros in the input, then the children of padding),
  // whose children are stored past the level's pieces. Only the last group pads: the padding's
  // own descendants are not refined further (one root in groups of two would otherwise make a
  // second, phantom tree as large as the real one).
  const std::uint64_t group = static_cast<std::uint64_t>(std::max(plan.group, 1));
  std::uint64_t pieces = batch.piece_count();
  std::uint64_t bytes =
      round_up(plan.slots.size() * 4, 256) + round_up(scheme.rows.size() * plan.scalar_bytes, 256);
  for (int level = 0; level <= levels; ++level) {
    IfsLevelPlan lp;
    lp.from = level - 1;
    // Fused pairs, counted from the last level: the first of each is never stored.
    if (plan.two_levels && level >= 1 && level < levels && (levels - level) % 2 == 1)
      lp.stored = false;
    if (plan.two_levels && level >= 2 && (levels - level) % 2 == 0) lp.from = level - 2;
    if (level > 0) {
      if (pieces > std::numeric_limits<std::uint64_t>::max() / (m * piece_bytes * 4))
        return PlanRefusal{"level " + std::to_string(level) + " would hold more than 2^64 bytes",
                           std::numeric_limits<std::uint64_t>::max()};
      pieces *= m;
    }
    lp.pieces = pieces;
    lp.tuple = static_cast<int>(r);
    std::uint64_t writers = 0;  // parents that write the level, in whole groups (level 0: itself)
    if (level == 0) {
      lp.device_pieces = round_up(pieces, group);
      writers = lp.device_pieces;
    } else {
      // What the level's dispatches write: the children of whole groups of parents.
      const IfsLevelPlan& from = plan.levels[static_cast<std::size_t>(lp.from)];
      const std::uint64_t parents = round_up(from.pieces, group);
      writers = parents;
      lp.device_pieces = parents * (level - lp.from == 2 ? m * m : m);
      if (plan.indexed && level == levels) {
        // An indexed mesh's last level: per piece of the level it is made from, the distinct
        // new points of the scheme that makes it (the two-level scheme's when fused).
        lp.pieces = from.pieces;
        lp.device_pieces = parents;
        lp.tuple = level - lp.from == 2 ? plan.two_levels->row_count() : plan.row_count;
      }
    }
    const auto tuple = static_cast<std::uint64_t>(lp.tuple);
    lp.group_scalars =
        lp.device_pieces / writers * group * tuple * static_cast<std::uint64_t>(plan.dim);
    lp.group_stride = level == levels && level > 0 && plan.group > 0
                          ? round_up(lp.group_scalars, 64 / plan.scalar_bytes)
                          : lp.group_scalars;
    lp.device_scalars = writers / group * lp.group_stride;
    if (lp.stored) {
      if (auto refusal = level_capacity_refusal(
              level, lp.device_scalars / static_cast<std::uint64_t>(plan.dim), plan.dim,
              plan.scalar_bytes, limits))
        return *refusal;
      bytes += round_up(lp.device_scalars * plan.scalar_bytes, 256);
    }
    plan.levels.push_back(lp);
  }
  plan.device_bytes = bytes;
  if (auto refusal = total_refusal(bytes, limits)) return *refusal;

  // Invocations: one per group of parents (unrolled), or one per row of a parent (generic).
  const std::uint64_t per_dispatch =
      plan.group > 0 ? std::uint64_t{limits.max_groups} * limits.local_size * group
                     : std::uint64_t{limits.max_groups} * limits.local_size /
                           static_cast<std::uint64_t>(plan.row_count);
  for (int level = 1; level <= levels; ++level) {
    IfsLevelPlan& lp = plan.levels[level];
    if (!lp.stored) continue;
    const IfsLevelPlan& in = plan.levels[lp.from];
    const std::uint64_t per_binding =
        points_per_binding(limits, lp.group_stride * plan.scalar_bytes) * group;
    const std::uint64_t cap = std::min(per_binding, per_dispatch) / group * group;
    if (cap < 1)
      return PlanRefusal{"the device limits leave no room for one dispatch of this IFS", 0};
    const std::uint64_t parents = plan.group > 0 ? round_up(in.pieces, group) : in.pieces;
    for (std::uint64_t first = 0; first < parents; first += cap)
      lp.dispatches.push_back({first, std::min(cap, parents - first)});
  }
  return plan;
}

}  // namespace subdiv
