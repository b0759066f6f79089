// The CPU reference for mask subdivision: the worked examples of docs/conventions.md come out
// exactly; sizes, errors, levels = 0 and short closed curves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <ostream>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/scheme.hpp"
#include "test_support.hpp"

namespace subdiv {
namespace {

using test::HasSubstr;
using test::input_error;

using reference::eta;
using reference::lane_riesenfeld_level;
using reference::mask_level;
using reference::open_level_size;
using reference::refine_curves;

std::vector<double> to_vector(std::span<const double> s) { return {s.begin(), s.end()}; }

// --- (7) The worked examples of docs/conventions.md, exactly
// --------------------------------------------

std::vector<double> tens(int count) {
  std::vector<double> a;
  for (int n = 0; n < count; ++n) a.push_back(10.0 * n);
  return a;
}

void expect_values(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_DOUBLE_EQ(got[i], want[i]) << "index " << i;
}

TEST(WorkedExamples, OpenCubicFivePoints) {
  expect_values(mask_level(MaskScheme::bspline(3).coefficients, tens(5), 1, false),
                {5, 10, 15, 20, 25, 30, 35});
}

TEST(WorkedExamples, ClosedCubicFourPoints) {
  expect_values(mask_level(MaskScheme::bspline(3).coefficients, tens(4), 1, true),
                {25, 15, 5, 5, 10, 15, 20, 25});
}

TEST(WorkedExamples, ClosedFourPointFourPoints) {
  expect_values(mask_level(MaskScheme::four_point().coefficients, tens(4), 1, true),
                {27.5, 30, 15, 0, 2.5, 10, 15, 20});
}

TEST(WorkedExamples, ThroughRefineCurvesToo) {
  CurveBatch batch;
  batch.dim = 1;
  batch.add_curve(tens(5), false);
  batch.add_curve(tens(4), true);
  const CurveBatch out = refine_curves(MaskScheme::bspline(3), batch, 1).back();
  ASSERT_EQ(out.curve_count(), 2u);
  expect_values(to_vector(out.curve(0)), {5, 10, 15, 20, 25, 30, 35});
  expect_values(to_vector(out.curve(1)), {25, 15, 5, 5, 10, 15, 20, 25});
  EXPECT_EQ(out.closed, (std::vector<std::uint8_t>{0, 1}));
}

// The 4-point scheme interpolates: a_n reappears exactly at output 2n + 3 mod 2N.
TEST(WorkedExamples, FourPointInterpolatesClosedCurves) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-5, 5);
  for (int N = 1; N <= 9; ++N) {
    std::vector<double> a(2 * N);
    for (double& x : a) x = coord(rng);
    const std::vector<double> b = mask_level(MaskScheme::four_point().coefficients, a, 2, true);
    for (int n = 0; n < N; ++n)
      for (int c = 0; c < 2; ++c) EXPECT_EQ(b[((2 * n + 3) % (2 * N)) * 2 + c], a[n * 2 + c]);
  }
}

// --- (8) Sizes, errors, levels = 0, short closed curves --------------------------------------

TEST(OpenLevelSize, Values) {
  EXPECT_EQ(open_level_size(5, 5), 7);  // the worked example: 2N - k for degree 3
  EXPECT_EQ(open_level_size(3, 5), 3);  // N = K - 2 is a fixed point
  EXPECT_EQ(open_level_size(2, 5), 1);
  EXPECT_EQ(open_level_size(1, 5), 0);  // 2 - 5 + 2 < 0: clamped to 0
  EXPECT_EQ(open_level_size(1, 2), 2);  // degree 0 doubles
  EXPECT_EQ(open_level_size(0, 2), 0);
  EXPECT_EQ(open_level_size(4, 7), 3);  // the 4-point mask
  EXPECT_EQ(open_level_size(1LL << 40, 3), (1LL << 41) - 1);
}

