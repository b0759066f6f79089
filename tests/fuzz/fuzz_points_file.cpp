// libFuzzer harness: the points-file reader (one point per line, commas or white space, '#'
// comments, an optional header). Bad text must end in InputError; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "inputs/points_file.hpp"
#include "subdiv/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const subdiv::host::PointsFile points = subdiv::host::parse_points(text, "p.csv");
    // What the reader promises: dim 1..4, whole points, at least one.
    if (points.dim < 1 || points.dim > 4 || points.coords.size() % points.dim != 0 ||
        points.coords.empty())
      __builtin_trap();
  } catch (const subdiv::InputError&) {
  }
  return 0;
}
