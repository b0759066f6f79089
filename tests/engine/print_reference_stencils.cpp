// Prints stencils of the CPU reference, for tests/engine/reference_vs_scipy.py:
// - "clamped k n i w...": for degrees 1 to 7 and clamped curves of k + 1 to k + 9 points, the
//   weights of every output of one level on input point i (the level applied to e_i);
// - "limit k w..." and "derivative k w...": the uniform B-spline's limit stencils, degrees 0
//   (positions) or 2 (derivatives) to 7.
// All to 17 digits.
#include <cstdio>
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
  return 0;
}
