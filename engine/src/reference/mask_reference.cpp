// The CPU reference for curves: double precision, plain loops that follow docs/conventions.md
// literally. Speed does not matter here; being obviously right does.
#include <cmath>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "reference/levels.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"

namespace subdiv::reference {

namespace {

// floor(a / b) for b > 0 and any sign of a (C++ division truncates towards zero).
long long floor_div(long long a, long long b) {
  const long long q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}

// The true modulo, in 0..b-1 for b > 0: a closed curve's a_n = a_{n mod N} for negative n too.
long long true_mod(long long a, long long b) {
  const long long r = a % b;
  return r < 0 ? r + b : r;
}

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double value = 1.0;
  for (int i = 0; i < k; ++i) value = value * (n - i) / (i + 1);
  return value;
}

std::size_t point_count(std::span<const double> coords, int dim) {
  if (dim < 1) throw InputError("dimension " + std::to_string(dim) + " must be >= 1");
  if (coords.size() % static_cast<std::size_t>(dim) != 0)
    throw InputError(std::to_string(coords.size()) + " coordinates, not a multiple of dim " +
                     std::to_string(dim));
  return coords.size() / static_cast<std::size_t>(dim);
}

}  // namespace

long long open_level_size(long long n, int support) {
  const long long size = 2 * n - support + 2;
  return size > 0 ? size : 0;
}

