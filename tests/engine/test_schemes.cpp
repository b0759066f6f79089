// The scheme factories: mask and matrix values against docs/conventions.md, the affinity and growth
// checks, and the errors for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/scheme.hpp"
#include "test_support.hpp"

namespace subdiv {
namespace {

using test::HasSubstr;
using test::input_error;

std::vector<double> over(std::vector<double> numerators, double denominator) {
  for (double& x : numerators) x /= denominator;
  return numerators;
}

// --- MaskScheme ------------------------------------------------------------------------------

TEST(BsplineMask, DegreesZeroToSixArePascalRowsOverPowersOfTwo) {
  // Written out by hand from Pascal's triangle, not from a binomial function.
  const std::vector<std::vector<double>> expected = {
      over({1, 1}, 1),
      over({1, 2, 1}, 2),
      over({1, 3, 3, 1}, 4),
      over({1, 4, 6, 4, 1}, 8),
      over({1, 5, 10, 10, 5, 1}, 16),
      over({1, 6, 15, 20, 15, 6, 1}, 32),
      over({1, 7, 21, 35, 35, 21, 7, 1}, 64),
  };
  for (int k = 0; k <= 6; ++k) {
    SCOPED_TRACE("degree " + std::to_string(k));
    const MaskScheme mask = MaskScheme::bspline(k);
    EXPECT_EQ(mask.coefficients, expected[k]);  // dyadic values: exact
    EXPECT_EQ(mask.support(), k + 2);
    EXPECT_EQ(mask.name, "bspline degree " + std::to_string(k));
    EXPECT_TRUE(mask.is_affine());
    EXPECT_DOUBLE_EQ(mask.growth(), 1.0);  // all entries positive, sum 2
  }
}

TEST(BsplineMask, HighDegreeStaysAffine) {
  for (int k : {10, 20, 40}) {
    const MaskScheme mask = MaskScheme::bspline(k);
    EXPECT_TRUE(mask.is_affine()) << k;
    EXPECT_NEAR(mask.growth(), 1.0, 1e-14) << k;
    EXPECT_EQ(mask.coefficients.front(), std::ldexp(1.0, -k));
  }
}

TEST(BsplineMask, NegativeDegreeIsRefused) {
  EXPECT_TRUE(HasSubstr(input_error([] { MaskScheme::bspline(-1); }), "degree -1"));
}

TEST(FourPointMask, ValuesAffineAndGrowth) {
  const MaskScheme mask = MaskScheme::four_point();
  EXPECT_EQ(mask.coefficients, over({-1, 0, 9, 16, 9, 0, -1}, 16));
  EXPECT_EQ(mask.support(), 7);
  EXPECT_TRUE(mask.is_affine());
  EXPECT_DOUBLE_EQ(mask.growth(), 1.125);  // (1 + 9 + 16 + 9 + 1) / 16 / 2
}

// The mask of g levels maps a level to the one g further: d_l = sum_n c_{l - 2^g n} a_n equals
// g levels of the reference, on open curves (output i is l = i + K_g - 2^g, K_g the composite's
// length) and closed ones (output i is l = i, the points periodic).
TEST(MultiLevelMask, IsThatManyLevelsOfTheReference) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  std::vector<MaskScheme> schemes = {MaskScheme::four_point(),
                                     MaskScheme::from_coefficients({1, 3, 3, 1}, 4, "odd")};
  for (int degree = 0; degree <= 6; ++degree) schemes.push_back(MaskScheme::bspline(degree));
  for (const MaskScheme& scheme : schemes)
    for (int g = 1; g <= 4; ++g) {
      SCOPED_TRACE(scheme.name + ", " + std::to_string(g) + " level(s)");
      const int k = scheme.support();
      const std::int64_t arity = std::int64_t{1} << g;
      const std::vector<double> c = scheme.multi_level_mask(g);
      ASSERT_EQ(c.size(), static_cast<std::size_t>((arity - 1) * (k - 1) + 1));
      if (g == 1) {
        EXPECT_EQ(c, scheme.coefficients);
      }
      for (bool closed : {false, true}) {
        const CurveBatch input = test::random_curves(rng, 1, 1, 25, 25, closed ? 1.0 : 0.0);
        const auto n = static_cast<std::int64_t>(input.coords.size());
        const CurveBatch refined = reference::refine_curves(scheme, input, g).back();
        const std::int64_t origin = closed ? 0 : static_cast<std::int64_t>(c.size()) - arity;
        for (std::size_t i = 0; i < refined.coords.size(); ++i) {
          const std::int64_t l = static_cast<std::int64_t>(i) + origin;
          double d = 0;
          for (std::int64_t j = 0; j < static_cast<std::int64_t>(c.size()); ++j) {
            if ((l - j) % arity != 0) continue;
            const std::int64_t at = (l - j) / arity;
            if (!closed) {
              ASSERT_TRUE(at >= 0 && at < n) << "output " << i << " reads " << at;
            }
            d += c[static_cast<std::size_t>(j)] *
                 input.coords[static_cast<std::size_t>(((at % n) + n) % n)];
          }
          EXPECT_NEAR(d, refined.coords[i], 1e-12)
              << (closed ? "closed" : "open") << ", output " << i;
        }
      }
    }
}

TEST(FromCoefficients, DividesByTheDenominator) {
  const MaskScheme mask = MaskScheme::from_coefficients({1, 3, 3, 1}, 4, "chaikin");
  EXPECT_EQ(mask.coefficients, (std::vector<double>{0.25, 0.75, 0.75, 0.25}));
  EXPECT_EQ(mask.name, "chaikin");
  EXPECT_TRUE(mask.is_affine());
  // A negative denominator is finite and nonzero: allowed.
  EXPECT_EQ(MaskScheme::from_coefficients({-1, -1}, -1).coefficients, (std::vector<double>{1, 1}));
}

TEST(FromCoefficients, DecimalMasksAreAffineWithinTheirRounding) {
  // 0.1 + 0.9 and 0.3 + 0.7 are not exactly 1 in binary, but within 1e-12 * sum|s|.
  const MaskScheme mask = MaskScheme::from_coefficients({0.1, 0.3, 0.9, 0.7});
  EXPECT_TRUE(mask.is_affine());
  EXPECT_FALSE(MaskScheme::from_coefficients({0.1, 0.3, 0.9, 0.7 + 1e-9}).is_affine());
}

TEST(FromCoefficients, NonAffineMasks) {
  // Sums to 2 in total but the phases are 2/2 and 0: no constant reproduction.
  EXPECT_FALSE(MaskScheme::from_coefficients({1, 0, 1}, 1).is_affine());
  // Even phase 1/2 + 1/2, odd phase 1/2: off by a half.
  EXPECT_FALSE(MaskScheme::from_coefficients({1, 1, 1}, 2).is_affine());
  const MaskScheme scaled = MaskScheme::from_coefficients({1, 2, 1}, 1);
  EXPECT_FALSE(scaled.is_affine());
  EXPECT_DOUBLE_EQ(scaled.growth(), 2.0);
}

TEST(FromCoefficients, BadDenominatorOrCoefficients) {
  EXPECT_TRUE(HasSubstr(input_error([] {
                          MaskScheme::from_coefficients({1, 1}, 0.0);
                        }),
                        "denominator 0 must be a finite nonzero number"));
  EXPECT_TRUE(
      HasSubstr(input_error([] {
                  MaskScheme::from_coefficients({1, 1}, std::numeric_limits<double>::infinity());
                }),
                "denominator inf"));
  EXPECT_TRUE(HasSubstr(input_error([] {
                          MaskScheme::from_coefficients({1, 1}, std::nan(""));
                        }),
                        "denominator nan"));
  EXPECT_TRUE(HasSubstr(input_error([] { MaskScheme::from_coefficients({}, 1.0, "empty"); }),
                        "'empty': no coefficients"));
  EXPECT_TRUE(
      HasSubstr(input_error([] {
                  MaskScheme::from_coefficients({1, std::numeric_limits<double>::infinity()});
                }),
                "coefficient 1 is not a finite number"));
  // One line, as the CLI prints it.
  EXPECT_EQ(input_error([] { MaskScheme::from_coefficients({1}, 0.0); }).find('\n'),
            std::string::npos);
}

// --- IfsScheme -------------------------------------------------------------------------------

TEST(IfsFactories, SierpinskiMatrices) {
  const IfsScheme s = IfsScheme::sierpinski();
  EXPECT_EQ(s.tuple_size, 3);
  EXPECT_EQ(s.map_count(), 3);
  EXPECT_EQ(s.row_count(), 9);
  EXPECT_EQ(s.matrix(0), over({2, 0, 0, 1, 1, 0, 1, 0, 1}, 2));
  EXPECT_EQ(s.matrix(1), over({1, 1, 0, 0, 2, 0, 0, 1, 1}, 2));
  EXPECT_EQ(s.matrix(2), over({1, 0, 1, 0, 1, 1, 0, 0, 2}, 2));
  EXPECT_TRUE(s.is_affine());
  EXPECT_DOUBLE_EQ(s.growth(), 1.0);
  EXPECT_NO_THROW(s.validate());
}

TEST(IfsFactories, FourThirdsBothForms) {
  const std::vector<std::vector<double>> expected = {
      over({3, 0, 0, 2, 1, 0, 2, 0, 1}, 3),
      over({2, 0, 1, 1, 2, 0, 0, 3, 0}, 3),
      over({0, 3, 0, 0, 2, 1, 1, 0, 2}, 3),
      over({1, 0, 2, 0, 1, 2, 0, 0, 3}, 3),
  };
  const IfsScheme matrices = IfsScheme::four_thirds(false);
  const IfsScheme stacked = IfsScheme::four_thirds(true);
  EXPECT_EQ(matrices.row_count(), 12);
  EXPECT_EQ(stacked.row_count(), 9);
  EXPECT_EQ(stacked.maps,
            (std::vector<std::vector<int>>{{0, 1, 2}, {2, 3, 4}, {4, 5, 6}, {6, 7, 8}}));
  for (int j = 0; j < 4; ++j) {
    EXPECT_EQ(matrices.matrix(j), expected[j]) << "map " << j;
    EXPECT_EQ(stacked.matrix(j), expected[j]) << "map " << j;  // bitwise: same divisions
  }
  EXPECT_TRUE(matrices.is_affine());
  EXPECT_TRUE(stacked.is_affine());
  EXPECT_DOUBLE_EQ(stacked.growth(), 1.0);
  EXPECT_THROW(stacked.matrix(4), InputError);
  EXPECT_THROW(stacked.matrix(-1), InputError);
}

TEST(IfsFactories, BezierHalvesMatchMathMd) {
  const IfsScheme quadratic = IfsScheme::bezier(2);
  EXPECT_EQ(quadratic.tuple_size, 3);
  EXPECT_EQ(quadratic.map_count(), 2);
  EXPECT_EQ(quadratic.matrix(0), over({4, 0, 0, 2, 2, 0, 1, 2, 1}, 4));
  EXPECT_EQ(quadratic.matrix(1), over({1, 2, 1, 0, 2, 2, 0, 0, 4}, 4));
  const IfsScheme cubic = IfsScheme::bezier(3, 0.5);
  EXPECT_EQ(cubic.tuple_size, 4);
  EXPECT_EQ(cubic.matrix(0), over({8, 0, 0, 0, 4, 4, 0, 0, 2, 4, 2, 0, 1, 3, 3, 1}, 8));
  EXPECT_EQ(cubic.matrix(1), over({1, 3, 3, 1, 0, 2, 4, 2, 0, 0, 4, 4, 0, 0, 0, 8}, 8));
  EXPECT_EQ(cubic.name, "bezier degree 3");
}

TEST(IfsFactories, BezierHalvesAreBinomialRowsForEveryDegree) {
  for (int n = 1; n <= 15; ++n) {
    SCOPED_TRACE("degree " + std::to_string(n));
    const IfsScheme s = IfsScheme::bezier(n);
    const int r = n + 1;
    const std::vector<double> left = s.matrix(0), right = s.matrix(1);
    // Row i of the left half: C(i,j) / 2^i by Pascal's rule, built row by row here.
    std::vector<double> pascal{1.0};
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j < r; ++j) {
        const double want = j <= i ? std::ldexp(pascal[j], -i) : 0.0;
        EXPECT_EQ(left[i * r + j], want) << i << "," << j;
        // The right half is the left one reversed in both indices.
        EXPECT_EQ(right[(n - i) * r + (n - j)], want) << i << "," << j;
      }
      std::vector<double> next(pascal.size() + 1, 0.0);
      for (std::size_t j = 0; j < pascal.size(); ++j) {
        next[j] += pascal[j];
        next[j + 1] += pascal[j];
      }
      pascal = next;
    }
    EXPECT_TRUE(s.is_affine());
    EXPECT_DOUBLE_EQ(s.growth(), 1.0);
  }
}

