#include "inputs/npy_reader.hpp"

#include <cmath>
#include <utility>

#include "inputs/npy_file.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

constexpr const char* kFloatExpected = "'<f4' or '<f8'";

std::string value_text(double v) {
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

// Reads a float array of any shape into doubles, checking every value is finite; `where`
// describes element i for messages.
template <class Where>
std::vector<double> read_finite(NpyFile& file, Where&& where) {
  std::vector<double> values(static_cast<std::size_t>(file.header().count()));
  file.read_all<double>([&](std::uint64_t i, double v) {
    if (!std::isfinite(v))
      throw InputError(file.label() + ": value " + value_text(v) + " at " + where(i) +
                       "; expected a finite number");
    values[static_cast<std::size_t>(i)] = v;
  });
  return values;
}

void require_dim(const NpyFile& file, std::uint64_t dim, const char* what) {
  if (dim < 1 || dim > 4)
    throw InputError(file.label() + ": shape " + shape_text(file.header().shape) + ": " + what +
                     " " + std::to_string(dim) + "; expected 1 to 4");
}

// The cross-checks of a curve batch's offsets against its points' row count.
void check_offsets(const std::vector<std::size_t>& offsets, std::size_t rows,
                   const std::string& offsets_label, const std::string& points_label) {
  if (offsets.size() < 2)
    throw InputError(offsets_label + ": shape " + shape_text({offsets.size()}) +
                     " holds no curve; expected at least 2 entries [curves + 1]");
  if (offsets[0] != 0)
    throw InputError(offsets_label + ": offsets[0] is " + std::to_string(offsets[0]) +
                     "; expected 0");
  for (std::size_t c = 0; c + 1 < offsets.size(); ++c) {
    if (offsets[c + 1] < offsets[c])
      throw InputError(offsets_label + ": offsets[" + std::to_string(c + 1) + "] is " +
                       std::to_string(offsets[c + 1]) + ", below offsets[" + std::to_string(c) +
                       "] = " + std::to_string(offsets[c]) + "; expected non-decreasing values");
    if (offsets[c + 1] == offsets[c])
      throw InputError(offsets_label + ": curve " + std::to_string(c) + " is empty (offsets[" +
                       std::to_string(c) + "] = offsets[" + std::to_string(c + 1) + "] = " +
                       std::to_string(offsets[c]) + "); expected at least one point per curve");
  }
  if (offsets.back() != rows)
    throw InputError(offsets_label + ": offsets[" + std::to_string(offsets.size() - 1) +
                     "] (the last) is " + std::to_string(offsets.back()) + "; expected " +
                     std::to_string(rows) + ", the row count of " + points_label);
}

}  // namespace

NpyPoints read_points(const std::filesystem::path& path, const std::string& label) {
  NpyFile file(path, label);
  file.require_type({NpyType::F4, NpyType::F8}, kFloatExpected);
  const auto& shape = file.header().shape;
  if (shape.size() != 2)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " not supported; expected 2 dimensions [points, dim]");
  require_dim(file, shape[1], "dim");
  if (shape[0] == 0)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " holds no point; expected at least one row");
  NpyPoints points;
  points.rows = static_cast<std::size_t>(shape[0]);
  points.cols = static_cast<int>(shape[1]);
  const std::uint64_t cols = shape[1];
  points.values = read_finite(file, [cols](std::uint64_t i) {
    return "row " + std::to_string(i / cols) + ", column " + std::to_string(i % cols);
  });
  return points;
}

std::vector<std::size_t> read_offsets(const std::filesystem::path& path, const std::string& label) {
  NpyFile file(path, label);
  file.require_type({NpyType::I8, NpyType::I4, NpyType::U4, NpyType::U8},
                    "'<i8' (or '<i4', '<u4', '<u8')");
  const auto& shape = file.header().shape;
  if (shape.size() != 1)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " not supported; expected 1 dimension [curves + 1]");
  std::vector<std::size_t> offsets(static_cast<std::size_t>(shape[0]));
  file.read_all<std::int64_t>([&](std::uint64_t i, std::int64_t v) {
    if (v < 0)
      throw InputError(file.label() + ": offsets[" + std::to_string(i) + "] is " +
                       std::to_string(v) + "; expected a value >= 0");
    offsets[static_cast<std::size_t>(i)] = static_cast<std::size_t>(v);
  });
  return offsets;
}

