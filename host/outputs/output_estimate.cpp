#include "outputs/output_estimate.hpp"

#include <sys/stat.h>
#include <sys/statvfs.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

namespace subdiv::host {

namespace {

// Characters of the decimal numbers 0 .. n-1 together.
double digits_below(double n) {
  double total = 0;
  double low = 0, high = 10;
  for (int width = 1; low < n; ++width, low = high, high *= 10)
    total += (std::min(n, high) - low) * width;
  return std::max(total, 0.0);
}

double digits_of(double n) { return n < 10 ? 1 : std::floor(std::log10(n)) + 1; }

// Per level to write, each curve's points.
std::vector<std::vector<double>> curve_sizes(const Job& job, const CurveJob& curves,
                                             bool all_levels) {
  std::vector<std::vector<double>> levels;
  std::vector<double> n(curves.batch.curve_count());
  for (std::size_t c = 0; c < n.size(); ++c) n[c] = static_cast<double>(curves.batch.curve_size(c));
  const double k = curves.scheme.support();
  for (int l = 0; l <= job.levels; ++l) {
    if (all_levels || l == job.levels) levels.push_back(n);
    for (std::size_t c = 0; c < n.size(); ++c)
      n[c] = curves.batch.closed[c] != 0 ? 2 * n[c] : std::max(0.0, 2 * n[c] - k + 2);
  }
  return levels;
}

// The bytes of a CSV row of `rows` points' coordinates, separators and level column.
struct CsvRows {
  double dim, number;
  bool all_levels;
  double operator()(double rows, int level) const {
    return rows * (dim * (1 + number) + 1 + (all_levels ? digits_of(level) + 1 : 0));
  }
};

// CSV's index columns exactly, per family, over the rows of each level written, added to
// `bytes` (the header) in turn.
double csv_rows_bytes(const Job& job, const CurveJob& curves, const CsvRows& row, double bytes) {
  const int first = row.all_levels ? 0 : job.levels;
  const std::vector<std::vector<double>> levels = curve_sizes(job, curves, row.all_levels);
  for (std::size_t i = 0; i < levels.size(); ++i)
    for (std::size_t c = 0; c < levels[i].size(); ++c)
      bytes += row(levels[i][c], first + static_cast<int>(i)) +
               levels[i][c] * (digits_of(static_cast<double>(c)) + 1) + digits_below(levels[i][c]);
  return bytes;
}

double csv_rows_bytes(const Job& job, const PieceJob& pieces, const CsvRows& row, double bytes) {
  const int first = row.all_levels ? 0 : job.levels;
  const double roots = static_cast<double>(pieces.batch.piece_count());
  const double r = pieces.batch.tuple_size;
  for (int l = first; l <= job.levels; ++l) {
    const double per_root = std::pow(static_cast<double>(pieces.scheme.map_count()), l);
    bytes += row(roots * per_root * r, l) + digits_below(roots) * per_root * r +
             2 * roots * per_root * r + roots * r * digits_below(per_root) +
             roots * per_root * digits_below(r);
  }
  return bytes;
}

// CSV: the index columns exactly, each number `number` characters, separators and newlines.
double csv_bytes(const Job& job, double number, bool all_levels) {
  const CsvRows row{static_cast<double>(job.dim()), number, all_levels};
  const double header = 40;
  return job.visit([&](const auto& family) { return csv_rows_bytes(job, family, row, header); });
}

// The per-family terms of the other formats: the elements (curves, or pieces of the last
// level), and the bytes SVG, PLY and npy/raw spend on them beyond the points.
struct FamilyBytes {
  double elements = 0;
  double svg = 0;            // curves: an element each, with its style
  double ply = 0;            // the edges or faces
  bool has_offsets = false;  // npy and raw: an offsets array beside the points
  double offsets = 0;        // its data (without an npy header)
};

FamilyBytes family_bytes(const CurveJob& curves, double points) {
  FamilyBytes b;
  b.elements = static_cast<double>(curves.batch.curve_count());
  b.svg = 80 * b.elements;
  b.ply = points * (1 + 4 * 2);
  b.has_offsets = true;
  b.offsets = (b.elements + 1) * 8;
  return b;
}

FamilyBytes family_bytes(const PieceJob& pieces, double points) {
  FamilyBytes b;
  b.elements = points / std::max(pieces.batch.tuple_size, 1);
  // Faces: a count byte and 4-byte indices; a segment is a face of 2 (PlyLayout).
  const double r = pieces.batch.tuple_size;
  const double per_piece = pieces.piece == PieceKind::Tetrahedron ? 4 * (1 + 4 * 3)
                           : pieces.piece == PieceKind::Polyline  ? (r - 1) * (1 + 4 * 2)
                           : r == 2                               ? 1 + 4 * 2
                                                                  : 1 + 4 * r;
  b.ply = b.elements * per_piece;
  return b;
}

}  // namespace

OutputEstimate estimate_output(const Job& job, Format format, int digits, int scalar_bytes,
                               bool all_levels, bool indexed) {
  OutputEstimate e;
  const double number = digits + 3;
  const double dim = job.dim();
  const double points = points_at_level(job, job.levels);
  const FamilyBytes family = job.visit([&](const auto& f) { return family_bytes(f, points); });
  const double elements = family.elements;
  const double input = points_at_level(job, 0);
  e.basis = "an estimate: " + std::to_string(digits) +
            " significant digits and 3 characters a number, fewer for round numbers";
  switch (format) {
    case Format::Csv:
      e.bytes = csv_bytes(job, number, all_levels);
      break;
    case Format::Svg:  // "x,y " a point (2-D projection, 8 digits), the input drawn too
      e.bytes = 1000 + (points + input) * (2 * (8 + 3) + 2) + elements * 4 + 80 * elements / 4096 +
                family.svg;
      break;
    case Format::Obj: {  // "v x y 0" a point (no point shared), "f a b c" / "l a b ..." over them
      const double index = digits_of(points) + 1;
      const double coords = std::min(dim, 3.0);
      e.bytes = 200 + points * (5 + coords * number + (3 - coords)) + points * index + elements * 3;
      break;
    }
    case Format::Ply: {  // binary: x, y, z (and w) a vertex, then edges or faces
      const double coords = std::max(3.0, dim) * scalar_bytes;
      // An indexed mesh shares points within a parent: at most as many vertices as points.
      static_cast<void>(indexed);
      e.bytes = 400 + points * coords + family.ply;
      e.basis = "an estimate: the vertices exactly, the edges or faces by their count";
      break;
    }
    case Format::Npy:
    case Format::Raw:
      e.bytes = points * dim * scalar_bytes + (format == Format::Npy ? 128 : 0) +
                (family.has_offsets ? family.offsets + (format == Format::Npy ? 128 : 0) : 0) +
                (format == Format::Raw ? 300 : 0);
      e.exact = format == Format::Npy;
      e.basis = format == Format::Npy
                    ? std::to_string(static_cast<std::uint64_t>(e.bytes)) + " bytes"
                    : "the data exactly, the JSON sidecar about";
      break;
  }
  return e;
}

std::optional<double> free_space_for(const std::string& path) {
  if (path == "-") return std::nullopt;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) return std::nullopt;
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (folder.empty()) folder = ".";
  struct statvfs fs {};
  if (::statvfs(folder.c_str(), &fs) != 0) return std::nullopt;
  return static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize);
}

}  // namespace subdiv::host
