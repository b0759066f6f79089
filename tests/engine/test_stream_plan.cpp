// The stream planner, white-box: chunks keep every output exactly once and in order, stay within
// their size, and windows carry the halo their outputs need.
#include <gtest/gtest.h>

#include "stream_plan.hpp"
#include "subdiv/error.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

// Chunks keep each curve's outputs in order, all of them, and compute at most `cap` each.
void expect_exact_cover(const CurveStreamPlan& plan, std::uint64_t cap) {
  std::uint64_t curve = 0, kept = 0;  // the next output expected: curve, index within it
  for (const CurveChunk& chunk : plan.chunks) {
    EXPECT_LE(chunk.produced, cap);
    std::uint64_t points = 0;
    for (const CurvePart& part : chunk.parts) {
      while (curve < plan.split_sizes.size() &&
             kept == plan.offsets[curve + 1] - plan.offsets[curve]) {
        ++curve;
        kept = 0;
      }
      ASSERT_EQ(part.curve, curve);
      if (!part.window) {
        EXPECT_EQ(kept, 0u);
      }
      kept += part.keep;
      points += part.keep;
    }
    EXPECT_EQ(points, chunk.points);
  }
  std::uint64_t total = 0;
  for (const CurveChunk& chunk : plan.chunks) total += chunk.points;
  EXPECT_EQ(total, plan.offsets.back());
}

TEST(CurveStreamPlan, SizesAndLayout) {
  EXPECT_EQ(refined_size(5, false, 5, 1), 7u);  // 2N - K + 2
  EXPECT_EQ(refined_size(4, true, 5, 3), 32u);
  EXPECT_EQ(refined_size(3, false, 5, 1), 3u);
  EXPECT_EQ(refined_size(2, false, 5, 1), 1u);
  EXPECT_EQ(refined_size(2, false, 5, 2), 0u);                      // shrunk away
  EXPECT_EQ(refined_size(1, true, 4, 80), std::uint64_t{1} << 62);  // saturates

  // Everything fits: one chunk of whole curves, no split.
  const CurveStreamPlan whole = plan_curve_stream({5, 4}, {0, 1}, 5, 3, 1000);
  EXPECT_EQ(whole.split_level, 0);
  ASSERT_EQ(whole.chunks.size(), 1u);
  EXPECT_EQ(whole.offsets, (std::vector<std::uint64_t>{0, 19, 51}));  // 5 -> 7 -> 11 -> 19
  expect_exact_cover(whole, 1000);
}

TEST(CurveStreamPlan, WindowsOfOneLongCurve) {
  for (const bool closed : {false, true})
    for (const int support : {2, 3, 5, 7}) {
      SCOPED_TRACE(std::string(closed ? "closed" : "open") + ", K " + std::to_string(support));
      const CurveStreamPlan plan = plan_curve_stream({1000}, {closed}, support, 6, 4096);
      EXPECT_EQ(plan.split_level, 0);  // 2^6 = 64 <= 4096 / 32
      EXPECT_GT(plan.chunks.size(), 10u);
      expect_exact_cover(plan, 4096);
      for (const CurveChunk& chunk : plan.chunks)
        for (const CurvePart& part : chunk.parts) {
          ASSERT_TRUE(part.window);
          // The window's open refinement has its outputs from m = 64 first + (K-2)*63 on; the
          // kept ones start `skip` later and lie within what it computes.
          const std::uint64_t produced = 64 * part.count - (support - 2) * 63u;
          EXPECT_LE(part.skip + part.keep, produced);
          EXPECT_LT(part.skip, 64u);
          EXPECT_GE(part.count, static_cast<std::uint64_t>(support - 1));
          if (!closed) {
            EXPECT_GE(part.first, 0);
            EXPECT_LE(part.first + static_cast<std::int64_t>(part.count), 1000);
          }
        }
    }
}

TEST(CurveStreamPlan, EveryWindowCanBeRefined) {
  // Any length, so that the last window is not a short remainder: each has more than K - 2
  // points and keeps at least one output.
  for (const bool closed : {false, true})
    for (const int support : {3, 5, 7})
      for (std::uint64_t n = 40; n < 400; n += 7) {
        const CurveStreamPlan plan = plan_curve_stream({n}, {closed}, support, 5, 1024);
        expect_exact_cover(plan, 1024);
        for (const CurveChunk& chunk : plan.chunks)
          for (const CurvePart& part : chunk.parts) {
            EXPECT_GE(part.count, static_cast<std::uint64_t>(support - 1)) << n;
            EXPECT_GE(part.keep, 1u) << n;
          }
      }
}

TEST(CurveStreamPlan, DeepLevelsSplitFirst) {
  // One closed curve of 3 points, 30 levels, chunks of 2^16: one point's outputs must stay
  // within 2^16 / 32 = 2^11, so 11 levels lie below the split level 19.
  const CurveStreamPlan plan = plan_curve_stream({3}, {1}, 4, 30, 1u << 16);
  EXPECT_EQ(plan.split_level, 19);
  EXPECT_EQ(plan.split_sizes, (std::vector<std::uint64_t>{3u << 19}));
  EXPECT_EQ(plan.offsets.back(), std::uint64_t{3} << 30);
  expect_exact_cover(plan, 1u << 16);
  // Windows of a closed curve start before point 0 and wrap past its end.
  EXPECT_LT(plan.chunks.front().parts.front().first, 0);
}

