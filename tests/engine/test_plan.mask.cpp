// The mask planner, white-box: level sizes, the device layout, and the cutting of levels into
// dispatches that respect the binding range and the group-count limit.
#include <gtest/gtest.h>

#include <cmath>

#include "kernel_params.h"
#include "plan.hpp"
#include "process_memory.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "test_plan_shared.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

// Every block of every level is in exactly one chunk, chunks are in order, and each binding
// fits the limits. Every block's window and outputs (MaskBlockGeometry, what the kernel is
// given) lie within its chunk's bindings and on the device level, and within a curve they step
// by B/A and B (B the step's block): a single curve's dispatch derives its blocks from the
// first that way.
void expect_chunks_cover(const MaskPlan& plan, const PlanLimits& limits) {
  const std::uint64_t point_bytes = plan.dim * plan.scalar_bytes;
  // Level 0's slots, as the upload fills them (data, a closed curve's ghosts), do not overlap.
  const MaskLevelPlan& input = plan.levels[0];
  std::int64_t slot_end = 0;
  for (std::size_t c = 0; c < plan.closed.size(); ++c) {
    const bool closed = plan.closed[c] != 0;
    const std::int64_t begin = input.starts[c] - input_room_before(plan.window, closed);
    EXPECT_GE(begin, slot_end) << "curve " << c;
    slot_end = input.starts[c] + input.count(c) + input_room_after(plan.window, closed);
  }
  EXPECT_LE(slot_end, static_cast<std::int64_t>(input.device_points));
  for (std::size_t l = 1; l < plan.levels.size(); ++l) {
    const MaskLevelPlan& lp = plan.levels[l];
    if (!lp.stored) continue;
    const MaskStep& step = plan.steps[static_cast<std::size_t>(lp.step)];
    const std::int64_t B = step.block;
    const auto in_points =
        static_cast<std::int64_t>(plan.levels[static_cast<std::size_t>(lp.from)].device_points);
    std::uint64_t next = 0;
    std::size_t curve = 0, misplaced = 0, overlapping = 0;
    std::int64_t written_end = 0;  // blocks, in order, never write over one another
    for (const MaskDispatch& c : lp.dispatches) {
      EXPECT_EQ(c.block_first, next) << "level " << l;
      next += c.block_count;
      EXPECT_LE(c.in_count * point_bytes + limits.binding_alignment, limits.max_binding_bytes);
      EXPECT_LE(c.out_count * point_bytes + limits.binding_alignment, limits.max_binding_bytes);
      EXPECT_LE((c.block_count + limits.local_size - 1) / limits.local_size, limits.max_groups);
      const auto in_first = static_cast<std::int64_t>(c.in_first);
      const auto in_end = in_first + static_cast<std::int64_t>(c.in_count);
      const auto out_first = static_cast<std::int64_t>(c.out_first);
      const auto out_end = out_first + static_cast<std::int64_t>(c.out_count);
      for (std::uint32_t b = c.block_first; b < c.block_first + c.block_count; ++b) {
        while (b >= lp.blocks[curve + 1]) ++curve;
        const MaskBlockGeometry g = mask_block_geometry(plan, static_cast<int>(l), curve);
        const std::uint32_t q = b - lp.blocks[curve];
        const std::int64_t w = g.window(q), o = g.output(q);
        if (o < written_end) ++overlapping;
        written_end = o + B;
        const bool inside = w >= in_first && w + step.load <= in_end &&
                            w + step.load <= in_points && o >= out_first && o + B <= out_end &&
                            o + B <= static_cast<std::int64_t>(lp.device_points);
        const bool steps =
            q == 0 || (w - g.window(q - 1) == B / step.arity && o - g.output(q - 1) == B);
        if (!inside || !steps) ++misplaced;
      }
    }
    EXPECT_EQ(next, lp.blocks.back()) << "level " << l;
    EXPECT_EQ(misplaced, 0u) << "level " << l;
    EXPECT_EQ(overlapping, 0u) << "level " << l;
  }
}