TEST(IfsFactories, BezierSplitAtTRightIsLeftOfOneMinusTReversed) {
  for (int n : {1, 2, 5, 9}) {
    for (double t : {0.3, 0.7, 0.125}) {
      SCOPED_TRACE("degree " + std::to_string(n) + " t " + std::to_string(t));
      const IfsScheme s = IfsScheme::bezier(n, t);
      const IfsScheme mirror = IfsScheme::bezier(n, 1.0 - t);
      const int r = n + 1;
      const std::vector<double> right = s.matrix(1), left_mirror = mirror.matrix(0);
      for (int i = 0; i < r; ++i)
        for (int j = 0; j < r; ++j)
          EXPECT_NEAR(right[i * r + j], left_mirror[(n - i) * r + (n - j)], 1e-15);
      // Left(t) row 1 is (1-t, t, 0, ...): the first de Casteljau step.
      EXPECT_DOUBLE_EQ(s.matrix(0)[r + 0], 1.0 - t);
      EXPECT_DOUBLE_EQ(s.matrix(0)[r + 1], t);
      EXPECT_TRUE(s.is_affine());
    }
  }
}

TEST(IfsFactories, BezierBadArguments) {
  EXPECT_TRUE(HasSubstr(input_error([] { IfsScheme::bezier(0); }), "degree 0 out of range 1..15"));
  EXPECT_TRUE(HasSubstr(input_error([] { IfsScheme::bezier(16); }), "degree 16"));
  EXPECT_TRUE(HasSubstr(input_error([] { IfsScheme::bezier(3, 0.0); }), "split 0 must lie"));
  EXPECT_TRUE(HasSubstr(input_error([] { IfsScheme::bezier(3, 1.0); }), "split 1 must lie"));
  EXPECT_TRUE(HasSubstr(input_error([] { IfsScheme::bezier(3, std::nan("")); }), "split nan"));
  EXPECT_TRUE(HasSubstr(input_error([] { IfsScheme::bezier(3, 1.3); }), "split 1.3 must lie"));
}

