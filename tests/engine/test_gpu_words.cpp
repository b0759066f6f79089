// Float32 kernels that move each vec4 as two 64-bit words (the f32w variants) or read it as a
// texel and write it as two words (f32t, used on CPU devices) compute exactly what the vec4
// ones do: the same bits, the same addresses, only another access. Each job runs on three
// devices' worth of Refiners (SUBDIV_WORDS64=1 with and without SUBDIV_TEXEL_INPUT=0, and
// SUBDIV_WORDS64=0), and the results must agree bit for bit (and be what the reference says,
// within tolerance).
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <string>

#include "subdiv/reference.hpp"
#include "subdiv/tolerance.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

// A validated Refiner made while SUBDIV_WORDS64 and SUBDIV_TEXEL_INPUT have the given values.
std::unique_ptr<Refiner> refiner_with(const char* words64, const char* texel_input) {
  ScopedEnv words("SUBDIV_WORDS64", words64);
  ScopedEnv texels("SUBDIV_TEXEL_INPUT", texel_input);
  RefinerOptions options;
  options.validation = true;
  options.pipeline_cache_dir = "-";
  return std::make_unique<Refiner>(options);
}

class Words64 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    wide_ = refiner_with("1", "1").release();
    words_ = refiner_with("1", "0").release();
    narrow_ = refiner_with("0", "1").release();
  }
  static void TearDownTestSuite() {
    delete wide_;
    delete words_;
    delete narrow_;
  }
  void TearDown() override {
    for (Refiner* r : {wide_, words_, narrow_}) {
      const ValidationReport report = r->validation_report();
      EXPECT_EQ(report.errors + report.warnings, 0)
          << (report.messages.empty() ? "" : report.messages[0]);
    }
  }
  // The float32 kernel's suffix the device gets when asked for 64-bit words, with texel input
  // unless `texels` is false.
  static std::string wide_suffix(bool texels = true) {
    if (!wide_->device()->int64) return "_f32";
    return texels && wide_->device()->texel_input ? "_f32t" : "_f32w";
  }

  static Refiner* wide_;    // texels in, 64-bit words out, where the device can
  static Refiner* words_;   // 64-bit words both ways
  static Refiner* narrow_;  // vec4s of four floats
};
Refiner* Words64::wide_ = nullptr;
Refiner* Words64::words_ = nullptr;
Refiner* Words64::narrow_ = nullptr;

TEST_F(Words64, TheVariableChoosesTheKernel) {
  CurveBatch curve;
  curve.add_curve(std::vector<double>{0, 0, 1, 0, 1, 1, 0, 1}, true);
  RefineOptions options;
  options.levels = 3;
  EXPECT_EQ(wide_->summarize(MaskScheme::bspline(3), curve, options).kernel,
            "mask_level" + wide_suffix());
  EXPECT_EQ(words_->summarize(MaskScheme::bspline(3), curve, options).kernel,
            "mask_level" + wide_suffix(false));
  EXPECT_EQ(narrow_->summarize(MaskScheme::bspline(3), curve, options).kernel, "mask_level_f32");
  std::mt19937_64 rng(1);
  const PieceBatch triangle = random_pieces(rng, 2, 3, 1);
  EXPECT_EQ(wide_->summarize(IfsScheme::sierpinski(), triangle, options).kernel,
            "ifs_unrolled" + wide_suffix());
  EXPECT_EQ(words_->summarize(IfsScheme::sierpinski(), triangle, options).kernel,
            "ifs_unrolled" + wide_suffix(false));
  EXPECT_EQ(narrow_->summarize(IfsScheme::sierpinski(), triangle, options).kernel,
            "ifs_unrolled_f32");
  options.indexed = true;  // an indexed mesh too
  EXPECT_EQ(wide_->summarize(IfsScheme::four_thirds(true), triangle, options).kernel,
            "ifs_unrolled" + wide_suffix());
  EXPECT_EQ(narrow_->summarize(IfsScheme::four_thirds(true), triangle, options).kernel,
            "ifs_unrolled_f32");
  options.indexed = false;
  if (wide_->device()->float64) {  // float64 data is already moved in 64-bit components
    options.precision = Precision::F64;
    EXPECT_EQ(wide_->summarize(MaskScheme::bspline(3), curve, options).kernel,
              wide_->device()->texel_input ? "mask_level_f64t" : "mask_level_f64");
    EXPECT_EQ(words_->summarize(MaskScheme::bspline(3), curve, options).kernel, "mask_level_f64");
  }
}

