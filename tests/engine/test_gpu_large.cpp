// Jobs at full size on the device, not through the limit overrides: outputs over 128 MiB (more
// than one storage-buffer binding on lavapipe) and a level that needs more than 65,535
// workgroups, checked point by point against the CPU reference.
#include <gtest/gtest.h>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/tolerance.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

class GpuLarge : public GpuTest {};

TEST_F(GpuLarge, BezierOutputOver128MiBWithALevelOfMoreThan65535Groups) {
  // Degree 15: r = 16 and 32 rows, too many to unroll, so the generic kernel runs one
  // invocation per row of a parent: level 21 has 2^20 parents x 32 rows / 256 = 131,072
  // workgroups, and 2^21 pieces of 16 points in 2-D are 256 MiB of float32.
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const IfsScheme scheme = IfsScheme::bezier(15);
  const PieceBatch input = random_pieces(rng, 2, 16, 1, 0.0, 10.0);
  RefineOptions options;
  options.levels = 21;
  const JobSummary summary = gpu().summarize(scheme, input, options);
  ASSERT_GT(summary.levels.back().bytes, std::uint64_t{128} << 20);
  const DeviceInfo& device = *gpu().device();
  const std::uint64_t groups = (std::uint64_t{1} << 20) * 32 / 256;
  if (device.max_workgroup_count_x <= 65535) {
    EXPECT_GT(summary.levels.back().dispatches, 1u) << "the level must be split";
  }
  ASSERT_GT(groups, 65535u);

  const PieceBatch gpu_result = gpu().refine(scheme, input, options).last();
  const PieceBatch reference = reference::refine_pieces(scheme, input, options.levels).back();
  ASSERT_EQ(gpu_result.coords.size(), reference.coords.size());
  const double tol =
      tolerance(Precision::F32, options.levels, scheme.growth(), max_abs(input.coords));
  EXPECT_LE(max_abs_diff(gpu_result.coords, reference.coords), tol);
}

TEST_F(GpuLarge, CurveOutputOver128MiBAcrossSplitDispatches) {
  // A closed cubic B-spline of 1,030 points at level 14: 16.9 M points, 135 MB of float32 in
  // 2-D; with at most 4,000 workgroups per dispatch its last level (4,120 groups of 256
  // blocks) is cut in two, so both the binding and the dispatch splits run at full size.
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  CurveBatch input = random_curves(rng, 2, 1, 1030, 1030, 1.0, 0.0, 100.0);
  const MaskScheme scheme = MaskScheme::bspline(3);
  RefineOptions options;
  options.levels = 14;
  ScopedEnv groups("SUBDIV_MAX_WORKGROUP_COUNT", "4000");
  RefinerOptions validated;
  validated.validation = true;
  Refiner refiner(validated);
  const JobSummary summary = refiner.summarize(scheme, input, options);
  ASSERT_GT(summary.levels.back().bytes, std::uint64_t{128} << 20);
  EXPECT_GT(summary.levels.back().dispatches, 1u);
  const CurveBatch gpu_result = refiner.refine(scheme, input, options).last();
  const CurveBatch reference = reference::refine_curves(scheme, input, options.levels).back();
  EXPECT_LE(max_abs_diff(gpu_result.coords, reference.coords),
            tolerance(Precision::F32, options.levels, scheme.growth(), max_abs(input.coords)));
  EXPECT_EQ(refiner.validation_report().errors + refiner.validation_report().warnings, 0);
}

}  // namespace
}  // namespace subdiv::test
