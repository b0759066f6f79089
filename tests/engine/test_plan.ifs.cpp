// The IFS planner, white-box: fused pairs of levels, the last level's groups and chunks; and
// the kernels a process-memory limit leaves.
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

TEST(IfsPlan, FusedPairsOfLevelsCountFromTheLast) {
  PieceBatch tri;
  tri.coords = {0, 0, 1, 0, 0.5, 0.8};
  const IfsScheme scheme = IfsScheme::sierpinski();
  const std::optional<IfsScheme> two = fusable_two_levels(scheme);
  ASSERT_TRUE(two.has_value());
  EXPECT_EQ(two->map_count(), 9);
  EXPECT_EQ(two->row_count(), 15);  // a triangle cut twice: 15 distinct points
  for (const int levels : {4, 5}) {
    const IfsPlan plan = plan_ifs(scheme, tri, levels, Precision::F32, PlanLimits{}, false, &*two);
    ASSERT_TRUE(plan.two_levels.has_value());
    // 4 levels: (1, 2), (3, 4); 5 levels: 1 alone, then (2, 3), (4, 5).
    for (int l = 1; l <= levels; ++l) {
      const bool second = (levels - l) % 2 == 0 && l >= 2;
      EXPECT_EQ(plan.levels[l].stored, (levels - l) % 2 == 0 || l == levels) << levels << ", " << l;
      EXPECT_EQ(plan.levels[l].from, second ? l - 2 : l - 1) << levels << ", " << l;
      EXPECT_EQ(plan.levels[l].dispatches.empty(), !plan.levels[l].stored);
    }
    EXPECT_EQ(plan.levels.back().pieces, static_cast<std::uint64_t>(std::pow(3, levels)));
  }
  // Every level returned, or no two-level scheme: nothing fused.
  EXPECT_FALSE(plan_ifs(scheme, tri, 4, Precision::F32, PlanLimits{}).two_levels.has_value());
}

// The last level of an unrolled job puts each group's output on whole 64-byte lines (the
// gap after it is never written, and the download packs the groups); the levels before it,
// which the next level's kernel reads, stay packed.
TEST(IfsPlan, LastLevelGroupsStartOnWholeLines) {
  struct Case {
    IfsScheme scheme;
    int dim;
    Precision precision;
    bool indexed;
  };
  const Case cases[] = {{IfsScheme::sierpinski(), 2, Precision::F32, false},
                        {IfsScheme::sierpinski(), 3, Precision::F64, false},
                        {IfsScheme::four_thirds(true), 2, Precision::F32, true},
                        {IfsScheme::four_thirds(true), 1, Precision::F64, true},
                        {IfsScheme::bezier(3), 2, Precision::F32, false}};
  for (const Case& c : cases)
    for (const bool fuse : {false, true}) {
      SCOPED_TRACE(c.scheme.name + ", dim " + std::to_string(c.dim) + (fuse ? ", fused" : ""));
      PieceBatch input;
      input.dim = c.dim;
      input.tuple_size = c.scheme.tuple_size;
      input.coords.assign(static_cast<std::size_t>(5 * c.scheme.tuple_size * c.dim), 0.0);
      const std::optional<IfsScheme> two = fusable_two_levels(c.scheme);
      const IfsPlan plan = plan_ifs(c.scheme, input, 5, c.precision, PlanLimits{}, c.indexed,
                                    fuse && two ? &*two : nullptr);
      ASSERT_GT(plan.group, 0);
      const std::uint64_t line = 64 / plan.scalar_bytes;
      for (std::size_t l = 0; l < plan.levels.size(); ++l) {
        const IfsLevelPlan& lp = plan.levels[l];
        const bool last = l + 1 == plan.levels.size();
        EXPECT_GE(lp.group_stride, lp.group_scalars) << "level " << l;
        EXPECT_EQ(lp.group_stride,
                  last ? (lp.group_scalars + line - 1) / line * line : lp.group_scalars)
            << "level " << l;
        // What the level holds: whole groups, its pieces' points among them.
        EXPECT_EQ(lp.device_scalars % lp.group_stride, 0u) << "level " << l;
        EXPECT_GE(lp.device_scalars / lp.group_stride * lp.group_scalars,
                  lp.pieces * static_cast<std::uint64_t>(lp.tuple * plan.dim))
            << "level " << l;
      }
    }
  // Sierpinski in 2-D, one level: 2 triangles a group, 3 children of 6 floats each, so 36
  // floats (144 bytes), on whole lines 48; 3^5 = 243 pieces come from 41 groups of parents.
  PieceBatch tri;
  tri.coords = {0, 0, 1, 0, 0.5, 0.8};
  const IfsPlan plan = plan_ifs(IfsScheme::sierpinski(), tri, 5, Precision::F32, PlanLimits{});
  EXPECT_EQ(plan.levels[4].group_stride, 36u);
  EXPECT_EQ(plan.levels[5].group_scalars, 36u);
  EXPECT_EQ(plan.levels[5].group_stride, 48u);
  EXPECT_EQ(plan.levels[5].device_scalars, 41u * 48u);
}