std::vector<std::uint8_t> read_flags(const std::filesystem::path& path, const std::string& label) {
  NpyFile file(path, label);
  file.require_type({NpyType::B1, NpyType::U1}, "'|b1' or '|u1'");
  const auto& shape = file.header().shape;
  if (shape.size() != 1)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " not supported; expected 1 dimension [curves]");
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(shape[0]));
  file.read_all<int>([&](std::uint64_t i, int v) {
    if (v != 0 && v != 1)
      throw InputError(file.label() + ": closed[" + std::to_string(i) + "] is " +
                       std::to_string(v) + "; expected 0 or 1");
    flags[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v);
  });
  return flags;
}

PieceBatch read_pieces(const std::filesystem::path& path, const std::string& label) {
  NpyFile file(path, label);
  file.require_type({NpyType::F4, NpyType::F8}, kFloatExpected);
  const auto& shape = file.header().shape;
  if (shape.size() != 3)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " not supported; expected 3 dimensions [pieces, r, dim]");
  if (shape[0] == 0)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " holds no piece; expected at least one");
  if (shape[1] == 0 || shape[1] > 1024)
    throw InputError(file.label() + ": shape " + shape_text(shape) + ": tuple size " +
                     std::to_string(shape[1]) + "; expected 1 to 1024 points per piece");
  require_dim(file, shape[2], "dim");
  PieceBatch batch;
  batch.tuple_size = static_cast<int>(shape[1]);
  batch.dim = static_cast<int>(shape[2]);
  const std::uint64_t r = shape[1], dim = shape[2];
  batch.coords = read_finite(file, [r, dim](std::uint64_t i) {
    return "piece " + std::to_string(i / (r * dim)) + ", point " + std::to_string(i / dim % r) +
           ", coordinate " + std::to_string(i % dim);
  });
  return batch;
}

CurveBatch load_curve_batch(const NpyCurveFiles& files) {
  using Role = CurveFileError::Role;
  // Runs one step; its InputError becomes a CurveFileError for `role`'s file.
  const auto step = [](Role role, auto&& run) {
    try {
      return run();
    } catch (const CurveFileError&) {
      throw;
    } catch (const InputError& e) {
      throw CurveFileError(role, e.what());
    }
  };
  const std::string points_label = npy_label(files.points, files.points_label);
  const std::string offsets_label = npy_label(files.offsets, files.offsets_label);
  NpyPoints points = step(Role::Points, [&] { return read_points(files.points, points_label); });
  std::vector<std::size_t> offsets = step(Role::Offsets, [&] {
    std::vector<std::size_t> read = read_offsets(files.offsets, offsets_label);
    check_offsets(read, points.rows, offsets_label, points_label);
    return read;
  });
  const std::size_t curves = offsets.size() - 1;
  std::vector<std::uint8_t> closed(curves, 0);
  if (!files.closed.empty()) {
    closed = step(Role::Closed, [&] {
      const std::string closed_label = npy_label(files.closed, files.closed_label);
      std::vector<std::uint8_t> flags = read_flags(files.closed, closed_label);
      if (flags.size() != curves)
        throw InputError(closed_label + ": shape " + shape_text({flags.size()}) + " holds " +
                         std::to_string(flags.size()) + " flags; expected " +
                         std::to_string(curves) + ", one per curve of " + offsets_label);
      return flags;
    });
  }
  CurveBatch batch;
  batch.dim = points.cols;
  batch.coords = std::move(points.values);
  batch.offsets = std::move(offsets);
  batch.closed = std::move(closed);
  return batch;
}

}  // namespace subdiv::host