TEST_F(Words64, MaskKernelsAgreeBitForBit) {
  // The unrolled kernel (every job, threshold 0), one level at a time and in fused pairs.
  ScopedEnv unroll("SUBDIV_UNROLL_FROM", "0");
  const MaskScheme schemes[] = {MaskScheme::bspline(1), MaskScheme::bspline(3),
                                MaskScheme::bspline(5), MaskScheme::four_point()};
  for (const char* fuse : {"0", "1"}) {
    ScopedEnv fusion("SUBDIV_FUSE_MASKS", fuse);
    for (const MaskScheme& scheme : schemes)
      for (int dim = 1; dim <= 4; ++dim) {
        if (scheme.name != "bspline degree 3" && dim % 2 == 1)
          continue;  // fewer pipelines to compile
        const std::uint64_t seed = fresh_seed();
        SCOPED_TRACE(seed_note(seed) + ", " + scheme.name + ", dim " + std::to_string(dim) +
                     ", SUBDIV_FUSE_MASKS=" + fuse);
        std::mt19937_64 rng(seed);
        const CurveBatch input =
            random_curves(rng, dim, 5, scheme.support() - 1, 200, 0.5, 0.0, 1.0);
        RefineOptions options;
        options.levels = 1 + static_cast<int>(rng() % 5);
        const CurveBatch wide = wide_->refine(scheme, input, options).last();
        const CurveBatch words = words_->refine(scheme, input, options).last();
        const CurveBatch narrow = narrow_->refine(scheme, input, options).last();
        ASSERT_EQ(wide.offsets, narrow.offsets);
        EXPECT_EQ(wide.coords, narrow.coords);  // exactly: doubles from identical floats
        EXPECT_EQ(words.coords, narrow.coords);
        const auto cpu = reference::refine_curves(scheme, input, options.levels, false);
        EXPECT_LE(
            max_abs_diff(wide.coords, cpu.back().coords),
            tolerance(Precision::F32, options.levels, scheme.growth(), max_abs(input.coords)));
      }
  }
}

// Float64 read as texels (words_ reads storage buffers): the unrolled and the plain mask
// kernel, and the unrolled IFS kernel.
TEST_F(Words64, Float64KernelsAgreeBitForBit) {
  ASSERT_TRUE(wide_->device()->float64) << "the float64 suites need shaderFloat64, as the others";
  RefineOptions options;
  options.precision = Precision::F64;
  for (const char* unroll_from : {"0", "100000000"}) {
    ScopedEnv unroll("SUBDIV_UNROLL_FROM", unroll_from);
    for (int dim : {2, 3}) {
      const std::uint64_t seed = fresh_seed();
      SCOPED_TRACE(seed_note(seed) + ", dim " + std::to_string(dim) +
                   ", SUBDIV_UNROLL_FROM=" + unroll_from);
      std::mt19937_64 rng(seed);
      const MaskScheme scheme = MaskScheme::bspline(3);
      const CurveBatch input = random_curves(rng, dim, 4, scheme.support() - 1, 150, 0.5, 0.0, 1.0);
      options.levels = 1 + static_cast<int>(rng() % 4);
      const CurveBatch wide = wide_->refine(scheme, input, options).last();
      const CurveBatch words = words_->refine(scheme, input, options).last();
      ASSERT_EQ(wide.offsets, words.offsets);
      EXPECT_EQ(wide.coords, words.coords);
      const auto cpu = reference::refine_curves(scheme, input, options.levels, false);
      EXPECT_LE(max_abs_diff(wide.coords, cpu.back().coords),
                tolerance(Precision::F64, options.levels, scheme.growth(), max_abs(input.coords)));
    }
  }
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed) + ", Sierpinski");
  std::mt19937_64 rng(seed);
  const PieceBatch pieces = random_pieces(rng, 2, 3, 1 + static_cast<int>(rng() % 9));
  options.levels = 1 + static_cast<int>(rng() % 5);
  EXPECT_EQ(wide_->refine(IfsScheme::sierpinski(), pieces, options).last().coords,
            words_->refine(IfsScheme::sierpinski(), pieces, options).last().coords);
}

