// Limit points and tangents of uniform B-spline curves in the CPU reference: after L levels,
// point i's limit lies on the curve at the centre of its basis function's support, and the
// tangent is the curve's derivative there (against central differences of de Boor's
// evaluation); closed curves keep every point, open ones lose `reach` at each end.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "subdiv/reference.hpp"
#include "subdiv/scheme.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

// The uniform knots 0, 1, ..., n + k of an open degree-k curve of n points (domain [k, n]).
std::vector<double> uniform_knots(int n, int degree) {
  std::vector<double> knots;
  for (int i = 0; i <= n + degree; ++i) knots.push_back(i);
  return knots;
}

TEST(LimitReference, TheStencilsOfDegreesTwoAndThree) {
  const reference::LimitStencil cubic = reference::bspline_limit_stencil(3);
  EXPECT_EQ(cubic.reach, 1);
  const double cubic_position[] = {1.0 / 6, 4.0 / 6, 1.0 / 6}, cubic_derivative[] = {-0.5, 0, 0.5};
  const double quadratic_position[] = {1.0 / 8, 6.0 / 8, 1.0 / 8};
  const reference::LimitStencil quadratic = reference::bspline_limit_stencil(2);
  for (std::size_t j = 0; j < 3; ++j) {
    EXPECT_NEAR(cubic.position[j], cubic_position[j], 1e-15);
    EXPECT_NEAR(cubic.derivative[j], cubic_derivative[j], 1e-15);
    EXPECT_NEAR(quadratic.position[j], quadratic_position[j], 1e-15);
  }
  EXPECT_FALSE(reference::bspline_limit_stencil(1).has_derivative);
  EXPECT_EQ(input_error([] {
              reference::limit_points(reference::bspline_limit_stencil(1),
                                      std::vector<double>(8, 0.0), 2, false, 1, true);
            }),
            "tangents: the curve is not C1 (a B-spline of degree 2 or more is)");
}

TEST(LimitReference, LimitsLieOnTheCurveAndTangentsAreItsDerivative) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  for (int degree = 1; degree <= 7; ++degree)
    for (const bool closed : {false, true})
      for (const int levels : {0, 1, 3}) {
        SCOPED_TRACE("degree " + std::to_string(degree) + (closed ? " closed" : " open") + ", L " +
                     std::to_string(levels));
        const int n = degree + 4;
        CurveBatch input;
        std::vector<double> coords(static_cast<std::size_t>(2 * n));
        for (double& c : coords) c = coordinate(rng);
        input.add_curve(coords, closed);
        const CurveBatch level =
            reference::refine_curves(MaskScheme::bspline(degree), input, levels).back();
        const reference::LimitStencil stencil = reference::bspline_limit_stencil(degree);
        const std::vector<double> limits =
            reference::limit_points(stencil, level.coords, 2, closed, levels);
        const auto points = static_cast<long long>(level.coords.size() / 2);
        const long long r = closed ? 0 : stencil.reach;
        ASSERT_EQ(limits.size(), static_cast<std::size_t>(2 * (points - 2 * r)));
        std::vector<double> tangents;
        if (stencil.has_derivative)
          tangents = reference::limit_points(stencil, level.coords, 2, closed, levels, true);
        // A closed curve as the open one of its points wrapped around: gamma on [k, n + k).
        std::vector<double> control = coords;
        if (closed) control.insert(control.end(), coords.begin(), coords.begin() + 2 * degree);
        const int m = closed ? n + degree : n;
        const std::vector<double> knots = uniform_knots(m, degree);
        const double scale = std::ldexp(1.0, levels), first_m = closed ? 0 : degree * (scale - 1);
        double worst_point = 0, worst_tangent = 0;
        for (long long i = r; i < points - r; ++i) {
          // Output i of level L is the coefficient of eta^k(2^L t - m), m = first_m + i.
          double t = (first_m + static_cast<double>(i) + 0.5 * (degree + 1)) / scale;
          if (closed) t = degree + std::fmod(std::fmod(t - degree, n) + n, n);
          const std::vector<double> on = reference::evaluate_bspline(knots, degree, control, 2, t);
          const auto at = static_cast<std::size_t>(2 * (i - r));
          worst_point = std::max(
              {worst_point, std::abs(limits[at] - on[0]), std::abs(limits[at + 1] - on[1])});
          if (tangents.empty()) continue;
          const double h = 1e-5;
          const std::vector<double> ahead =
              reference::evaluate_bspline(knots, degree, control, 2, t + h);
          const std::vector<double> behind =
              reference::evaluate_bspline(knots, degree, control, 2, t - h);
          for (std::size_t c = 0; c < 2; ++c)
            worst_tangent = std::max(worst_tangent,
                                     std::abs(tangents[at + c] - (ahead[c] - behind[c]) / (2 * h)));
        }
        EXPECT_LE(worst_point, 1e-13);   // a few roundings of values below 1
        EXPECT_LE(worst_tangent, 1e-6);  // the difference's own error, h^2 |gamma'''| / 6
      }
}

}  // namespace
}  // namespace subdiv::test