TEST(CurveStreamPlan, FusedGroupsOfLevelsStayWhole) {
  // Jobs whose dispatches make G levels at once (groups counted from the last level) split a
  // multiple of G levels below the split: 11 rounds down to 10 (G = 2) or 9 (G = 3) or 8
  // (G = 4). Below G it rounds up, to one group.
  for (const auto& [group, split] : {std::pair{2, 20}, std::pair{3, 21}, std::pair{4, 22}}) {
    SCOPED_TRACE("G = " + std::to_string(group));
    const CurveStreamPlan plan = plan_curve_stream({3}, {1}, 4, 30, 1u << 16, group);
    EXPECT_EQ(plan.split_level, split);
    EXPECT_EQ(plan.offsets.back(), std::uint64_t{3} << 30);
    expect_exact_cover(plan, 1u << 16);
  }
  // Chunks of 64 points allow one level below the split (2 outputs per point <= 64 / 32), which
  // rounds up to one group of 4 (16 outputs per point, which a chunk of 64 still holds). A job
  // of fewer levels than G is one group, and its 24 outputs fit one chunk: no split.
  EXPECT_EQ(plan_curve_stream({3}, {1}, 4, 8, 64, 4).split_level, 4);
  EXPECT_EQ(plan_curve_stream({3}, {1}, 4, 3, 64, 4).split_level, 0);
  const CurveStreamPlan up = plan_curve_stream({1000}, {0}, 4, 9, 64, 4);
  EXPECT_EQ(up.split_level, 5);
  expect_exact_cover(up, 64);
}

TEST(CurveStreamPlan, BatchesGroupWholeCurvesAndWindowLongOnes) {
  std::mt19937_64 rng(fresh_seed());
  std::vector<std::uint64_t> sizes;
  std::vector<std::uint8_t> closed;
  for (int c = 0; c < 500; ++c) {
    sizes.push_back(c % 97 == 0 ? 3000 : 3 + rng() % 40);
    closed.push_back(static_cast<std::uint8_t>(rng() % 2));
  }
  const CurveStreamPlan plan = plan_curve_stream(sizes, closed, 4, 4, 2000);
  expect_exact_cover(plan, 2000);
  bool whole_group = false, window = false;
  for (const CurveChunk& chunk : plan.chunks) {
    whole_group |= chunk.parts.size() > 1;
    for (const CurvePart& part : chunk.parts) window |= part.window;
  }
  EXPECT_TRUE(whole_group);
  EXPECT_TRUE(window);
}

TEST(CurveStreamPlan, HugeJobsArePlannedWithoutOverflowOrRefusedUpFront) {
  // 4 * 2^40 outputs in chunks of 2^26: 65,536 windows of equal size, exactly covered.
  const CurveStreamPlan deep = plan_curve_stream({4}, {1}, 4, 40, std::uint64_t{1} << 26);
  EXPECT_EQ(deep.offsets.back(), std::uint64_t{4} << 40);
  expect_exact_cover(deep, std::uint64_t{1} << 26);
  // Beyond 2^44 outputs, or 2^24 chunks, nothing is built.
  EXPECT_THROW(plan_curve_stream({4}, {1}, 4, 44, std::uint64_t{1} << 26), CapacityError);
  EXPECT_THROW(plan_curve_stream({4}, {1}, 4, 40, 4096), CapacityError);
  EXPECT_THROW(plan_piece_stream(1, 3, 40, 1u << 20), CapacityError);
}

TEST(CurveStreamPlan, LevelZeroIsCutIntoWindowsToo) {
  const CurveStreamPlan plan = plan_curve_stream({1000, 3}, {0, 1}, 4, 0, 100);
  expect_exact_cover(plan, 100);
  EXPECT_GE(plan.chunks.size(), 10u);
  for (const CurveChunk& chunk : plan.chunks)
    for (const CurvePart& part : chunk.parts)
      if (part.window) {
        EXPECT_EQ(part.count, part.keep);  // no halo without levels
      }
}

TEST(CurveStreamPlan, TooSmallChunksAreRefused) {
  EXPECT_THROW(plan_curve_stream({100}, {0}, 4, 3, 63), CapacityError);
}

TEST(PieceStreamPlan, SubtreesBelowTheSplitLevel) {
  // 2 roots, 3 maps, 10 levels; chunks of 1000 pieces: subtrees of 3^6 = 729, split level 4.
  const PieceStreamPlan plan = plan_piece_stream(2, 3, 10, 1000);
  EXPECT_EQ(plan.split_level, 4);
  EXPECT_EQ(plan.split_pieces, 2u * 81);
  EXPECT_EQ(plan.pieces, 2u * 59049);
  std::uint64_t next = 0;
  for (const PieceChunk& chunk : plan.chunks) {
    EXPECT_EQ(chunk.first, next);
    EXPECT_LE(chunk.count * 729, 1000u);
    next += chunk.count;
  }
  EXPECT_EQ(next, plan.split_pieces);
  // Everything fits: no split, one chunk.
  const PieceStreamPlan whole = plan_piece_stream(5, 2, 3, 40);
  EXPECT_EQ(whole.split_level, 0);
  ASSERT_EQ(whole.chunks.size(), 1u);
  EXPECT_EQ(whole.chunks[0].count, 5u);
}

}  // namespace
}  // namespace subdiv::test
