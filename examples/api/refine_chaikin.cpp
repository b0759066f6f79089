// Refines a closed square with Chaikin's corner cutting (the degree-2 B-spline) on the GPU
// through the subdiv library, checks it against the CPU reference and prints the points.
#include <cmath>
#include <cstdio>
#include <exception>
#include <subdiv/reference.hpp>
#include <subdiv/refine.hpp>
#include <subdiv/tolerance.hpp>

int main() {
  try {
    subdiv::CurveBatch square;  // 2-D by default
    square.add_curve(std::vector<double>{0, 0, 1, 0, 1, 1, 0, 1}, /*is_closed=*/true);
    const subdiv::MaskScheme chaikin = subdiv::MaskScheme::bspline(2);

    subdiv::RefineOptions options;
    options.levels = 3;
    subdiv::Refiner refiner;  // Vulkan, default device
    const subdiv::CurveBatch refined = refiner.refine(chaikin, square, options).last();
    const subdiv::CurveBatch expected = subdiv::reference::refine_curves(chaikin, square, 3)[0];

    double worst = 0;
    for (std::size_t i = 0; i < refined.coords.size(); ++i)
      worst = std::max(worst, std::abs(refined.coords[i] - expected.coords[i]));
    std::printf("%zu points on %s, max |gpu - cpu| = %.3g\n", refined.point_count(),
                refiner.device()->name.c_str(), worst);
    for (std::size_t i = 0; i < refined.point_count(); ++i)
      std::printf("%.9g %.9g\n", refined.coords[2 * i], refined.coords[2 * i + 1]);
    return worst <= subdiv::tolerance(subdiv::Precision::F32, 3, 1.0, 1.0) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "refine_chaikin: %s\n", e.what());
    return 3;
  }
}
