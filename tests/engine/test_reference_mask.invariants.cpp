// The CPU reference for mask subdivision, checked against the mathematics of docs/conventions.md
// rather than against itself: the refined polygon defines the same B-spline curve, the
// Lane-Riesenfeld factorisation gives the same points, eta^k satisfies its refinement equation,
// its partition of unity and the cube-slice identity.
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

long long floor_ll(double x) { return static_cast<long long>(std::floor(x)); }

long long mod(long long a, long long b) { return ((a % b) + b) % b; }

// gamma(u) = sum_n a_n eta^k(u - n - offset) for an open polygon a of `dim`-D points. Only the
// k+1 basis functions whose support [n + offset, n + offset + k + 1) holds u can be nonzero.
std::vector<double> open_curve_at(const std::vector<double>& a, int dim, int k, double u,
                                  double offset) {
  const long long count = static_cast<long long>(a.size()) / dim;
  const double v = u - offset;
  std::vector<double> point(dim, 0.0);
  for (long long n = floor_ll(v) - k; n <= floor_ll(v); ++n) {
    if (n < 0 || n >= count) continue;
    const double w = eta(k, v - static_cast<double>(n));
    for (int c = 0; c < dim; ++c) point[c] += w * a[n * dim + c];
  }
  return point;
}

// gamma(u) = sum over all integers n of a_{n mod M} eta^k(u - n): a closed polygon of M points.
// Summing over n (not over the M points) is what lets a short curve wrap more than once.
std::vector<double> closed_curve_at(const std::vector<double>& a, int dim, int k, double u) {
  const long long count = static_cast<long long>(a.size()) / dim;
  std::vector<double> point(dim, 0.0);
  for (long long n = floor_ll(u) - k; n <= floor_ll(u); ++n) {
    const double w = eta(k, u - static_cast<double>(n));
    const long long i = mod(n, count);
    for (int c = 0; c < dim; ++c) point[c] += w * a[i * dim + c];
  }
  return point;
}

std::vector<double> to_vector(std::span<const double> s) { return {s.begin(), s.end()}; }

// --- The shared inputs: one table of curves, used by every invariant below -------------------

struct CurveCase {
  std::string name;
  int dim;
  bool closed;
  // Closed: the number of points. Open: points beyond the degree (N = k + count), so that every
  // degree gets a curve long enough to keep growing (an open curve needs N > K - 2 = k).
  int count;
  int points(int degree) const { return closed ? count : degree + count; }
};

// gtest prints parameters on failure: show the case's name, not its bytes.
void PrintTo(const CurveCase& c, std::ostream* os) { *os << c.name; }

const std::vector<CurveCase> kCurves = {
    {"closed1_dim1", 1, true, 1},     {"closed2_dim2", 2, true, 2},
    {"closed3_dim3", 3, true, 3},     {"closed7_dim4", 4, true, 7},
    {"closed11_dim2", 2, true, 11},   {"open_shortest_dim1", 1, false, 1},
    {"open_dim2", 2, false, 3},       {"open_dim3", 3, false, 5},
    {"open_long_dim4", 4, false, 12},
};

constexpr int kMaxDegree = 5;
constexpr int kLevels = 4;

class CurveInvariants : public ::testing::TestWithParam<std::tuple<int, CurveCase>> {
 protected:
  void SetUp() override {
    degree_ = std::get<0>(GetParam());
    curve_ = std::get<1>(GetParam());
    seed_ = test::fresh_seed();
    std::mt19937_64 rng(seed_);
    // Off-centre data, so a lost offset or a missing weight cannot hide behind zeros.
    std::uniform_real_distribution<double> coord(-3.0, 7.0);
    points_.resize(static_cast<std::size_t>(curve_.points(degree_)) * curve_.dim);
    for (double& x : points_) x = coord(rng);
    scale_ = std::max(1.0, test::max_abs(points_));
  }

  CurveBatch batch() const {
    CurveBatch b;
    b.dim = curve_.dim;
    b.add_curve(points_, curve_.closed);
    return b;
  }

  int degree_ = 0;
  CurveCase curve_;
  std::uint64_t seed_ = 0;
  std::vector<double> points_;
  double scale_ = 1.0;
};

