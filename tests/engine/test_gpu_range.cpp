// No result is ever inf or NaN: float32 inputs beyond float32's range are refused, and results
// that overflow on the way are refused with the curve (or root piece) and the level, whole and
// streamed, on the GPU and on the CPU reference.
#include <gtest/gtest.h>

#include <cfloat>

#include "subdiv/error.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

// Values times four per level: 1e37 leaves float32's range at level 3 (1.6e38 after 2 levels,
// 6.4e38 after 3), and 1e305 leaves float64's at level 6 (4.1e308).
MaskScheme quadrupling() { return MaskScheme::from_coefficients({2, 4, 2}); }

CurveBatch square_with(double big) {
  CurveBatch batch;
  batch.dim = 2;
  batch.add_curve(std::vector{0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0}, true);
  batch.add_curve(std::vector{0.0, 0.0, big, 0.0, 1.0, 1.0, 0.0, 1.0}, true);
  return batch;
}

RefineOptions options_for(int levels, Precision precision) {
  RefineOptions options;
  options.levels = levels;
  options.precision = precision;
  options.allow_non_affine = true;
  return options;
}

class Drop : public ResultSink {
 public:
  void begin(const ResultLayout&) override {}
  void write(std::span<const double>) override { ++writes; }
  int writes = 0;
};

const std::string kF32Overflow =
    "curves[1]: level 5 holds inf, beyond float32's range (3.40282347e+38); its values overflow "
    "on the way, from level 3; precision f64 holds them, or scale the input down";

class RangeOnGpu : public GpuTest {};

TEST_F(RangeOnGpu, WholeJobOverflowNamesTheCurveAndLevel) {
  EXPECT_EQ(input_error([&] {
              gpu().refine(quadrupling(), square_with(1e37), options_for(5, Precision::F32));
            }),
            kF32Overflow);
  // Every level returned: level 3 is the first that holds it.
  RefineOptions all = options_for(5, Precision::F32);
  all.all_levels = true;
  EXPECT_EQ(input_error([&] { gpu().refine(quadrupling(), square_with(1e37), all); }),
            "curves[1]: level 3 holds inf, beyond float32's range (3.40282347e+38); precision "
            "f64 holds them, or scale the input down");
  // Two levels stay in range.
  const CurveResult fine =
      gpu().refine(quadrupling(), square_with(1e37), options_for(2, Precision::F32));
  EXPECT_GT(max_abs(fine.last().coords), 1e38);
  EXPECT_LE(max_abs(fine.last().coords), static_cast<double>(FLT_MAX));
}

TEST_F(RangeOnGpu, StreamedJobOverflowStopsBeforeTheBadChunk) {
  RefineOptions options = options_for(5, Precision::F32);
  options.max_chunk_points = 64;
  Drop sink;
  EXPECT_EQ(input_error([&] { gpu().stream(quadrupling(), square_with(1e37), options, sink); }),
            kF32Overflow);
}

TEST_F(RangeOnGpu, Float32InputsBeyondItsRangeAreRefused) {
  EXPECT_EQ(input_error([&] {
              gpu().refine(quadrupling(), square_with(1e39), options_for(1, Precision::F32));
            }),
            "curves[1]: point 1 has the coordinate 1e+39, beyond float32's range "
            "(3.40282347e+38); use precision f64");
  PieceBatch pieces;
  pieces.dim = 2;
  pieces.tuple_size = 3;
  pieces.coords = {0, 0, 1, 0, 0, 1, 0, 0, -4e38, 0, 0, 1};
  EXPECT_EQ(input_error([&] {
              gpu().refine(IfsScheme::sierpinski(), pieces, options_for(1, Precision::F32));
            }),
            "pieces[1]: the coordinate -4e+38 is beyond float32's range (3.40282347e+38); use "
            "precision f64");
}

TEST_F(RangeOnGpu, FractalOverflowNamesTheRootPiece) {
  // Non-affine maps that double every point: 2e37 * 2^5 leaves float32's range at level 5.
  IfsScheme doubling = IfsScheme::sierpinski();
  for (double& w : doubling.rows) w *= 2;
  PieceBatch pieces;
  pieces.dim = 2;
  pieces.tuple_size = 3;
  pieces.coords = {0, 0, 1, 0, 0, 1, 0, 0, 2e37, 0, 0, 1};
  const std::string error =
      input_error([&] { gpu().refine(doubling, pieces, options_for(6, Precision::F32)); });
  EXPECT_TRUE(HasSubstr(error, "pieces[1]: level 6 holds inf, beyond float32's range"));
  EXPECT_TRUE(HasSubstr(error, "from level 5;"));
}

TEST(RangeOnCpu, ReferenceOverflowsFloat64Too) {
  Refiner cpu(RefinerOptions{.backend = Backend::Cpu});
  EXPECT_EQ(input_error([&] {
              cpu.refine(quadrupling(), square_with(1e305), options_for(7, Precision::F64));
            }),
            "curves[1]: level 7 holds inf, beyond float64's range (1.79769313e+308); its values "
            "overflow on the way, from level 6; scale the input down");
  // Under f32 the reference's doubles must fit float32: the same error as on the GPU, with
  // the value the reference holds.
  const std::string error = input_error(
      [&] { cpu.refine(quadrupling(), square_with(1e37), options_for(5, Precision::F32)); });
  EXPECT_TRUE(HasSubstr(error, "curves[1]: level 5 holds "));
  EXPECT_TRUE(HasSubstr(error, "from level 3; precision f64 holds them"));
  Drop sink;
  RefineOptions streamed = options_for(7, Precision::F64);
  streamed.max_chunk_points = 64;
  EXPECT_TRUE(
      HasSubstr(input_error([&] { cpu.stream(quadrupling(), square_with(1e305), streamed, sink); }),
                "curves[1]: level 7 holds inf, beyond float64's range"));
}

}  // namespace
}  // namespace subdiv::test