TEST(RefineCurves, TooFewPointsNamesTheCurveAndWhatItNeeds) {
  CurveBatch batch;
  batch.dim = 2;
  batch.add_curve(std::vector<double>(20, 1.0), false);  // 10 points: fine
  batch.add_curve(std::vector<double>(6, 1.0), false);   // 3 points: N = K - 2 for a cubic
  const MaskScheme cubic = MaskScheme::bspline(3);
  // docs/conventions.md: refining an open curve needs N > K - 2 = 3 points (3 points would stay 3
  // points for ever, on an empty valid domain).
  for (int levels : {1, 5}) {
    try {
      refine_curves(cubic, batch, levels);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_TRUE(HasSubstr(e.what(), "curves[1]: an open curve of 3 points"));
      EXPECT_TRUE(HasSubstr(e.what(), "bspline degree 3"));
      EXPECT_TRUE(HasSubstr(e.what(), "needs at least 4 points"));
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  // The single-level primitive only refuses what leaves nothing: 1 point under support 5.
  EXPECT_EQ(mask_level(cubic.coefficients, std::vector<double>{1, 2}, 1, false).size(), 1u);
  try {
    mask_level(cubic.coefficients, std::vector<double>{1}, 1, false);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "needs at least 2 points"));
  }
  // With 4 points it grows: 4 -> 5 -> 7 -> 11.
  CurveBatch four;
  four.dim = 1;
  four.add_curve(std::vector<double>{1, 2, 3, 4}, false);
  EXPECT_EQ(refine_curves(cubic, four, 3).back().curve_size(0), 11u);
  // A closed curve with no points cannot be refined.
  CurveBatch empty;
  empty.dim = 1;
  empty.add_curve(std::vector<double>{}, true);
  try {
    refine_curves(cubic, empty, 1);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "curves[0]: a closed curve needs at least 1 point"));
  }
  EXPECT_THROW(refine_curves(cubic, four, -1), InputError);
}

TEST(RefineCurves, NeededPointsForEachMask) {
  std::vector<MaskScheme> masks;
  for (int k = 0; k <= 6; ++k) masks.push_back(MaskScheme::bspline(k));
  masks.push_back(MaskScheme::four_point());
  for (const MaskScheme& mask : masks) {
    const int K = mask.support();
    CurveBatch short_curve;
    short_curve.dim = 1;
    short_curve.add_curve(std::vector<double>(K - 2, 0.0), false);
    try {
      refine_curves(mask, short_curve, 1);
      ADD_FAILURE() << "no InputError for " << mask.name;
    } catch (const InputError& e) {
      EXPECT_TRUE(HasSubstr(e.what(), "needs at least " + std::to_string(K - 1) + " points"));
    }
    // K - 1 points: every level adds points, 2N - K + 2 = N + 1 at first.
    CurveBatch enough;
    enough.dim = 1;
    enough.add_curve(std::vector<double>(K - 1, 0.0), false);
    const std::vector<CurveBatch> levels = refine_curves(mask, enough, 6, true);
    for (int L = 1; L <= 6; ++L)
      EXPECT_EQ(static_cast<long long>(levels[L].curve_size(0)),
                open_level_size(static_cast<long long>(levels[L - 1].curve_size(0)), K));
    EXPECT_EQ(levels[1].curve_size(0), static_cast<std::size_t>(K));
  }
}

TEST(RefineCurves, ZeroLevelsReturnsTheInput) {
  CurveBatch batch;
  batch.dim = 3;
  batch.add_curve(std::vector<double>{1, 2, 3}, false);  // one point: too short to refine
  batch.add_curve(std::vector<double>{4, 5, 6, 7, 8, 9}, true);
  for (bool all : {false, true}) {
    const std::vector<CurveBatch> out = refine_curves(MaskScheme::bspline(5), batch, 0, all);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].dim, batch.dim);
    EXPECT_EQ(out[0].coords, batch.coords);
    EXPECT_EQ(out[0].offsets, batch.offsets);
    EXPECT_EQ(out[0].closed, batch.closed);
  }
}

