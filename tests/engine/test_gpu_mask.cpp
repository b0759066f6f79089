// The Vulkan mask kernel against the CPU reference: random batches, every split, both paths.
#include <gtest/gtest.h>

#include <cstdlib>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/tolerance.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

struct MaskCase {
  MaskScheme scheme;
  int dim;
  int levels;
};

std::vector<MaskCase> mask_cases() {
  std::vector<MaskCase> cases;
  for (int degree = 0; degree <= 5; ++degree)
    cases.push_back({MaskScheme::bspline(degree), 1 + degree % 4, 1 + (degree * 3) % 7});
  cases.push_back({MaskScheme::four_point(), 2, 5});
  cases.push_back({MaskScheme::bspline(3), 4, 10});
  cases.push_back({MaskScheme::bspline(2), 3, 0});
  cases.push_back({MaskScheme::from_coefficients({1, 2, 2, 2, 1}, 4, "custom"), 2, 4});
  // K = 98 (affine: each phase sums 49/49): the generic, not unrolled path.
  cases.push_back({MaskScheme::from_coefficients(std::vector<double>(98, 1.0), 49, "long"), 3, 3});
  return cases;
}

// Shortest valid open curve for this mask (K - 1 points) up to a few hundred points; sizes are
// random so that the output is rarely a multiple of the workgroup size.
CurveBatch batch_for(std::mt19937_64& rng, const MaskCase& c, int count, double centre) {
  const int shortest = std::max(1, c.scheme.support() - 1);
  const int longest = c.levels >= 8 ? 40 : 300;
  CurveBatch batch = random_curves(rng, c.dim, count, shortest, longest, 0.5, centre, 1.0);
  // Make sure the edge sizes are there: the shortest open curve and a one-point closed curve.
  std::vector<double> tiny(static_cast<std::size_t>(shortest) * c.dim, centre);
  batch.add_curve(tiny, false);
  batch.add_curve(std::vector<double>(static_cast<std::size_t>(c.dim), centre + 0.5), true);
  return batch;
}

class GpuMask : public GpuTest, public ::testing::WithParamInterface<Precision> {
 protected:
  // Every mask case on both kernels (the plain one small jobs get, and the unrolled one:
  // threshold 0), on data near 0 and far from it, against the reference: every level with
  // `all_levels`, else the last (the only one a job with fused levels returns).
  void match_reference(bool all_levels) {
    const Precision precision = GetParam();
    for (const char* unroll_from : {"1000000000", "0"})
      for (const MaskCase& c : mask_cases()) {
        if (!all_levels && c.levels < 2) continue;  // nothing to fuse
        ScopedEnv unroll("SUBDIV_UNROLL_FROM", unroll_from);
        for (double centre : {0.0, 1.0e4}) {
          const std::uint64_t seed = fresh_seed();
          SCOPED_TRACE(seed_note(seed) + ", " + c.scheme.name + ", dim " + std::to_string(c.dim) +
                       ", levels " + std::to_string(c.levels) + ", centre " +
                       std::to_string(centre) + ", unrolled from " + unroll_from + " points");
          std::mt19937_64 rng(seed);
          const CurveBatch input = batch_for(rng, c, 7, centre);
          RefineOptions options;
          options.levels = c.levels;
          options.precision = precision;
          options.all_levels = all_levels;
          const CurveResult gpu_result = gpu().refine(c.scheme, input, options);
          const auto cpu = reference::refine_curves(c.scheme, input, c.levels, all_levels);
          ASSERT_EQ(gpu_result.levels.size(), cpu.size());
          for (std::size_t i = 0; i < cpu.size(); ++i) {
            const int l = all_levels ? static_cast<int>(i) : c.levels;
            ASSERT_EQ(gpu_result.levels[i].offsets, cpu[i].offsets) << "level " << l;
            // A two-level mask's sums round like two levels' (its growth is at most growth^2).
            const double tol = tolerance(precision, l, c.scheme.growth(), max_abs(input.coords));
            EXPECT_LE(max_abs_diff(gpu_result.levels[i].coords, cpu[i].coords), tol)
                << "level " << l;
          }
        }
      }
  }
};

TEST_P(GpuMask, RandomBatchesMatchReference) { match_reference(true); }

// Pairs of levels fused into one dispatch (the two-level mask, four outputs per input) on both
// kernels. Odd level counts make their first level alone.
TEST_P(GpuMask, FusedPairsMatchReference) {
  ScopedEnv fuse("SUBDIV_FUSE_MASKS", "1");
  match_reference(false);
}

TEST_P(GpuMask, LastLevelOnlyByDefault) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const MaskScheme scheme = MaskScheme::bspline(3);
  const CurveBatch input = random_curves(rng, 2, 5, 4, 50, 0.5);
  RefineOptions options;
  options.levels = 3;
  options.precision = GetParam();
  const CurveResult result = gpu().refine(scheme, input, options);
  ASSERT_EQ(result.levels.size(), 1u);
  const auto cpu = reference::refine_curves(scheme, input, 3);
  ASSERT_EQ(result.last().offsets, cpu[0].offsets);
  EXPECT_LE(max_abs_diff(result.last().coords, cpu[0].coords),
            tolerance(GetParam(), 3, 1.0, max_abs(input.coords)));
}

