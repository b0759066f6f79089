#include "inputs/points_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>

#include "inputs/json_field.hpp"
#include "inputs/read_text.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

bool is_space(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\v' || ch == '\f'; }

// Splits a line into fields: commas separate, and so does white space; ", " counts once.
// Returns nullopt when two commas enclose nothing (an empty field).
std::optional<std::vector<std::string_view>> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  bool after_comma = false;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i == line.size()) break;
    if (line[i] == ',') {
      if (after_comma || fields.empty()) return std::nullopt;
      after_comma = true;
      ++i;
      continue;
    }
    const std::size_t start = i;
    while (i < line.size() && line[i] != ',' && !is_space(line[i])) ++i;
    fields.push_back(line.substr(start, i - start));
    after_comma = false;
  }
  if (after_comma) return std::nullopt;
  return fields;
}

// For a number that from_chars finds out of range (below the least subnormal or above the
// largest double): whether it is too small, by the sign of its decimal exponent, that of its
// first significant digit plus the written one ("0.001e-400": -402).
bool underflows(std::string_view number) {
  std::size_t i = !number.empty() && number.front() == '-' ? 1 : 0;
  long long exponent = 0;
  bool significant = false, after_point = false;
  for (; i < number.size() && number[i] != 'e' && number[i] != 'E'; ++i) {
    if (number[i] == '.') {
      after_point = true;
    } else if (!after_point) {
      significant = significant || number[i] != '0';
      if (significant) ++exponent;
    } else if (!significant) {
      significant = number[i] != '0';
      if (!significant) --exponent;
    }
  }
  long long written = 0;  // saturated: "1e-99999999999999999999" still underflows
  bool negative = false;
  if (++i < number.size() && (number[i] == '-' || number[i] == '+')) negative = number[i++] == '-';
  for (; i < number.size(); ++i) written = std::min(written * 10 + (number[i] - '0'), 1LL << 40);
  return exponent + (negative ? -written : written) < 0;
}

// A number as the whole field: decimal or exponent form, an optional sign; "nan" and "inf"
// parse (so that they can be refused as non-finite) but nothing else does. A number too small
// for a double reads as zero of its sign, as in JSON specs; one too large reads as infinity.
std::optional<double> parse_number(std::string_view field) {
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  double value = 0;
  const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (field.empty() || end != field.data() + field.size()) return std::nullopt;
  if (error == std::errc::result_out_of_range) {
    const bool negative = field.front() == '-';
    if (underflows(field)) return negative ? -0.0 : 0.0;
    return negative ? -HUGE_VAL : HUGE_VAL;  // 1e999: refused as not finite
  }
  if (error != std::errc()) return std::nullopt;
  return value;
}

}  // namespace

PointsFile parse_points(std::string_view text, const std::string& label) {
  PointsFile points;
  bool seen_content = false;
  std::size_t line_number = 0;
  std::size_t first_point_line = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    const auto where = [&] { return label + ":" + std::to_string(line_number) + ": "; };
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    const auto fields = split_fields(line);
    if (!fields) throw InputError(where() + "empty field between commas");
    if (fields->empty()) continue;
    const bool header_allowed = !seen_content;
    seen_content = true;
    std::vector<double> point;
    for (std::size_t f = 0; f < fields->size(); ++f) {
      const std::optional<double> x = parse_number((*fields)[f]);
      if (!x) {
        if (header_allowed) break;  // the optional header line
        throw InputError(where() + "coordinate " + std::to_string(f + 1) +
                         ": expected a number, got \"" + one_line(std::string((*fields)[f])) +
                         "\"");
      }
      if (!std::isfinite(*x))
        throw InputError(where() + "coordinate " + std::to_string(f + 1) +
                         ": expected a finite number, got \"" +
                         one_line(std::string((*fields)[f])) + "\"");
      point.push_back(*x);
    }
    if (point.size() != fields->size()) continue;  // it was the header
    if (points.dim == 0) {
      if (point.size() > 4)
        throw InputError(where() + "expected 1 to 4 coordinates per point, got " +
                         std::to_string(point.size()));
      points.dim = static_cast<int>(point.size());
      first_point_line = line_number;
    } else if (static_cast<int>(point.size()) != points.dim) {
      throw InputError(where() + "expected " + std::to_string(points.dim) +
                       " coordinates (as on line " + std::to_string(first_point_line) + "), got " +
                       std::to_string(point.size()));
    }
    points.coords.insert(points.coords.end(), point.begin(), point.end());
  }
  if (points.dim == 0) throw InputError(label + ": no points (expected one point per line)");
  return points;
}

PointsFile read_points_file(const std::filesystem::path& path) {
  return parse_points(read_text_file(path, "the points file"), path.string());
}

}  // namespace subdiv::host
