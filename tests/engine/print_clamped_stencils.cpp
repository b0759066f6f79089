// Prints the clamped reference's stencils, for tests/engine/clamped_vs_scipy.py: for degrees 1
// to 7 and curves of k + 1 to k + 9 points, a line per input point i: "k n i" and the weights of
// every output on it (the level applied to the unit vector e_i), to 17 digits.
#include <cstdio>
#include <vector>

#include "subdiv/reference.hpp"

int main() {
  for (int k = 1; k <= 7; ++k)
    for (int n = k + 1; n <= k + 9; ++n)
      for (int i = 0; i < n; ++i) {
        std::vector<double> unit(static_cast<std::size_t>(n), 0.0);
        unit[static_cast<std::size_t>(i)] = 1.0;
        std::printf("%d %d %d", k, n, i);
        for (const double w : subdiv::reference::clamped_level(k, unit, 1))
          std::printf(" %.17g", w);
        std::printf("\n");
      }
  return 0;
}
