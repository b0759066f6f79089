// Prints stencils of the CPU reference, for tests/engine/reference_vs_scipy.py:
// - "clamped k n i w...": for degrees 1 to 7 and clamped curves of k + 1 to k + 9 points, the
//   weights of every output of one level on input point i (the level applied to e_i);
// - "limit k w..." and "derivative k w...": the uniform B-spline's limit stencils, degrees 0
//   (positions) or 2 (derivatives) to 7;
// - "eval knots k n D t value": de Boor's evaluation of the curve with coefficients
//   sin(1.7 i + 0.3) on the clamped or uniform knots, derivative D, at parameters over the domain.
// All to 17 digits.
#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>

#include "subdiv/reference.hpp"

namespace {

void print(const char* what, int k, const std::vector<double>& weights) {
  std::printf("%s %d", what, k);
  for (const double w : weights) std::printf(" %.17g", w);
  std::printf("\n");
}

}  // namespace

int main() {
  for (int k = 1; k <= 7; ++k)
    for (int n = k + 1; n <= k + 9; ++n)
      for (int i = 0; i < n; ++i) {
        std::vector<double> unit(static_cast<std::size_t>(n), 0.0);
        unit[static_cast<std::size_t>(i)] = 1.0;
        std::printf("clamped %d %d %d", k, n, i);
        for (const double w : subdiv::reference::clamped_level(k, unit, 1))
          std::printf(" %.17g", w);
        std::printf("\n");
      }
  for (int k = 0; k <= 7; ++k) {
    const subdiv::reference::LimitStencil s = subdiv::reference::bspline_limit_stencil(k);
    print("limit", k, s.position);
    if (s.has_derivative) print("derivative", k, s.derivative);
  }
  for (int k = 1; k <= 5; ++k) {
    const int n = k + 4;
    std::vector<double> c;
    for (int i = 0; i < n; ++i) c.push_back(std::sin(1.7 * i + 0.3));
    std::vector<double> uniform;
    for (int i = 0; i <= n + k; ++i) uniform.push_back(i);
    const std::vector<double> clamped = subdiv::reference::clamped_knots(n, k);
    for (const auto& [name, knots, from, to] :
         {std::tuple{"clamped", clamped, 0.0, double(n - k)},
          std::tuple{"uniform", uniform, double(k), double(n)}})
      for (int s = 0; s <= 12; ++s) {
        const double t = from + (to - from) * s / 12.0;
        for (int D = 0; D <= k + 1; ++D)
          std::printf("eval %s %d %d %d %.17g %.17g\n", name, k, n, D, t,
                      subdiv::reference::evaluate_bspline(knots, k, c, 1, t, D)[0]);
      }
  }
  return 0;
}