// The plan carried out on the CPU as the kernel does it (every block of every stored level:
// b[o + k] = sum over the window's points j of c[A*pre + k - A*j] a[w + j]), in double
// precision, with every position a slot does not hold poisoned with NaN: in level 0 all but
// the data and a closed curve's ghosts (what the upload writes), and in each later level, once
// made, all but each curve's outputs and a closed curve's ghosts. So a result that depends on
// anything but its own curve's data (a neighbour's slot, early outputs, overhang, slack) comes
// out NaN. Returns the last level's result, curve after curve.
std::vector<double> carry_out_poisoned(const MaskPlan& plan, const CurveBatch& batch) {
  const auto dim = static_cast<std::size_t>(plan.dim);
  const double poison = std::nan("");
  const MaskWindow& w = plan.window;
  // Keeps, in `level`, each curve's points -before .. count + after - 1 (before/after: the
  // closed curves' ghosts) and poisons the rest.
  auto poison_all_but_slots = [&](std::vector<double>& level, const MaskLevelPlan& lp) {
    std::vector<double> kept(level.size(), poison);
    for (std::size_t c = 0; c < batch.curve_count(); ++c) {
      const bool closed = batch.closed[c] != 0;
      const std::int64_t first = lp.starts[c] - (closed ? w.ghost_before : 0);
      const std::int64_t end = lp.starts[c] + lp.count(c) + (closed ? w.ghost_after : 0);
      for (std::int64_t i = first * plan.dim; i < end * plan.dim; ++i)
        kept[static_cast<std::size_t>(i)] = level[static_cast<std::size_t>(i)];
    }
    level = std::move(kept);
  };
  std::vector<std::vector<double>> levels(plan.levels.size());
  levels[0].assign(plan.levels[0].device_points * dim, poison);
  for (std::size_t c = 0; c < batch.curve_count(); ++c) {
    const auto n = static_cast<std::int64_t>(batch.curve_size(c));
    const bool closed = batch.closed[c] != 0;
    for (std::int64_t i = closed ? -w.ghost_before : 0; i < n + (closed ? w.ghost_after : 0); ++i)
      for (std::size_t d = 0; d < dim; ++d)
        levels[0][(plan.levels[0].starts[c] + i) * static_cast<std::int64_t>(dim) + d] =
            batch.coords[(batch.offsets[c] + static_cast<std::size_t>((i % n + n) % n)) * dim + d];
  }
  std::size_t last = 0;
  for (std::size_t l = 1; l < plan.levels.size(); ++l) {
    const MaskLevelPlan& lp = plan.levels[l];
    if (!lp.stored) continue;
    const MaskStep& step = plan.steps[static_cast<std::size_t>(lp.step)];
    const std::vector<double>& in = levels[static_cast<std::size_t>(lp.from)];
    std::vector<double>& out = levels[l];
    out.assign(lp.device_points * dim, poison);
    for (std::size_t c = 0; c < batch.curve_count(); ++c) {
      const MaskBlockGeometry g = mask_block_geometry(plan, static_cast<int>(l), c);
      for (std::uint32_t q = 0; q < lp.blocks[c + 1] - lp.blocks[c]; ++q)
        for (int k = 0; k < step.block; ++k)
          for (std::size_t d = 0; d < dim; ++d) {
            double sum = 0;
            for (int j = 0; j < step.load; ++j) {
              const int e = step.arity * step.pre + k - step.arity * j;
              if (e >= 0 && e < step.support())
                sum += step.mask[static_cast<std::size_t>(e)] *
                       in.at(static_cast<std::size_t>(g.window(q) + j) * dim + d);
            }
            out.at(static_cast<std::size_t>(g.output(q) + k) * dim + d) = sum;
          }
    }
    poison_all_but_slots(out, lp);
    last = l;
  }
  std::vector<double> result;
  const MaskLevelPlan& lp = plan.levels[last];
  for (std::size_t c = 0; c < batch.curve_count(); ++c)
    result.insert(result.end(), levels[last].begin() + lp.starts[c] * dim,
                  levels[last].begin() + (lp.starts[c] + lp.count(c)) * dim);
  return result;
}