INSTANTIATE_TEST_SUITE_P(Precisions, GpuMask, ::testing::Values(Precision::F32, Precision::F64),
                         [](const auto& info) {
                           return info.param == Precision::F32 ? "f32" : "f64";
                         });

// Lowered limits force levels over many bindings and dispatches, including pieces of single
// long curves (closed ones wrap through the tail binding): the results must be bit-identical.
TEST_F(GpuTest, SplitLevelsAreIdenticalToUnsplit) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  for (int degree : {1, 3, 5}) {
    const MaskScheme scheme = MaskScheme::bspline(degree);
    // Fused (below), 1-D and 3-D take groups of three levels with blocks of 32 outputs, 2-D
    // groups of four with blocks of 32.
    for (int dim : {1, 2, 3}) {
      // The unrolled kernel for degrees 3 and 5, the plain one for degree 1.
      ScopedEnv unroll("SUBDIV_UNROLL_FROM", degree == 1 ? "1000000000" : "0");
      CurveBatch input = random_curves(rng, dim, 40, degree + 1, 200, 0.5, 3.0, 2.0);
      input.add_curve(random_curves(rng, dim, 1, 3000, 3000, 0.0).coords, true);
      input.add_curve(random_curves(rng, dim, 1, 2500, 2500, 0.0).coords, false);
      // Every level one by one, and the last of 5 levels made by fused groups (1 + 4, 2 + 3).
      for (const char* fuse : {"0", "1"}) {
        ScopedEnv fusion("SUBDIV_FUSE_MASKS", fuse);
        RefineOptions options;
        options.all_levels = fuse == std::string("0");
        options.levels = options.all_levels ? 4 : 5;
        const CurveResult whole = gpu().refine(scheme, input, options);
        for (const auto& [range, groups] :
             {std::pair{"16K", "65535"}, std::pair{"1G", "3"}, std::pair{"24K", "2"}}) {
          SCOPED_TRACE(std::string("storage range ") + range + ", workgroups " + groups +
                       ", degree " + std::to_string(degree) + ", dim " + std::to_string(dim) +
                       ", fused " + fuse);
          ScopedEnv r("SUBDIV_MAX_STORAGE_RANGE", range);
          ScopedEnv g("SUBDIV_MAX_WORKGROUP_COUNT", groups);
          const CurveResult split = gpu().refine(scheme, input, options);
          ASSERT_EQ(split.levels.size(), whole.levels.size());
          for (std::size_t l = 0; l < whole.levels.size(); ++l)
            EXPECT_EQ(split.levels[l].coords, whole.levels[l].coords) << "level " << l;
        }
      }
    }
  }
}

// The staging path that discrete GPUs take (device memory not host-visible), run on lavapipe.
TEST(GpuStaging, StagingPathMatchesDirectPath) {
  ScopedEnv staging("SUBDIV_FORCE_STAGING", "1");
  RefinerOptions ro;
  ro.validation = true;
  ro.pipeline_cache_dir = "-";
  Refiner staged(ro);
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const MaskScheme scheme = MaskScheme::bspline(2);
  const CurveBatch input = random_curves(rng, 2, 9, 3, 120, 0.5);
  RefineOptions options;
  options.levels = 5;
  options.all_levels = true;
  const CurveResult result = staged.refine(scheme, input, options);
  const auto cpu = reference::refine_curves(scheme, input, 5, true);
  for (std::size_t l = 0; l < cpu.size(); ++l)
    EXPECT_LE(max_abs_diff(result.levels[l].coords, cpu[l].coords),
              tolerance(Precision::F32, static_cast<int>(l), 1.0, max_abs(input.coords)));
  {
    // What a discrete GPU does with a large job: the unrolled kernel, levels fused in pairs.
    ScopedEnv unroll("SUBDIV_UNROLL_FROM", "0");
    ScopedEnv fuse("SUBDIV_FUSE_MASKS", "1");
    options.all_levels = false;
    const CurveBatch last = staged.refine(scheme, input, options).last();
    EXPECT_LE(max_abs_diff(last.coords, cpu.back().coords),
              tolerance(Precision::F32, 5, 1.0, max_abs(input.coords)));
  }
  const ValidationReport report = staged.validation_report();
  EXPECT_EQ(report.errors + report.warnings, 0)
      << (report.messages.empty() ? "" : report.messages[0]);
}

TEST_F(GpuTest, EmptyBatchGivesEmptyResult) {
  CurveBatch empty;
  RefineOptions options;
  options.levels = 3;
  const CurveResult result = gpu().refine(MaskScheme::bspline(3), empty, options);
  ASSERT_EQ(result.levels.size(), 1u);
  EXPECT_EQ(result.last().curve_count(), 0u);
  EXPECT_TRUE(result.last().coords.empty());
}

TEST_F(GpuTest, TooShortOpenCurveIsRefused) {
  CurveBatch input;
  input.add_curve(std::vector<double>{0, 0, 1, 1, 2, 0}, false);  // 3 points, cubic needs 4
  RefineOptions options;
  options.levels = 1;
  try {
    gpu().refine(MaskScheme::bspline(3), input, options);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("curves[0]"), std::string::npos) << e.what();
  }
}