std::vector<double> mask_level(std::span<const double> mask, std::span<const double> coords,
                               int dim, bool closed) {
  const long long K = static_cast<long long>(mask.size());
  if (K == 0) throw InputError("mask has no coefficients");
  const long long N = static_cast<long long>(point_count(coords, dim));
  const std::size_t d = static_cast<std::size_t>(dim);

  // The outputs kept: all 2N of a period when closed, only the fully supported ones when open.
  long long first = 0, last = 2 * N - 1;
  if (closed) {
    if (N < 1) throw InputError("a closed curve needs at least 1 point");
  } else {
    first = K - 2;
    // One level alone only needs 2N - K + 2 >= 1, i.e. N >= K/2 (refine_curves asks for more).
    if (open_level_size(N, static_cast<int>(K)) <= 0)
      throw InputError("an open curve of " + std::to_string(N) +
                       " points has no points left after one level of a mask of support " +
                       std::to_string(K) + "; it needs at least " + std::to_string(K / 2) +
                       " points");
  }

  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(last - first + 1) * d);
  std::vector<double> b(d);
  for (long long m = first; m <= last; ++m) {
    // b_m = sum over n of s_{m-2n} a_n, where 0 <= m - 2n <= K - 1.
    const long long n_lo = -floor_div(-(m - K + 1), 2);  // ceil((m - K + 1) / 2)
    const long long n_hi = floor_div(m, 2);
    for (double& x : b) x = 0.0;
    for (long long n = n_lo; n <= n_hi; ++n) {
      const double s = mask[static_cast<std::size_t>(m - 2 * n)];
      // Closed: a true modulo, since on a short curve the mask wraps around more than once.
      // Open: m >= K - 2 and m <= 2N - 1 keep n inside 0..N-1 already.
      const long long index = closed ? true_mod(n, N) : n;
      for (std::size_t c = 0; c < d; ++c)
        b[c] += s * coords[static_cast<std::size_t>(index) * d + c];
    }
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

std::vector<double> lane_riesenfeld_level(int degree, std::span<const double> coords, int dim,
                                          bool closed) {
  if (degree < 0) throw InputError("degree " + std::to_string(degree) + " must be >= 0");
  const std::size_t N = point_count(coords, dim);
  const std::size_t d = static_cast<std::size_t>(dim);
  if (closed && N < 1) throw InputError("a closed curve needs at least 1 point");
  if (!closed && open_level_size(static_cast<long long>(N), degree + 2) <= 0)
    throw InputError("an open curve of " + std::to_string(N) +
                     " points has no points left after one level of degree " +
                     std::to_string(degree));

  // D: every point doubled.
  std::vector<double> p;
  p.reserve(2 * N * d);
  for (std::size_t n = 0; n < N; ++n)
    for (int twice = 0; twice < 2; ++twice)
      for (std::size_t c = 0; c < d; ++c) p.push_back(coords[n * d + c]);

  // A, `degree` times: each point becomes the average of itself and its successor. On a closed
  // curve the successor of the last point is the first; an open curve loses its last point.
  for (int pass = 0; pass < degree; ++pass) {
    const std::size_t size = p.size() / d;
    const std::size_t kept = closed ? size : size - 1;
    std::vector<double> q(kept * d);
    for (std::size_t i = 0; i < kept; ++i) {
      const std::size_t next = (i + 1) % size;
      for (std::size_t c = 0; c < d; ++c) q[i * d + c] = 0.5 * (p[i * d + c] + p[next * d + c]);
    }
    p = std::move(q);
  }
  return p;
}

double eta(int degree, double t) {
  if (degree < 0) throw InputError("B-spline degree " + std::to_string(degree) + " must be >= 0");
  const int k = degree;
  // Support [0, k+1); half open so that eta^0 is the indicator of [0, 1).
  if (!(t >= 0.0 && t < k + 1.0)) return 0.0;
  // For k >= 1 eta^k is continuous and symmetric about (k+1)/2; evaluating on the left half
  // keeps the alternating sum short, which limits cancellation near the right end.
  if (k >= 1 && t > 0.5 * (k + 1)) t = (k + 1) - t;
  double sum = 0.0;
  const int top = static_cast<int>(std::floor(t));
  for (int j = 0; j <= top; ++j) {
    const double term = binomial(k + 1, j) * std::pow(t - j, k);
    sum += (j % 2 == 0) ? term : -term;
  }
  double factorial = 1.0;
  for (int i = 2; i <= k; ++i) factorial *= i;
  return sum / factorial;
}

std::vector<CurveBatch> refine_curves(const MaskScheme& scheme, const CurveBatch& input, int levels,
                                      bool all_levels) {
  if (levels < 0) throw InputError("levels " + std::to_string(levels) + " must be >= 0");
  const int K = scheme.support();
  if (K == 0) throw InputError("mask '" + scheme.name + "' has no coefficients");
  if (input.dim < 1) throw InputError("dimension " + std::to_string(input.dim) + " must be >= 1");
  if (input.offsets.empty() || input.offsets.size() != input.closed.size() + 1 ||
      input.coords.size() != input.point_count() * static_cast<std::size_t>(input.dim))
    throw InputError("curve batch is inconsistent: offsets, closed flags and coords disagree");

  // Check every curve before any work, so the error names the curve and what it needs.
  if (levels > 0) {
    for (std::size_t c = 0; c < input.curve_count(); ++c) {
      const long long n = static_cast<long long>(input.curve_size(c));
      if (input.closed[c]) {
        if (n < 1)
          throw InputError("curves[" + std::to_string(c) +
                           "]: a closed curve needs at least 1 point");
        continue;
      }
      // docs/conventions.md: refining an open curve needs N > K - 2 points. With N <= K - 2 its
      // valid domain [k, N] is empty or a single point, and its levels stay put or shrink away;
      // with N >= K - 1 every level has more points than the one before (2N - K + 2 > N).
      if (n <= K - 2)
        throw InputError("curves[" + std::to_string(c) + "]: an open curve of " +
                         std::to_string(n) + " points cannot be refined by " + scheme.name +
                         " (support " + std::to_string(K) + "); it needs at least " +
                         std::to_string(K - 1) + " points");
    }
  }

  return refine_levels(input, levels, all_levels, [&](const CurveBatch& previous) {
    CurveBatch next;
    next.dim = previous.dim;
    for (std::size_t c = 0; c < previous.curve_count(); ++c) {
      const std::vector<double> refined =
          mask_level(scheme.coefficients, previous.curve(c), previous.dim, previous.closed[c] != 0);
      next.add_curve(refined, previous.closed[c] != 0);
    }
    return next;
  });
}

}  // namespace subdiv::reference