TEST(PlanLimits, TexelInputAddsTheTexelLimits) {
  DeviceInfo device;
  device.max_storage_buffer_range = 128u << 20;
  device.max_workgroup_count_x = 65535;
  device.max_workgroup_size_x = 1024;
  device.min_storage_offset_alignment = 16;
  device.max_texel_buffer_elements = 1u << 22;  // 64 MiB of 16-byte texels
  device.min_texel_offset_alignment = 256;
  device.max_allocation_size = std::uint64_t{2} << 30;
  device.device_memory = std::uint64_t{4} << 30;
  const PlanLimits storage = PlanLimits::from_device(device);
  EXPECT_EQ(storage.max_binding_bytes, 128u << 20);
  EXPECT_EQ(storage.binding_alignment, 32u);  // the kernels' own floor
  const PlanLimits texels = PlanLimits::from_device(device, true);
  EXPECT_EQ(texels.max_binding_bytes, 64u << 20);
  EXPECT_EQ(texels.binding_alignment, 256u);
  device.max_texel_buffer_elements = std::uint64_t{1} << 27;  // 2 GiB: the storage range limits
  EXPECT_EQ(PlanLimits::from_device(device, true).max_binding_bytes, 128u << 20);
}

TEST(MaskPlan, SizesFollowTheConventions) {
  CurveBatch batch;
  batch.add_curve(std::vector<double>(2 * 5, 1.0), false);  // open, N = 5
  batch.add_curve(std::vector<double>(2 * 4, 1.0), true);   // closed, N = 4
  const MaskPlan plan = plan_mask(MaskScheme::bspline(3), batch, 2, Precision::F32, PlanLimits{});
  ASSERT_EQ(plan.levels.size(), 3u);
  EXPECT_EQ(plan.levels[1].count(0), 2u * 5 - 3);  // 2N - k
  EXPECT_EQ(plan.levels[1].count(1), 8u);          // 2N
  EXPECT_EQ(plan.levels[2].count(0), 2u * 7 - 3);
  EXPECT_EQ(plan.levels[2].count(1), 16u);
  EXPECT_EQ(plan.levels[2].offsets.back(), 11u + 16u);
  // Curves lie in slots back to back, at starts that keep vec4s aligned: in level 0 the open
  // curve's data, then the closed curve's ghosts and data; in the levels made by a step, each
  // curve's blocks (the open curve's first block starts `lead` outputs before its output 0).
  // The buffer keeps slack before the first curve and after the last.
  const MaskWindow& w = plan.window;
  for (std::size_t l = 0; l < plan.levels.size(); ++l) {
    const MaskLevelPlan& lp = plan.levels[l];
    EXPECT_GE(lp.starts[0], static_cast<std::uint32_t>(w.lead_in));
    const std::uint32_t open_slot =
        l == 0 ? lp.count(0)
               : (lp.blocks[1] - lp.blocks[0]) * static_cast<std::uint32_t>(plan.steps[0].block);
    const auto open_lead =
        l == 0 ? 0u : static_cast<std::uint32_t>(plan.steps[0].shrink() - lp.block_base[0]);
    const auto a = static_cast<std::uint32_t>(w.alignment);  // the closed slot starts aligned
    const std::uint32_t open_end = lp.starts[0] - open_lead + open_slot;
    EXPECT_EQ(lp.starts[1], (open_end + a - 1) / a * a + w.ghost_before) << l;
    EXPECT_EQ(lp.starts[1] % static_cast<std::uint32_t>(w.alignment), 0u);
    EXPECT_GE(lp.device_points, lp.starts[1] + lp.count(1) + w.ghost_after + w.read_after);
  }
  EXPECT_EQ(plan.levels[1].blocks[1], 1u);  // 7 outputs and the early ones: one block
  EXPECT_EQ(plan.levels[2].blocks[1], 1u);  // 11 and the early ones
  int longest_window = 0;
  for (const MaskStep& step : plan.steps) longest_window = std::max(longest_window, step.load);
  EXPECT_EQ(w.read_after, longest_window);
  EXPECT_LT(w.read_after, SUBDIV_MASK_BLOCK);
  EXPECT_EQ(input_room_before(w, false), 0);
  EXPECT_EQ(input_room_after(w, false), 0);
  EXPECT_EQ(input_room_before(w, true), w.ghost_before);
  EXPECT_EQ(input_room_after(w, true), w.ghost_after);
  expect_chunks_cover(plan, PlanLimits{});
  EXPECT_EQ(plan.levels[1].dispatches.size(), 1u);  // everything in one dispatch when it fits
  // No level but the input.
  expect_chunks_cover(plan_mask(MaskScheme::bspline(3), batch, 0, Precision::F32, PlanLimits{}),
                      PlanLimits{});
}