// (1) Every level's polygon defines the same curve as the input, on the whole valid domain.
TEST_P(CurveInvariants, RefinedPolygonDefinesTheSameCurve) {
  SCOPED_TRACE(test::seed_note(seed_));
  const int k = degree_;
  const int dim = curve_.dim;
  const long long N = curve_.points(k);
  const std::vector<CurveBatch> levels =
      refine_curves(MaskScheme::bspline(k), batch(), kLevels, /*all_levels=*/true);
  ASSERT_EQ(levels.size(), static_cast<std::size_t>(kLevels + 1));

  // Sample parameters: evenly spaced plus random, in [0, N) closed and [k, N) open.
  const double lo = curve_.closed ? 0.0 : static_cast<double>(k);
  const double hi = static_cast<double>(N);
  std::vector<double> ts;
  for (int j = 0; j < 97; ++j) ts.push_back(lo + (hi - lo) * j / 97.0);
  std::mt19937_64 rng(seed_ + 1);
  std::uniform_real_distribution<double> param(lo, hi);
  for (int j = 0; j < 64; ++j) ts.push_back(param(rng));

  for (int L = 1; L <= kLevels; ++L) {
    SCOPED_TRACE("level " + std::to_string(L));
    const CurveBatch& refined = levels[L];
    ASSERT_EQ(refined.curve_count(), 1u);
    const std::vector<double> b = to_vector(refined.curve(0));
    const double scale = std::ldexp(1.0, L);  // 2^L
    const long long expected_size =
        curve_.closed ? (N << L) : (N << L) - static_cast<long long>(k) * ((1LL << L) - 1);
    ASSERT_EQ(static_cast<long long>(refined.curve_size(0)), expected_size);
    double worst = 0;
    for (double t : ts) {
      const std::vector<double> original = curve_.closed ? closed_curve_at(points_, dim, k, t)
                                                         : open_curve_at(points_, dim, k, t, 0);
      const std::vector<double> now = curve_.closed
                                          ? closed_curve_at(b, dim, k, scale * t)
                                          : open_curve_at(b, dim, k, scale * t, k * (scale - 1.0));
      for (int c = 0; c < dim; ++c) worst = std::max(worst, std::abs(now[c] - original[c]));
    }
    EXPECT_LE(worst, 1e-12 * scale_);
  }
}

// (2) One mask level equals the Lane-Riesenfeld form A^k o D (shifted by k when closed).
TEST_P(CurveInvariants, MaskLevelEqualsLaneRiesenfeld) {
  SCOPED_TRACE(test::seed_note(seed_));
  const int k = degree_;
  const int dim = curve_.dim;
  const MaskScheme mask = MaskScheme::bspline(k);
  std::vector<double> a = points_;
  for (int L = 1; L <= 3; ++L) {
    SCOPED_TRACE("level " + std::to_string(L));
    const std::vector<double> b = mask_level(mask.coefficients, a, dim, curve_.closed);
    const std::vector<double> lr = lane_riesenfeld_level(k, a, dim, curve_.closed);
    ASSERT_EQ(lr.size(), b.size());
    const std::size_t size = b.size() / dim;
    double worst = 0;
    for (std::size_t i = 0; i < size; ++i) {
      const std::size_t m = curve_.closed ? (i + k) % size : i;
      for (int c = 0; c < dim; ++c)
        worst = std::max(worst, std::abs(lr[i * dim + c] - b[m * dim + c]));
    }
    EXPECT_LE(worst, 1e-13 * scale_);
    a = b;
  }
}

// Refining d-D points refines each coordinate on its own, bit for bit.
TEST_P(CurveInvariants, CoordinatesAreRefinedIndependently) {
  SCOPED_TRACE(test::seed_note(seed_));
  const int dim = curve_.dim;
  const MaskScheme mask = MaskScheme::bspline(degree_);
  const std::vector<double> b = mask_level(mask.coefficients, points_, dim, curve_.closed);
  for (int c = 0; c < dim; ++c) {
    std::vector<double> column;
    for (std::size_t i = c; i < points_.size(); i += dim) column.push_back(points_[i]);
    const std::vector<double> refined = mask_level(mask.coefficients, column, 1, curve_.closed);
    ASSERT_EQ(refined.size() * dim, b.size());
    for (std::size_t i = 0; i < refined.size(); ++i) EXPECT_EQ(refined[i], b[i * dim + c]);
  }
}

