#include "inputs/float32_values.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>

#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

std::size_t first_beyond_float32(std::span<const double> values) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!(std::fabs(values[i]) <= static_cast<double>(FLT_MAX))) return i;
  return values.size();
}

std::string number(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.9g", x);
  return buffer;
}

// The spec's words for coordinate k of the input point at `point`, per family.
std::string input_field(const Job&, const CurveJob& curves, std::size_t point, std::size_t k) {
  const auto& offsets = curves.batch.offsets;
  const std::size_t c = static_cast<std::size_t>(
      std::upper_bound(offsets.begin(), offsets.end(), point) - offsets.begin() - 1);
  const std::size_t j = point - offsets[c];
  const auto index = [](std::size_t i) { return "[" + std::to_string(i) + "]"; };
  if (curves.curve_fields.empty())  // a batch: the row of the points file
    return "batch.points: row " + std::to_string(offsets[c] + j) + ", column " + std::to_string(k);
  const std::string& field = curves.curve_fields.at(c);
  if (field.size() > 7 && field.compare(field.size() - 7, 7, ".points") == 0)
    return field + index(j) + index(k);
  return field + ": point " + std::to_string(j + 1) + ", coordinate " + std::to_string(k + 1);
}

std::string input_field(const Job& job, const PieceJob& pieces, std::size_t point, std::size_t k) {
  const std::size_t r = static_cast<std::size_t>(pieces.batch.tuple_size);
  const std::size_t t = point / r, v = point % r;
  const auto index = [](std::size_t i) { return "[" + std::to_string(i) + "]"; };
  const bool from_file = std::any_of(job.inputs.begin(), job.inputs.end(),
                                     [](const InputFile& f) { return f.what == "pieces_file"; });
  return from_file ? "pieces_file: [" + std::to_string(t) + ", " + std::to_string(v) + ", " +
                         std::to_string(k) + "]"
                   : "pieces" + index(t) + index(v) + index(k);
}

}  // namespace

void check_float32_inputs(const Job& job) {
  job.visit([&](const auto& family) {
    const std::vector<double>& coords = family.batch.coords;
    const std::size_t i = first_beyond_float32(coords);
    if (i == coords.size()) return;
    const std::size_t dim = static_cast<std::size_t>(job.dim());
    throw InputError(job.label + ": " + input_field(job, family, i / dim, i % dim) + ": " +
                     number(coords[i]) + " does not fit float32 (largest " + number(FLT_MAX) +
                     "); use --precision f64");
  });
}

void round_to_float32(std::span<double> values) {
  for (double& x : values) x = static_cast<double>(static_cast<float>(x));
}

void round_to_float32(JobResult& result) {
  std::visit(
      [](auto& levels) {
        for (auto& level : levels) round_to_float32(level.coords);
      },
      result.levels);
}

void Float32Rounding::write(std::span<const double> coords) {
  rounded_.assign(coords.begin(), coords.end());
  round_to_float32(rounded_);
  next_.write(rounded_);
}

}  // namespace subdiv::host