TEST(RefineCurves, AllLevelsReturnsEveryLevelInputFirst) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  const CurveBatch batch = test::random_curves(rng, 3, 6, 6, 12, 0.5);  // open: N >= K - 1 = 6
  const MaskScheme mask = MaskScheme::four_point();
  const std::vector<CurveBatch> all = refine_curves(mask, batch, 3, true);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].coords, batch.coords);
  for (int L = 1; L <= 3; ++L) {
    ASSERT_EQ(all[L].curve_count(), batch.curve_count());
    EXPECT_EQ(all[L].closed, batch.closed);
    for (std::size_t c = 0; c < batch.curve_count(); ++c) {
      const std::vector<double> want =
          mask_level(mask.coefficients, all[L - 1].curve(c), 3, batch.closed[c] != 0);
      EXPECT_EQ(to_vector(all[L].curve(c)), want) << "level " << L << " curve " << c;
      const long long n = static_cast<long long>(all[L - 1].curve_size(c));
      EXPECT_EQ(static_cast<long long>(all[L].curve_size(c)),
                batch.closed[c] ? 2 * n : open_level_size(n, mask.support()));
    }
  }
  const std::vector<CurveBatch> last = refine_curves(mask, batch, 3, false);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last[0].coords, all[3].coords);
  EXPECT_EQ(last[0].offsets, all[3].offsets);
}

// A closed curve of 1 point: every output is that point (each phase of an affine mask sums to 1).
TEST(ShortClosedCurves, OnePointStaysPut) {
  for (const MaskScheme& mask : {MaskScheme::bspline(0), MaskScheme::bspline(4),
                                 MaskScheme::bspline(9), MaskScheme::four_point()}) {
    const std::vector<double> b =
        mask_level(mask.coefficients, std::vector<double>{3.5, -2}, 2, true);
    ASSERT_EQ(b.size(), 4u) << mask.name;
    for (int m = 0; m < 2; ++m) {
      EXPECT_NEAR(b[2 * m], 3.5, 1e-15) << mask.name;
      EXPECT_NEAR(b[2 * m + 1], -2.0, 1e-15) << mask.name;
    }
  }
}

// A closed cubic of 2 points (p, q), by hand: the mask of 5 wraps around the 2 points twice.
TEST(ShortClosedCurves, TwoPointCubicByHand) {
  const double p = 1.0, q = 9.0;
  const std::vector<double> b =
      mask_level(MaskScheme::bspline(3).coefficients, std::vector<double>{p, q}, 1, true);
  // b_0 = (a_0 + 6 a_-1 + a_-2)/8, b_1 = (4 a_0 + 4 a_-1)/8, b_2 = (a_1 + 6 a_0 + a_-1)/8, ...
  expect_values(
      b, {(2 * p + 6 * q) / 8, (4 * p + 4 * q) / 8, (2 * q + 6 * p) / 8, (4 * q + 4 * p) / 8});
}

// Against an independent closed-curve formula: extend a periodically over a long stretch,
// upsample (a_n at 2n, zeros between) and convolve with the mask; read one period.
TEST(ShortClosedCurves, MatchPeriodicExtensionConvolution) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-1, 1);
  std::vector<MaskScheme> masks;
  for (int k = 0; k <= 6; ++k) masks.push_back(MaskScheme::bspline(k));
  masks.push_back(MaskScheme::four_point());
  for (const MaskScheme& mask : masks) {
    for (int N = 1; N <= 4; ++N) {
      std::vector<double> a(N);
      for (double& x : a) x = coord(rng);
      const int K = mask.support();
      const int pad = K;  // periods before index 0, enough for the mask to reach back
      std::vector<double> up(2 * N * (2 * pad + 1), 0.0);
      for (std::size_t j = 0; 2 * j < up.size(); ++j) up[2 * j] = a[j % N];
      const std::vector<double> b = mask_level(mask.coefficients, a, 1, true);
      ASSERT_EQ(b.size(), static_cast<std::size_t>(2 * N));
      for (int m = 0; m < 2 * N; ++m) {
        const int at = m + 2 * N * pad;  // output m, seen in the middle of the extension
        double want = 0;
        for (int i = 0; i < K; ++i) want += mask.coefficients[i] * up[at - i];
        EXPECT_NEAR(b[m], want, 1e-14) << mask.name << " N " << N << " m " << m;
      }
    }
  }
}

}  // namespace
}  // namespace subdiv