INSTANTIATE_TEST_SUITE_P(Table, CurveInvariants,
                         ::testing::Combine(::testing::Range(0, kMaxDegree + 1),
                                            ::testing::ValuesIn(kCurves)),
                         [](const ::testing::TestParamInfo<CurveInvariants::ParamType>& info) {
                           return "degree" + std::to_string(std::get<0>(info.param)) + "_" +
                                  std::get<1>(info.param).name;
                         });

// --- eta^k itself ------------------------------------------------------------------------------

TEST(Eta, KnownValues) {
  // eta^0 is the indicator of [0, 1): half open.
  EXPECT_EQ(eta(0, 0.0), 1.0);
  EXPECT_EQ(eta(0, 0.999), 1.0);
  EXPECT_EQ(eta(0, 1.0), 0.0);
  EXPECT_EQ(eta(0, -1e-300), 0.0);
  // eta^1 is the hat: t on [0,1], 2 - t on [1,2] (the notes' erratum).
  for (double t : {0.0, 0.25, 0.5, 1.0}) EXPECT_DOUBLE_EQ(eta(1, t), t);
  for (double t : {1.0, 1.5, 1.75}) EXPECT_DOUBLE_EQ(eta(1, t), 2.0 - t);
  EXPECT_EQ(eta(1, 2.0), 0.0);
  // eta^2: t^2/2 on [0,1]; 3/4 at the centre. eta^3: 1/6 at the knots 1 and 3, 2/3 at 2.
  EXPECT_DOUBLE_EQ(eta(2, 0.5), 0.125);
  EXPECT_DOUBLE_EQ(eta(2, 1.5), 0.75);
  EXPECT_DOUBLE_EQ(eta(3, 1.0), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(eta(3, 2.0), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(eta(3, 3.0), 1.0 / 6.0);
  for (int k = 0; k <= 8; ++k) {
    EXPECT_EQ(eta(k, -0.5), 0.0);
    EXPECT_EQ(eta(k, k + 1.0), 0.0);
    EXPECT_EQ(eta(k, k + 7.0), 0.0);
  }
  EXPECT_THROW(eta(-1, 0.5), InputError);
}

TEST(Eta, SymmetricAndContinuous) {
  for (int k = 1; k <= 8; ++k) {
    for (int j = 0; j <= 200; ++j) {
      const double t = (k + 1.0) * j / 200.0;
      EXPECT_NEAR(eta(k, t), eta(k, (k + 1.0) - t), 1e-14) << "k " << k << " t " << t;
    }
    // Continuous across every knot (C^{k-1}; C^0 is what we check).
    for (int knot = 0; knot <= k + 1; ++knot)
      EXPECT_NEAR(eta(k, knot - 1e-9), eta(k, knot + 1e-9), 1e-8) << "k " << k << " knot " << knot;
  }
}

// (3) The refinement equation eta^k(t) = sum_i s^k_i eta^k(2t - i).
TEST(Eta, RefinementEquation) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  for (int k = 0; k <= 7; ++k) {
    const MaskScheme mask = MaskScheme::bspline(k);
    std::vector<double> ts;
    for (int j = -64; j <= 64 * (k + 2); ++j) ts.push_back(j / 64.0);  // includes every knot
    std::uniform_real_distribution<double> param(-1.0, k + 2.0);
    for (int j = 0; j < 200; ++j) ts.push_back(param(rng));
    for (double t : ts) {
      double sum = 0;
      for (int i = 0; i < mask.support(); ++i) sum += mask.coefficients[i] * eta(k, 2 * t - i);
      EXPECT_NEAR(eta(k, t), sum, 1e-13) << "k " << k << " t " << t;
    }
  }
}

// (4) The partition of unity sum_n eta^k(t - n) = 1.
TEST(Eta, PartitionOfUnity) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> param(-10.0, 10.0);
  for (int k = 0; k <= 10; ++k) {
    for (int j = 0; j < 300; ++j) {
      const double t = j < 40 ? (j - 20) * 0.5 : param(rng);
      double sum = 0;
      for (int n = -30; n <= 30; ++n) sum += eta(k, t - n);
      EXPECT_NEAR(sum, 1.0, 1e-13) << "k " << k << " t " << t;
    }
  }
}