TEST(IfsPlan, GroupsAndChunks) {
  PieceBatch pieces;
  pieces.coords = std::vector<double>(7 * 3 * 2, 0.0);  // 7 triangles in 2-D
  const PlanLimits limits = small_limits(4096, 3);
  const IfsPlan plan = plan_ifs(IfsScheme::sierpinski(), pieces, 5, Precision::F32, limits);
  EXPECT_EQ(plan.group, 2);  // 2 triangles of 6 floats fill 3 vec4s
  EXPECT_EQ(plan.levels[0].device_pieces, 8u);
  for (std::size_t l = 0; l < plan.levels.size(); ++l) {
    const auto pieces = 7u * static_cast<std::uint64_t>(std::pow(3, l));
    EXPECT_EQ(plan.levels[l].pieces, pieces);
    // Only the last group pads: a level holds the children of its parents in whole groups
    // (7 * 3^(l-1) rounded up to even, times 3), not the padding's whole subtree (8 * 3^l).
    if (l > 0) {
      EXPECT_EQ(plan.levels[l].device_pieces, (pieces / 3 + 1) * 3) << "level " << l;
    }
  }
  for (std::size_t l = 1; l < plan.levels.size(); ++l) {
    std::uint64_t next = 0;
    for (const IfsDispatch& c : plan.levels[l].dispatches) {
      EXPECT_EQ(c.parent_first, next);
      EXPECT_EQ(c.parent_count % 2, 0u);
      EXPECT_LE(c.parent_count * 3 * 3 * 2 * 4 + limits.binding_alignment,
                limits.max_binding_bytes);
      next += c.parent_count;
    }
    EXPECT_EQ(next, plan.levels[l - 1].pieces + 1) << "level " << l;  // odd: one padding parent
  }
  EXPECT_EQ(plan_ifs(IfsScheme::bezier(15), PieceBatch{2, 16, std::vector<double>(32, 0.0)}, 2,
                     Precision::F32, PlanLimits{})
                .group,
            0);  // too large to unroll
}

// A block is 16 outputs, 8 in 4-D, so that a lane keeps 128 bytes of float32 outputs live at
// dims 2 and 4; fused steps take longer blocks where their windows need them (A x alignment).

TEST(ProcessMemory, KernelsStepDownUnderATightLimitAndARefusalNamesTheFigure) {
  constexpr std::uint64_t MiB = std::uint64_t{1} << 20;
  const std::vector<Kernels> candidates = kernel_candidates(
      60 * MiB, true, true, KernelClass::MaskUnrolled, KernelClass::MaskFused, {2, 2, 4});
  ASSERT_EQ(candidates.size(), 3u);
  EXPECT_EQ(candidates[0].cost.total(), (60 + 336 + 3 * 16) * MiB);  // fused, four pipelines
  EXPECT_EQ(candidates[1].cost.total(), (60 + 176 + 16) * MiB);      // unrolled, two
  EXPECT_EQ(candidates[2].cost.total(), (60 + 28 + 16) * MiB);       // plain, two
  EXPECT_FALSE(candidates[2].unroll || candidates[2].fuse);
  const std::uint64_t held = 2 * MiB, least = 12 * MiB;
  // A limit L keeps L/8 + 4 MiB: 1 GiB leaves 892 MiB, 512 MiB 444, 128 MiB 108.
  EXPECT_TRUE(pick_kernels(candidates, 1024 * MiB, held, least, "dev").fuse);
  const Kernels unrolled = pick_kernels(candidates, 512 * MiB, held, least, "dev");
  EXPECT_TRUE(unrolled.unroll && !unrolled.fuse);
  // 108 MiB holds the plain kernel's 104 MiB and the input, with less than `least` to spare.
  EXPECT_FALSE(pick_kernels(candidates, 128 * MiB, held, least, "dev").unroll);
  try {
    pick_kernels(candidates, 96 * MiB, held, least, "dev");
    FAIL() << "expected a CapacityError";
  } catch (const CapacityError& e) {
    // (104 + 2 + 12 + 4) MiB * 8/7, rounded up to a MiB.
    EXPECT_EQ(e.needed_bytes(), 140 * MiB);
    EXPECT_EQ(std::string(e.what()),
              "the memory limit of 96.0 MiB does not hold the process: before any data it needs "
              "104.0 MiB on dev (the Vulkan driver 60.0 MiB and compiling the plain kernel "
              "44.0 MiB), and the job's data 14.0 MiB more; the limit must be 140.0 MiB at "
              "least");
  }
}

}  // namespace
}  // namespace subdiv::test
