// The CPU reference of limit points and tangents of uniform B-spline curves (docs/conventions.md):
// point i of a level tends, as levels go on, to the curve's point at the centre of its basis
// function's support, a fixed combination of it and its neighbours.
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"

namespace subdiv::reference {

LimitStencil bspline_limit_stencil(int degree) {
  if (degree < 0) throw InputError("B-spline degree " + std::to_string(degree) + " must be >= 0");
  LimitStencil stencil;
  stencil.reach = degree / 2;
  // gamma at the centre (k+1)/2 of eta^k(x - i): point i + j weighs eta^k((k+1)/2 - j), and the
  // derivative there (eta^k)' = eta^(k-1)(x) - eta^(k-1)(x - 1), a C^1 curve's from degree 2.
  const double centre = 0.5 * (degree + 1);
  for (int j = -stencil.reach; j <= stencil.reach; ++j) {
    stencil.position.push_back(eta(degree, centre - j));
    stencil.derivative.push_back(
        degree >= 2 ? eta(degree - 1, centre - j) - eta(degree - 1, centre - j - 1) : 0.0);
  }
  stencil.has_derivative = degree >= 2;
  return stencil;
}

std::vector<double> limit_points(const LimitStencil& stencil, std::span<const double> coords,
                                 int dim, bool closed, int levels, bool derivative) {
  if (dim < 1) throw InputError("dimension " + std::to_string(dim) + " must be >= 1");
  if (derivative && !stencil.has_derivative)
    throw InputError("tangents: the curve is not C1 (a B-spline of degree 2 or more is)");
  const auto d = static_cast<std::size_t>(dim);
  const auto n = static_cast<long long>(coords.size() / d);
  const long long r = stencil.reach;
  const std::vector<double>& weights = derivative ? stencil.derivative : stencil.position;
  // d/dt of the original parameter: a level L below it runs 2^L times as fast.
  const double scale = derivative ? std::ldexp(1.0, levels) : 1.0;
  std::vector<double> out;
  // An open curve's first and last r points have no limit on it: their stencils run past it.
  const long long first = closed ? 0 : r, last = closed ? n : n - r;
  for (long long i = first; i < last; ++i)
    for (std::size_t c = 0; c < d; ++c) {
      double sum = 0;
      for (long long j = -r; j <= r; ++j) {
        const long long p = closed ? ((i + j) % n + n) % n : i + j;
        sum +=
            weights[static_cast<std::size_t>(j + r)] * coords[static_cast<std::size_t>(p) * d + c];
      }
      out.push_back(scale * sum);
    }
  return out;
}

}  // namespace subdiv::reference