// (5) Slices through a cube: the k-volume of {x in [0,1]^(k+1) : sum x = t} is sqrt(k+1) eta^k(t).
//
// Method A (any k): project the slice onto the first k coordinates. The image is
// {y in [0,1]^k : t-1 <= sum y <= t}, and the projection shrinks k-volume by the cosine between
// the hyperplane's normal e/sqrt(k+1) and the dropped axis, 1/sqrt(k+1). The volume of the cube
// below a hyperplane, F_k(s) = vol{y in [0,1]^k : sum y <= s}, comes from inclusion-exclusion
// over the corners: the part with y_i >= 1 for i in S is a simplex of leg s - |S|, so
// F_k(s) = sum_S (-1)^|S| (s - |S|)_+^k / k!. Slice volume = sqrt(k+1) (F_k(t) - F_k(t-1)).
double cube_below(int d, double s) {
  double volume = 0, choose = 1, factorial = 1;
  for (int i = 2; i <= d; ++i) factorial *= i;
  for (int j = 0; j <= d; ++j) {  // choose = C(d, j): the number of corner sets S of size j
    if (s - j >= 0) volume += (j % 2 == 0 ? 1 : -1) * choose * std::pow(s - j, d) / factorial;
    choose = choose * (d - j) / (j + 1);
  }
  return volume;
}

double slice_by_projection(int k, double t) {
  return std::sqrt(k + 1.0) * (cube_below(k, t) - cube_below(k, t - 1.0));
}

// Method B (k = 1, 2): the slice polygon itself. Its vertices are where the hyperplane crosses
// the cube's edges (an edge fixes all coordinates but one to 0 or 1); for k = 1 the slice is the
// segment between the two crossings, for k = 2 the convex polygon through them, whose area is
// the shoelace formula in an orthonormal basis of the plane.
std::vector<std::vector<double>> edge_crossings(int n, double t) {
  std::vector<std::vector<double>> points;
  for (int axis = 0; axis < n; ++axis) {
    for (int corner = 0; corner < (1 << (n - 1)); ++corner) {
      std::vector<double> x(n);
      double others = 0;
      for (int i = 0, bit = 0; i < n; ++i) {
        if (i == axis) continue;
        x[i] = (corner >> bit++) & 1;
        others += x[i];
      }
      x[axis] = t - others;
      if (x[axis] >= 0.0 && x[axis] <= 1.0) points.push_back(x);
    }
  }
  return points;
}

double slice_by_polygon(int k, double t) {
  const std::vector<std::vector<double>> p = edge_crossings(k + 1, t);
  if (k == 1) {
    EXPECT_EQ(p.size(), 2u);
    return std::hypot(p[0][0] - p[1][0], p[0][1] - p[1][1]);
  }
  // k == 2: coordinates in the plane's orthonormal basis u = (1,-1,0)/sqrt2, w = (1,1,-2)/sqrt6.
  std::vector<std::pair<double, double>> q;
  for (const auto& x : p)
    q.emplace_back((x[0] - x[1]) / std::sqrt(2.0), (x[0] + x[1] - 2 * x[2]) / std::sqrt(6.0));
  double cu = 0, cw = 0;
  for (const auto& [u, w] : q) cu += u, cw += w;
  cu /= q.size();
  cw /= q.size();
  std::sort(q.begin(), q.end(), [&](const auto& a, const auto& b) {
    return std::atan2(a.second - cw, a.first - cu) < std::atan2(b.second - cw, b.first - cu);
  });
  double twice_area = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const auto& a = q[i];
    const auto& b = q[(i + 1) % q.size()];
    twice_area += a.first * b.second - b.first * a.second;
  }
  return std::abs(twice_area) / 2;
}

