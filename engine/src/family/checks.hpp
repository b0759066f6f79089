// Checks every family's job makes of its input, before anything is planned.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "subdiv/error.hpp"

namespace subdiv {

// Throws InputError naming `what` and the index of the first coordinate that is not finite.
inline void check_finite(const std::vector<double>& coords, const char* what) {
  for (std::size_t i = 0; i < coords.size(); ++i)
    if (!std::isfinite(coords[i]))
      throw InputError(std::string(what) + ": coordinate " + std::to_string(i) + " is not finite");
}

}  // namespace subdiv