TEST(MaskPlan, LongCurvesAndBatchesAreCutWithinTheLimits) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  for (int degree : {1, 2, 3, 5}) {
    for (int dim : {1, 2, 3, 4}) {
      CurveBatch batch = random_curves(rng, dim, 30, degree + 1, 300, 0.5);
      batch.add_curve(random_curves(rng, dim, 1, 5000, 5000, 0.0).coords, true);
      const PlanLimits limits = small_limits(6000, 5);
      const MaskPlan plan =
          plan_mask(MaskScheme::bspline(degree), batch, 4, Precision::F32, limits);
      SCOPED_TRACE("degree " + std::to_string(degree) + ", dim " + std::to_string(dim));
      expect_chunks_cover(plan, limits);
      EXPECT_GT(plan.levels[4].dispatches.size(), 10u);
    }
  }
}

// The slots lie back to back, and windows read into their neighbours' slots (MaskWindow): the
// result must still depend on each curve's own data alone. Mixed batches of short and long,
// open and closed curves, one level at a time and fused, carried out with everything else
// poisoned (carry_out_poisoned), agree with the CPU reference.
TEST(MaskPlan, EachResultDependsOnItsOwnCurveAlone) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  for (const MaskScheme& scheme :
       {MaskScheme::bspline(1), MaskScheme::bspline(2), MaskScheme::bspline(3),
        MaskScheme::bspline(5), MaskScheme::four_point()})
    for (int dim : {1, 2, 3, 4})
      for (bool fuse : {false, true}) {
        SCOPED_TRACE(scheme.name + ", dim " + std::to_string(dim) + (fuse ? ", fused" : ""));
        const CurveBatch batch = random_curves(rng, dim, 12, scheme.support() - 1, 40, 0.5);
        const int levels = 5;
        const MaskPlan plan = plan_mask(scheme, batch, levels, Precision::F64, PlanLimits{}, fuse);
        const std::vector<double> got = carry_out_poisoned(plan, batch);
        const CurveBatch want = reference::refine_curves(scheme, batch, levels).back();
        // The same sums in another order (fused masks, summed level by level in the
        // reference): a few ulps of the coordinates, which stay within |x| <= 1 here.
        EXPECT_LE(max_abs_diff(got, want.coords), 1e-12);
      }
}