TEST(Eta, CubeSliceVolumes) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  for (int k = 0; k <= 5; ++k) {
    std::uniform_real_distribution<double> param(0.0, k + 1.0);
    for (int j = 0; j < 100; ++j) {
      // Random t almost surely avoids the knots, where the polygon's vertices would coincide.
      const double t = j < 10 ? (k + 1.0) * (j + 0.5) / 10.0 : param(rng);
      const double expected = std::sqrt(k + 1.0) * eta(k, t);
      EXPECT_NEAR(slice_by_projection(k, t), expected, 1e-12) << "k " << k << " t " << t;
      if (k == 1 || k == 2) {
        EXPECT_NEAR(slice_by_polygon(k, t), expected, 1e-12) << "k " << k << " t " << t;
      }
    }
  }
  // The k = 2 slice at t = 1.5 is the regular hexagon of side 1/sqrt2: area (3 sqrt3 / 2) / 2.
  EXPECT_NEAR(slice_by_polygon(2, 1.5), 3 * std::sqrt(3.0) / 4, 1e-14);
  EXPECT_NEAR(std::sqrt(3.0) * eta(2, 1.5), 3 * std::sqrt(3.0) / 4, 1e-14);
}

// (6) Refining the delta sequence approximates eta^k at the control points' centres, O(4^-L).
TEST(Eta, RefinedDeltaSequenceConvergesAtRateFour) {
  for (int k = 2; k <= 5; ++k) {
    SCOPED_TRACE("degree " + std::to_string(k));
    // 2-D points (n, delta_{n,P}), padded by P >= k zeros each side so that eta^k(t - P),
    // supported on [P, P+k+1], lies inside the valid domain [k, 2P+1].
    const int P = k + 2;
    CurveBatch input;
    input.dim = 2;
    std::vector<double> a;
    for (int n = 0; n <= 2 * P; ++n) a.insert(a.end(), {double(n), n == P ? 1.0 : 0.0});
    input.add_curve(a, false);
    const int max_level = 7;
    const std::vector<CurveBatch> levels =
        refine_curves(MaskScheme::bspline(k), input, max_level, true);
    std::vector<double> errors;
    for (int L = 1; L <= max_level; ++L) {
      const std::vector<double> b = to_vector(levels[L].curve(0));
      const double h = std::ldexp(1.0, -L);
      double worst = 0;
      for (std::size_t i = 0; i < b.size() / 2; ++i) {
        const double centre = (i + k * (std::ldexp(1.0, L) - 1) + (k + 1) / 2.0) * h;
        // Linear data is reproduced exactly: the x coordinate is gamma_x(centre) = centre -
        // (k+1)/2.
        EXPECT_NEAR(b[2 * i], centre - (k + 1) / 2.0, 1e-12) << "L " << L << " i " << i;
        worst = std::max(worst, std::abs(b[2 * i + 1] - eta(k, centre - P)));
      }
      errors.push_back(worst);
    }
    for (int L = 1; L < max_level; ++L) {
      EXPECT_GT(errors[L - 1], 0.0);
      EXPECT_GT(errors[L - 1] / errors[L], 3.0) << "from level " << L << " to " << L + 1;
      EXPECT_LT(errors[L - 1] / errors[L], 5.0) << "from level " << L << " to " << L + 1;
    }
    EXPECT_LT(errors.back(), 1e-3);
  }
}

// Degrees 0 and 1 interpolate at the centres exactly: the value at the midpoint of the step and
// the peak of the hat.
TEST(Eta, DeltaSequenceExactForDegreesZeroAndOne) {
  for (int k = 0; k <= 1; ++k) {
    const int P = k + 2;
    std::vector<double> a(2 * P + 1, 0.0);
    a[P] = 1.0;
    CurveBatch input;
    input.dim = 1;
    input.add_curve(a, false);
    const CurveBatch out = refine_curves(MaskScheme::bspline(k), input, 5).back();
    const std::vector<double> b = to_vector(out.curve(0));
    for (std::size_t i = 0; i < b.size(); ++i) {
      const double centre = (i + k * 31.0 + (k + 1) / 2.0) / 32.0;
      EXPECT_NEAR(b[i], eta(k, centre - P), 1e-15) << "k " << k << " i " << i;
    }
  }
}

}  // namespace
}  // namespace subdiv