TEST_F(Words64, IfsKernelsAgreeBitForBit) {
  const IfsScheme schemes[] = {IfsScheme::sierpinski(), IfsScheme::four_thirds(true),
                               IfsScheme::bezier(3)};
  for (const char* fuse : {"0", "1"}) {
    ScopedEnv fusion("SUBDIV_FUSE_IFS", fuse);
    for (const IfsScheme& scheme : schemes)
      for (int dim = 1; dim <= 3; ++dim) {
        // Fewer pipelines to compile: the fused four maps take seconds on lavapipe.
        if (dim != 2 && (scheme.map_count() > 3 || fuse == std::string("1"))) continue;
        const std::uint64_t seed = fresh_seed();
        SCOPED_TRACE(seed_note(seed) + ", " + scheme.name + ", dim " + std::to_string(dim) +
                     ", SUBDIV_FUSE_IFS=" + fuse);
        std::mt19937_64 rng(seed);
        const PieceBatch input =
            random_pieces(rng, dim, scheme.tuple_size, 1 + static_cast<int>(rng() % 9));
        RefineOptions options;
        options.levels = 1 + static_cast<int>(rng() % 5);
        const PieceBatch wide = wide_->refine(scheme, input, options).last();
        const PieceBatch words = words_->refine(scheme, input, options).last();
        const PieceBatch narrow = narrow_->refine(scheme, input, options).last();
        EXPECT_EQ(wide.coords, narrow.coords);
        EXPECT_EQ(words.coords, narrow.coords);
        // The indexed mesh: in words its rows are stored as computed (DIRECT), in vec4s from
        // the row array; both with each group's rows on whole 64-byte lines. (Level by level
        // and in 2-D only: each of its kernels takes seconds to compile on lavapipe.)
        if (fuse == std::string("0") && dim == 2) {
          EXPECT_EQ(wide_->refine_indexed(scheme, input, options).coords,
                    narrow_->refine_indexed(scheme, input, options).coords);
        }
        const auto cpu = reference::refine_pieces(scheme, input, options.levels);
        EXPECT_LE(
            max_abs_diff(wide.coords, cpu.back().coords),
            tolerance(Precision::F32, options.levels, scheme.growth(), max_abs(input.coords)));
      }
  }
}

// A large last level of groups of an odd number of vec4s (Sierpinski: 9, or 27 fused) gets a
// pipeline of its own that stores its vec4s in pairs, its groups on whole lines (from 2^18
// points: L = 11 of two roots holds 1,062,882): the same bits as the vec4 kernels, level by
// level and fused.
TEST_F(Words64, LargeIfsLastLevelsAgreeBitForBit) {
  for (const char* fuse : {"0", "1"}) {
    ScopedEnv fusion("SUBDIV_FUSE_IFS", fuse);
    const std::uint64_t seed = fresh_seed();
    SCOPED_TRACE(seed_note(seed) + ", SUBDIV_FUSE_IFS=" + fuse);
    std::mt19937_64 rng(seed);
    const PieceBatch input = random_pieces(rng, 2, 3, 2);
    RefineOptions options;
    options.levels = 11;
    const PieceBatch wide = wide_->refine(IfsScheme::sierpinski(), input, options).last();
    EXPECT_EQ(wide.coords, narrow_->refine(IfsScheme::sierpinski(), input, options).last().coords);
    const auto cpu = reference::refine_pieces(IfsScheme::sierpinski(), input, options.levels);
    EXPECT_LE(max_abs_diff(wide.coords, cpu.back().coords),
              tolerance(Precision::F32, options.levels, IfsScheme::sierpinski().growth(),
                        max_abs(input.coords)));
  }
}

}  // namespace
}  // namespace subdiv::test
