// The CPU reference for B-spline curves on any knots (docs/conventions.md): clamped levels, knot
// insertion at the midpoint of every knot interval by blossoming, and de Boor's evaluation with
// derivatives. Plain and obviously right; O(N k^2) a level, so that long curves stay affordable.
#include <algorithm>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"

namespace subdiv::reference {

namespace {

void check_clamped(long long n, int degree) {
  if (degree < 1) throw InputError("degree " + std::to_string(degree) + " must be >= 1");
  if (n < degree + 1)
    throw InputError("a clamped curve of degree " + std::to_string(degree) + " needs at least " +
                     std::to_string(degree + 1) + " points, got " + std::to_string(n));
}

// The index mu of the knot interval [t_mu, t_mu+1) that holds u, among the curve's spans
// (degree <= mu <= n - 1); u at the end of the domain takes the last span.
std::size_t span_of(std::span<const double> knots, int degree, std::size_t n, double u) {
  std::size_t mu = static_cast<std::size_t>(degree);
  while (mu + 1 < n && knots[mu + 1] <= u) ++mu;
  return mu;
}

// The blossom (polar form) of the curve at args[0..k-1], by de Boor's recursion on the span mu
// whose knots bracket the arguments: step r uses the r-th argument in place of t.
std::vector<double> blossom(std::span<const double> knots, int degree,
                            std::span<const double> coords, int dim, std::size_t mu,
                            std::span<const double> args) {
  const auto k = static_cast<std::size_t>(degree);
  const auto d = static_cast<std::size_t>(dim);
  std::vector<double> p((k + 1) * d);  // p[i] is control point mu - k + i
  for (std::size_t i = 0; i <= k; ++i)
    for (std::size_t c = 0; c < d; ++c) p[i * d + c] = coords[(mu - k + i) * d + c];
  for (std::size_t r = 1; r <= k; ++r) {
    const double u = args[r - 1];
    for (std::size_t i = k; i >= r; --i) {  // downwards: p[i - 1] is still the previous step's
      const std::size_t j = mu - k + i;     // the control point's index
      const double left = knots[j], right = knots[j + k + 1 - r];
      const double a = (u - left) / (right - left);
      for (std::size_t c = 0; c < d; ++c)
        p[i * d + c] = (1.0 - a) * p[(i - 1) * d + c] + a * p[i * d + c];
    }
  }
  return {p.begin() + static_cast<std::ptrdiff_t>(k * d), p.end()};
}

}  // namespace

std::vector<double> clamped_knots(long long n, int degree) {
  check_clamped(n, degree);
  std::vector<double> knots;
  knots.reserve(static_cast<std::size_t>(n + degree + 1));
  for (int i = 0; i <= degree; ++i) knots.push_back(0.0);
  for (long long i = 1; i < n - degree; ++i) knots.push_back(static_cast<double>(i));
  for (int i = 0; i <= degree; ++i) knots.push_back(static_cast<double>(n - degree));
  return knots;
}

std::vector<double> clamped_level(int degree, std::span<const double> coords, int dim) {
  if (dim < 1) throw InputError("dimension " + std::to_string(dim) + " must be >= 1");
  const auto d = static_cast<std::size_t>(dim);
  const auto n = static_cast<long long>(coords.size() / d);
  check_clamped(n, degree);
  const std::vector<double> knots = clamped_knots(n, degree);
  // The refined knots: every interval's midpoint inserted, on the same parameter: the clamped
  // vector of 2n - k points, halved (exactly: halves of integers).
  const long long out = 2 * n - degree;
  std::vector<double> refined = clamped_knots(out, degree);
  for (double& t : refined) t *= 0.5;
  // New control point j is the blossom at its k interior knots tau_{j+1} .. tau_{j+k}, of the
  // polynomial piece on a nonempty interval of its support [tau_j, tau_{j+k+1}]: the first one,
  // which lies within one span of the old knots.
  std::vector<double> result;
  result.reserve(static_cast<std::size_t>(out) * d);
  for (long long j = 0; j < out; ++j) {
    auto i = static_cast<std::size_t>(j);
    while (refined[i + 1] <= refined[i]) ++i;
    const std::span<const double> args(refined.data() + j + 1, static_cast<std::size_t>(degree));
    const std::size_t mu = span_of(knots, degree, static_cast<std::size_t>(n), refined[i]);
    const std::vector<double> p = blossom(knots, degree, coords, dim, mu, args);
    result.insert(result.end(), p.begin(), p.end());
  }
  return result;
}

std::vector<double> evaluate_bspline(std::span<const double> knots, int degree,
                                     std::span<const double> coords, int dim, double t,
                                     int derivative) {
  if (dim < 1) throw InputError("dimension " + std::to_string(dim) + " must be >= 1");
  const auto d = static_cast<std::size_t>(dim);
  const std::size_t n = coords.size() / d;
  if (knots.size() != n + static_cast<std::size_t>(degree) + 1)
    throw InputError("evaluate_bspline: " + std::to_string(knots.size()) + " knots for " +
                     std::to_string(n) + " points of degree " + std::to_string(degree));
  if (derivative < 0)
    throw InputError("derivative " + std::to_string(derivative) + " must be >= 0");
  if (derivative > degree) return std::vector<double>(d, 0.0);
  // The derivative of a degree-k spline is the degree k-1 spline on the knots without their
  // first and last, with coefficients k (c_{i+1} - c_i) / (t_{i+k+1} - t_{i+1}) (0 where that
  // interval is empty).
  std::vector<double> t_now(knots.begin(), knots.end()), c_now(coords.begin(), coords.end());
  int k = degree;
  for (int r = 0; r < derivative; ++r, --k) {
    const std::size_t m = c_now.size() / d;
    std::vector<double> c_next((m - 1) * d);
    for (std::size_t i = 0; i + 1 < m; ++i) {
      const double span = t_now[i + static_cast<std::size_t>(k) + 1] - t_now[i + 1];
      for (std::size_t c = 0; c < d; ++c)
        c_next[i * d + c] = span > 0 ? k * (c_now[(i + 1) * d + c] - c_now[i * d + c]) / span : 0.0;
    }
    c_now = std::move(c_next);
    t_now = std::vector<double>(t_now.begin() + 1, t_now.end() - 1);
  }
  const std::vector<double> args(static_cast<std::size_t>(k), t);
  return blossom(t_now, k, c_now, dim, span_of(t_now, k, c_now.size() / d, t), args);
}

}  // namespace subdiv::reference