// Fused groups counted from the last level. With G levels per group, L = 9 makes level r = 9 mod
// G from level 0 (alone when r = 1), then r + G from r, and so on up to 9; the levels between
// are never held. The sizes are those of single levels, and every block's window and outputs
// are vec4-aligned on every dimension.
TEST(MaskPlan, FusedGroupsOfLevelsCountFromTheLast) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  constexpr int L = 9;
  for (const MaskScheme& scheme :
       {MaskScheme::bspline(1), MaskScheme::bspline(2), MaskScheme::bspline(3),
        MaskScheme::bspline(5), MaskScheme::four_point()})
    for (int dim : {1, 2, 3, 4}) {
      SCOPED_TRACE(scheme.name + ", dim " + std::to_string(dim));
      const CurveBatch batch = random_curves(rng, dim, 20, scheme.support() - 1, 60, 0.5);
      const MaskPlan single = plan_mask(scheme, batch, L, Precision::F32, PlanLimits{});
      const MaskPlan plan = plan_mask(scheme, batch, L, Precision::F32, PlanLimits{}, true);
      const int G = mask_fusion_levels(scheme, dim);
      ASSERT_GE(G, 2);
      EXPECT_EQ(plan.step_levels, G);
      const int r = L % G;
      for (int l = 0; l <= L; ++l) {
        SCOPED_TRACE("level " + std::to_string(l));
        const MaskLevelPlan& lp = plan.levels[static_cast<std::size_t>(l)];
        EXPECT_EQ(lp.offsets, single.levels[static_cast<std::size_t>(l)].offsets);
        EXPECT_EQ(lp.stored, (L - l) % G == 0 || l == 0);
        if (l == 0 || !lp.stored) continue;
        const int from = l == r ? 0 : l - G;
        EXPECT_EQ(lp.from, from);
        const MaskStep& step = plan.steps[static_cast<std::size_t>(lp.step)];
        EXPECT_EQ(step.levels, l - from);
        EXPECT_EQ(step.arity, 1 << (l - from));
        EXPECT_EQ(step.mask, scheme.multi_level_mask(l - from));
        EXPECT_GE(step.block, min_mask_block(dim));
        EXPECT_EQ(step.block % step.arity, 0);
        EXPECT_EQ(step.block * dim % 16, 0);  // whole 64-byte lines of float32
        EXPECT_LE(step.block, SUBDIV_MASK_MAX_BLOCK);
        EXPECT_LE(step.support(), SUBDIV_MASK_MAX_FAST_SUPPORT);
        const MaskLevelPlan& in = plan.levels[static_cast<std::size_t>(lp.from)];
        const auto a = static_cast<std::int64_t>(plan.window.alignment);
        EXPECT_EQ(step.block / step.arity % a, 0);  // consecutive windows stay aligned
        for (std::size_t c = 0; c < batch.curve_count(); ++c) {
          const std::int64_t base = lp.block_base[c];
          const std::int64_t shift = batch.closed[c] ? 0 : step.shrink();
          EXPECT_EQ(base % step.arity, 0);
          // The first block's window and outputs start on vec4 boundaries (all later blocks
          // move by B outputs and B/A inputs, multiples of the alignment).
          EXPECT_EQ((in.starts[c] + base / step.arity - step.pre) % a, 0) << "curve " << c;
          EXPECT_EQ((lp.starts[c] - shift + base) % a, 0) << "curve " << c;
          // ... and on a 64-byte line, as do all later blocks (B points are whole lines).
          const auto point_bytes = static_cast<std::int64_t>(dim) * 4;
          EXPECT_EQ((lp.starts[c] - shift + base) * point_bytes % 64, 0) << "curve " << c;
          EXPECT_EQ(step.block * point_bytes % 64, 0);
          if (batch.closed[c]) {
            EXPECT_EQ(base, -plan.window.ghost_before);
            EXPECT_GE(plan.window.ghost_before, 2 * step.pre);
          } else {
            EXPECT_GE(shift - base, 0);  // early outputs, into the slack before the data
            EXPECT_LT(shift - base, step.arity * a);
          }
        }
      }
      expect_chunks_cover(plan, PlanLimits{});
      // Fewer levels than G make one group.
      const MaskPlan two = plan_mask(scheme, batch, 2, Precision::F32, PlanLimits{}, true);
      EXPECT_EQ(two.step_levels, 2);
      EXPECT_FALSE(two.levels[1].stored);
      EXPECT_EQ(two.levels[2].from, 0);
    }
}

// How many levels one dispatch makes: as many as the 96 unrolled taps and blocks of at most 32
// outputs allow, up to 4.
TEST(MaskPlan, FusionLevelsFollowTheKernelLimits) {
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(3), 2), 4);  // 61 taps, blocks of 32
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(3), 4), 4);  // blocks of 16
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(3), 3), 3);  // 16 x 4 would need blocks of 64
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(3), 1), 3);
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(5), 2), 4);  // four levels: 91 taps
  EXPECT_EQ(mask_fusion_levels(MaskScheme::four_point(), 2), 4);
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(6), 4), 3);   // four levels: 106 taps
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(12), 4), 3);  // three levels: 92 taps
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(13), 4), 2);
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(30), 4), 2);  // two levels: 94 taps
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(31), 4), 1);
  // The settings a job reads from the environment lower it, for comparisons.
  const auto policy = [] { return KernelPolicy::from_settings(Settings::from_environment()); };
  ScopedEnv fewer("SUBDIV_FUSE_LEVELS", "2");
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(3), 2, policy()), 2);
  ScopedEnv off("SUBDIV_FUSE_MASKS", "0");
  EXPECT_EQ(mask_fusion_levels(MaskScheme::bspline(3), 2, policy()), 1);
}