TEST_F(GpuTest, OutputBeyondTheMemoryLimitIsRefusedUpFront) {
  CurveBatch input;
  input.add_curve(std::vector<double>(200, 1.0), true);
  RefineOptions options;
  options.levels = 20;
  options.memory_limit = 64u << 20;
  try {
    gpu().refine(MaskScheme::bspline(3), input, options);
    FAIL() << "expected a CapacityError";
  } catch (const CapacityError& e) {
    EXPECT_GT(e.needed_bytes(), std::uint64_t{64} << 20);
    EXPECT_NE(std::string(e.what()).find("MiB"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace subdiv::test

namespace subdiv::test {
namespace {

TEST_F(GpuTest, SummaryDescribesTheJobWithoutRunningIt) {
  CurveBatch input;
  input.add_curve(std::vector<double>{0, 0, 10, 0, 20, 0, 30, 0, 40, 0}, false);  // N = 5
  RefineOptions options;
  options.levels = 2;
  for (const char* fuse : {"0", "1"}) {
    SCOPED_TRACE(std::string("SUBDIV_FUSE_MASKS=") + fuse);
    ScopedEnv fusion("SUBDIV_FUSE_MASKS", fuse);
    const JobSummary summary = gpu().summarize(MaskScheme::bspline(3), input, options);
    ASSERT_EQ(summary.levels.size(), 3u);
    EXPECT_EQ(summary.levels[0].points, 5u);
    EXPECT_EQ(summary.levels[1].points, 7u);  // 2N - 3
    EXPECT_EQ(summary.levels[2].points, 11u);
    EXPECT_EQ(summary.levels[0].dispatches, 0u);
    if (fuse == std::string("0")) {
      EXPECT_EQ(summary.levels[1].dispatches, 1u);
      EXPECT_GE(summary.levels[1].bytes, 7u * 2 * 4);
      EXPECT_FALSE(summary.levels[1].fused);
    } else {  // the level between a fused pair: never dispatched alone, never held
      EXPECT_EQ(summary.levels[1].dispatches, 0u);
      EXPECT_EQ(summary.levels[1].bytes, 0u);
      EXPECT_TRUE(summary.levels[1].fused);
    }
    EXPECT_FALSE(summary.levels[2].fused);
    EXPECT_EQ(summary.levels[2].dispatches, 1u);
    EXPECT_GE(summary.levels[2].bytes, 11u * 2 * 4);
    EXPECT_GT(summary.device_bytes, 0u);
    EXPECT_EQ(summary.device, gpu().device()->name);
  }
}

}  // namespace
}  // namespace subdiv::test

namespace subdiv::test {
namespace {

// Many short curves (each in its own slot, mixed open and closed, of the shortest lengths)
// in one batch: every point against the reference.
TEST_F(GpuTest, ABatchOfManyShortCurvesMatchesTheReference) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const MaskScheme scheme = MaskScheme::bspline(3);
  const CurveBatch input = random_curves(rng, 2, 200000, 4, 9, 0.4);
  RefineOptions options;
  options.levels = 2;
  const CurveResult result = gpu().refine(scheme, input, options);
  const CurveBatch expected = reference::refine_curves(scheme, input, 2)[0];
  ASSERT_EQ(result.last().offsets, expected.offsets);
  EXPECT_LE(max_abs_diff(result.last().coords, expected.coords),
            tolerance(Precision::F32, 2, 1.0, max_abs(input.coords)));
}

}  // namespace
}  // namespace subdiv::test

namespace subdiv::test {
namespace {

// A small allocation limit spreads the job's buffers over several allocations (identical
// results); a level larger than one allocation, or a job beyond the device memory, is refused
// up front with the size it needs.
TEST_F(GpuTest, AllocationAndMemoryLimitsFromTheEnvironment) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const MaskScheme scheme = MaskScheme::bspline(2);
  const CurveBatch input = random_curves(rng, 3, 20, 3, 400, 0.5);
  RefineOptions options;
  options.levels = 4;
  options.all_levels = true;
  const CurveResult whole = gpu().refine(scheme, input, options);
  {
    ScopedEnv allocation("SUBDIV_MAX_ALLOCATION", "1M");  // each level fits, the job does not
    const CurveResult spread = gpu().refine(scheme, input, options);
    for (std::size_t l = 0; l < whole.levels.size(); ++l)
      EXPECT_EQ(spread.levels[l].coords, whole.levels[l].coords) << "level " << l;
    options.levels = 9;
    EXPECT_THROW(gpu().refine(scheme, input, options), CapacityError);
    options.levels = 4;
  }
  ScopedEnv memory("SUBDIV_DEVICE_MEMORY", "64K");
  try {
    gpu().refine(scheme, input, options);
    FAIL() << "expected a CapacityError";
  } catch (const CapacityError& e) {
    EXPECT_GT(e.needed_bytes(), 64u << 10);
    EXPECT_NE(std::string(e.what()).find("64.0 KiB"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace subdiv::test
