#include "subdiv/tolerance.hpp"

#include <cmath>
#include <limits>

namespace subdiv {

double epsilon(Precision precision) {
  return precision == Precision::F32 ? std::numeric_limits<float>::epsilon()
                                     : std::numeric_limits<double>::epsilon();
}

double tolerance(Precision precision, int level, double growth, double max_abs) {
  constexpr double c = 4.0;
  return c * (level + 1) * epsilon(precision) * std::pow(std::max(growth, 1.0), level) * max_abs;
}

}  // namespace subdiv