TEST(MaskPlan, NoFusionWhereNothingFuses) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  // No fusion for one level, or for a mask whose two-level mask is too long to unroll.
  const CurveBatch batch = random_curves(rng, 2, 3, 40, 50, 0.5);
  EXPECT_FALSE(plan_mask(MaskScheme::bspline(3), batch, 1, Precision::F32, {}, true).fused());
  EXPECT_FALSE(plan_mask(MaskScheme::bspline(31), batch, 4, Precision::F32, {}, true).fused());
}

TEST(MaskPlan, RefusesWhatCannotFit) {
  CurveBatch batch;
  batch.add_curve(std::vector<double>(2 * 100, 1.0), true);
  PlanLimits limits;
  limits.memory = 1u << 20;
  EXPECT_THROW(plan_mask(MaskScheme::bspline(3), batch, 14, Precision::F32, limits), CapacityError);
  limits = PlanLimits{};
  limits.max_allocation = 1u << 16;
  EXPECT_THROW(plan_mask(MaskScheme::bspline(3), batch, 10, Precision::F32, limits), CapacityError);
}

TEST(MaskPlan, BlocksAreEightOutputsIn4D) {
  const MaskScheme cubic = MaskScheme::bspline(3);
  const int single[] = {16, 16, 16, 8}, four_levels[] = {64, 32, 64, 16};
  for (int dim = 1; dim <= 4; ++dim) {
    SCOPED_TRACE("dim " + std::to_string(dim));
    EXPECT_EQ(min_mask_block(dim), single[dim - 1]);
    EXPECT_EQ(mask_step(cubic, 1, dim).block, single[dim - 1]);
    EXPECT_EQ(mask_step(cubic, 4, dim).block, four_levels[dim - 1]);
    EXPECT_EQ(mask_window({mask_step(cubic, 1, dim)}, dim).block, single[dim - 1]);
    EXPECT_EQ(mask_window({mask_step(cubic, 1, dim)}, dim).ghost_after, single[dim - 1]);
  }
}

// One level of a float32 mask of 7 to 10 taps takes blocks half as long again (24 outputs, 12
// in 4-D: 192 bytes, three whole lines); other masks, dims, precisions and fused steps keep
// theirs.
TEST(MaskPlan, MasksOfSevenToTenTapsTakeWiderBlocksAtOneLevel) {
  const int base[] = {16, 16, 16, 8};
  for (int dim = 1; dim <= 4; ++dim)
    for (int degree = 1; degree <= 12; ++degree) {
      const MaskScheme scheme = MaskScheme::bspline(degree);
      SCOPED_TRACE(scheme.name + ", dim " + std::to_string(dim));
      const bool wide = degree >= 5 && degree <= 8 && (dim == 2 || dim == 4);
      const int block = base[dim - 1];
      EXPECT_EQ(one_level_block(scheme.support(), dim, Precision::F32),
                wide ? block * 3 / 2 : block);
      EXPECT_EQ(one_level_block(scheme.support(), dim, Precision::F64), block);
      const CurveBatch batch = CurveBatch{
          dim, std::vector<double>(static_cast<std::size_t>(dim) * 40, 1.0), {0, 40}, {0}};
      const MaskPlan plan = plan_mask(scheme, batch, 5, Precision::F32, PlanLimits{}, true);
      EXPECT_EQ(plan.steps[0].levels, 1);
      EXPECT_EQ(plan.steps[0].block, wide ? block * 3 / 2 : block);
      EXPECT_EQ(plan.steps[0].block * dim % 16, 0);  // whole 64-byte lines of float32
      for (std::size_t i = 1; i < plan.steps.size(); ++i)
        EXPECT_EQ(plan.steps[i].block, mask_step(scheme, plan.steps[i].levels, dim).block);
    }
  EXPECT_EQ(one_level_block(MaskScheme::four_point().support(), 2, Precision::F32), 24);
}

// The kernels a limit over the whole process allows: the preferred ones while their compile
// leaves room for the data, then without fusion, then the plain kernel, then a refusal that
// names the figures and the smallest limit that would do.

}  // namespace
}  // namespace subdiv::test
