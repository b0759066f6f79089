// The CPU reference of clamped B-spline curves: one level inserts the midpoint of every knot
// interval. Checked against the stencils worked out with scipy's BSpline.insert (the degree 2
// and 3 examples of docs/conventions.md), against de Boor's evaluation of the curve before and
// after (the same curve), at the exact end points, and against the uniform mask inside.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "subdiv/reference.hpp"
#include "subdiv/scheme.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

// Row j: the weights of output j on each input point (the level applied to the unit vectors).
std::vector<std::vector<double>> stencils(int degree, int n) {
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(2 * n - degree),
                                        std::vector<double>(static_cast<std::size_t>(n)));
  for (int i = 0; i < n; ++i) {
    std::vector<double> unit(static_cast<std::size_t>(n), 0.0);
    unit[static_cast<std::size_t>(i)] = 1.0;
    const std::vector<double> out = reference::clamped_level(degree, unit, 1);
    EXPECT_EQ(out.size(), rows.size());
    for (std::size_t j = 0; j < out.size(); ++j) rows[j][static_cast<std::size_t>(i)] = out[j];
  }
  return rows;
}

TEST(ClampedReference, TheStencilsOfDegreesTwoAndThree) {
  // Degree 2, N = 4: a0, (a0+a1)/2, (3a1+a2)/4, (a1+3a2)/4, (a2+a3)/2, a3.
  const std::vector<std::vector<double>> two = {{1, 0, 0, 0},       {0.5, 0.5, 0, 0},
                                                {0, 0.75, 0.25, 0}, {0, 0.25, 0.75, 0},
                                                {0, 0, 0.5, 0.5},   {0, 0, 0, 1}};
  EXPECT_EQ(stencils(2, 4), two);
  // Degree 3, N = 6, in 32nds: (32), (16,16), (0,24,8), (0,6,22,4), (0,0,16,16), then mirrored.
  std::vector<std::vector<double>> three = {{32, 0, 0, 0, 0, 0},
                                            {16, 16, 0, 0, 0, 0},
                                            {0, 24, 8, 0, 0, 0},
                                            {0, 6, 22, 4, 0, 0},
                                            {0, 0, 16, 16, 0, 0}};
  for (int r = 3; r >= 0; --r) {
    std::vector<double> mirrored = three[static_cast<std::size_t>(r)];
    std::reverse(mirrored.begin(), mirrored.end());
    three.push_back(mirrored);
  }
  const std::vector<std::vector<double>> got = stencils(3, 6);
  ASSERT_EQ(got.size(), three.size());
  for (std::size_t j = 0; j < got.size(); ++j)
    for (std::size_t i = 0; i < 6; ++i)
      EXPECT_NEAR(got[j][i], three[j][i] / 32, 1e-15) << "output " << j << ", point " << i;
}

TEST(ClampedReference, TheRefinedPolygonDefinesTheSameCurveAndKeepsItsEnds) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0);
  for (int degree = 1; degree <= 7; ++degree)
    for (const int extra : {0, 1, 2, 5, 17}) {
      const int n = degree + 1 + extra;  // down to a single Bezier segment
      SCOPED_TRACE("degree " + std::to_string(degree) + ", " + std::to_string(n) + " points");
      std::vector<double> coords(static_cast<std::size_t>(2 * n));
      for (double& c : coords) c = coordinate(rng);
      std::vector<double> refined = reference::clamped_level(degree, coords, 2);
      ASSERT_EQ(refined.size(), static_cast<std::size_t>(2 * (2 * n - degree)));
      // The ends interpolate their control points exactly.
      EXPECT_EQ(refined[0], coords[0]);
      EXPECT_EQ(refined[1], coords[1]);
      EXPECT_EQ(refined[refined.size() - 2], coords[coords.size() - 2]);
      EXPECT_EQ(refined.back(), coords.back());
      // Two levels: the refined knots, times 2, are the clamped vector of 2n - k points.
      for (int level = 1; level <= 2; ++level) {
        const long long m = static_cast<long long>(refined.size() / 2);
        std::vector<double> knots = reference::clamped_knots(m, degree);
        for (double& t : knots) t /= std::pow(2.0, level);
        const double end = static_cast<double>(n - degree);
        double worst = 0;
        for (int s = 0; s <= 200; ++s) {
          const double t = end * s / 200;
          const std::vector<double> a = reference::evaluate_bspline(
              reference::clamped_knots(n, degree), degree, coords, 2, t);
          const std::vector<double> b = reference::evaluate_bspline(knots, degree, refined, 2, t);
          worst = std::max({worst, std::abs(a[0] - b[0]), std::abs(a[1] - b[1])});
        }
        EXPECT_LE(worst, 1e-12) << "level " << level;  // a few roundings of values below 2
        if (level == 1) refined = reference::clamped_level(degree, refined, 2);
      }
    }
}

TEST(ClampedReference, InsideItIsTheUniformMask) {
  for (int degree = 1; degree <= 7; ++degree) {
    SCOPED_TRACE("degree " + std::to_string(degree));
    const int n = 4 * degree + 12;
    const std::vector<std::vector<double>> rows = stencils(degree, n);
    const std::vector<double> mask = MaskScheme::bspline(degree).coefficients;
    // Outputs 2k and more from either end read only points of uniform knot spacing.
    for (std::size_t j = 2 * static_cast<std::size_t>(degree);
         j + 2 * static_cast<std::size_t>(degree) < rows.size(); ++j) {
      std::vector<double> weights;
      for (double w : rows[j])  // the blossom's zero weights are zero to rounding only
        if (std::abs(w) > 1e-14) weights.push_back(w);
      // Outputs alternate between the mask's two phases (s_0, s_2, ... and s_1, s_3, ...).
      double best = 1;
      for (std::size_t phase = 0; phase < 2; ++phase) {
        std::vector<double> expected;
        for (std::size_t e = phase; e < mask.size(); e += 2) expected.push_back(mask[e]);
        std::reverse(expected.begin(), expected.end());  // s_{m-2n}: by n, the mask backwards
        if (expected.size() != weights.size()) continue;
        double diff = 0;
        for (std::size_t i = 0; i < weights.size(); ++i)
          diff = std::max(diff, std::abs(weights[i] - expected[i]));
        best = std::min(best, diff);
      }
      EXPECT_LE(best, 1e-15) << "output " << j << " of " << rows.size() << ": "
                             << ::testing::PrintToString(weights);
    }
  }
}

TEST(ClampedReference, ShortCurvesAreRefusedNamingWhatTheyNeed) {
  const std::vector<double> three(3, 0.0);
  EXPECT_EQ(input_error([&] { reference::clamped_level(3, three, 1); }),
            "a clamped curve of degree 3 needs at least 4 points, got 3");
}

}  // namespace
}  // namespace subdiv::test