TEST(IfsFactories, FromMatricesAndStackedErrors) {
  EXPECT_TRUE(HasSubstr(input_error([] {
                          IfsScheme::from_matrices(3, {{1, 0, 0, 0, 1, 0, 0, 0}});
                        }),
                        "matrices[0]: 8 entries, expected 9 (3x3)"));
  EXPECT_TRUE(HasSubstr(input_error([] { IfsScheme::from_matrices(1, {{1}}); }),
                        "tuple_size 1 out of range 2..16"));
  EXPECT_TRUE(HasSubstr(input_error([] {
                          IfsScheme::from_matrices(2, {{1, 0, 0, 1}}, 0.0);
                        }),
                        "denominator 0"));
  EXPECT_TRUE(HasSubstr(input_error([] { IfsScheme::from_matrices(2, {}); }), "maps is empty"));
  EXPECT_TRUE(HasSubstr(input_error([] {
                          IfsScheme::from_stacked(2, {1, 0, 0, 1}, {{0, 2}});
                        }),
                        "maps[0][1]: row index 2 out of range 0..1"));
  // A valid stacked scheme: two maps sharing the middle point of a segment.
  const IfsScheme halves = IfsScheme::from_stacked(2, {2, 0, 1, 1, 0, 2}, {{0, 1}, {1, 2}}, 2.0);
  EXPECT_EQ(halves.matrix(1), (std::vector<double>{0.5, 0.5, 0, 1}));
  EXPECT_EQ(halves.name, "ifs stacked");
}

}  // namespace
}  // namespace subdiv
