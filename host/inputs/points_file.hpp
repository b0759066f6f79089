// Points files: one point per line, coordinates separated by commas and/or white space,
// '#' starts a comment, and the first line that holds anything may be a header of names.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace subdiv::host {

struct PointsFile {
  int dim = 0;                 // coordinates per point (1..4)
  std::vector<double> coords;  // dim per point
  std::size_t point_count() const { return dim > 0 ? coords.size() / dim : 0; }
};

// Parses the text of a points file; errors name `label` and the line ("poly.csv:7: ...").
// Every point must have the same number of finite coordinates, from 1 to 4; at least one point.
PointsFile parse_points(std::string_view text, const std::string& label);

// Reads and parses a file (throws InputError when it cannot be read).
PointsFile read_points_file(const std::filesystem::path& path);

}  // namespace subdiv::host
