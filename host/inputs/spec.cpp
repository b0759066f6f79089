#include "inputs/spec.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "inputs/json_field.hpp"
#include "inputs/npy_reader.hpp"
#include "inputs/points_file.hpp"
#include "inputs/read_text.hpp"
#include "inputs/spec_scheme.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

// ---------------------------------------------------------------------------------------------
// Points

// The dimension the whole job's points share, fixed by the first point seen.
struct Dimension {
  int dim = 0;
  std::string source;  // the field that fixed it, for messages
};

void read_point(const Field& point, Dimension& dimension, std::vector<double>& out) {
  if (!point.json().is_array()) point.fail_expected("an array of coordinates");
  const std::size_t n = point.json().size();
  if (dimension.dim == 0) {
    if (n < 1 || n > 4)
      point.fail("expected 1 to 4 numbers (a point's coordinates), got " + std::to_string(n));
    dimension.dim = static_cast<int>(n);
    dimension.source = point.path();
  } else if (n != static_cast<std::size_t>(dimension.dim)) {
    point.fail("expected " + std::to_string(dimension.dim) + " numbers, got " + std::to_string(n) +
               " (points have the dimension of " + dimension.source + ")");
  }
  for (std::size_t c = 0; c < n; ++c) out.push_back(point[c].number());
}

std::vector<double> read_curve_points(const Field& curve, const std::filesystem::path& base_dir,
                                      Dimension& dimension) {
  const bool inline_points = curve.has("points");
  const bool file_points = curve.has("points_file");
  if (inline_points == file_points)
    curve.fail(std::string("expected exactly one of \"points\" or \"points_file\", got ") +
               (inline_points ? "both" : "neither"));
  std::vector<double> coords;
  if (inline_points) {
    const Field points = curve.member("points", "an array of points");
    const std::size_t n = points.expect_array("a non-empty array of points", 1);
    for (std::size_t i = 0; i < n; ++i) read_point(points[i], dimension, coords);
    return coords;
  }
  const Field file = curve.member("points_file", "a file name");
  const std::string name = file.string();
  if (name.empty()) file.fail_expected("a file name");
  std::filesystem::path path(name);
  if (path.is_relative()) path = base_dir / path;
  PointsFile points;
  try {
    points = read_points_file(path);
  } catch (const InputError& e) {
    file.fail(e.what());
  }
  if (dimension.dim == 0) {
    dimension.dim = points.dim;
    dimension.source = file.path();
  } else if (points.dim != dimension.dim) {
    file.fail(path.string() + " has points of " + std::to_string(points.dim) +
              " coordinates, expected " + std::to_string(dimension.dim) +
              " (points have the dimension of " + dimension.source + ")");
  }
  return std::move(points.coords);
}

// A data file named by a spec field, resolved against the spec's folder.
std::filesystem::path data_path(const Field& field, const std::filesystem::path& base_dir) {
  const std::string name = field.string();
  if (name.empty()) field.fail_expected("a .npy file name");
  std::filesystem::path path(name);
  if (path.is_relative()) path = base_dir / path;
  return path;
}

// The open curves the mask cannot refine: N <= K - 2 points. `where` names the curve.
void check_open_curve(std::size_t n, bool closed, const MaskScheme& mask, int levels,
                      const Field& field, const std::string& where) {
  const std::size_t k = static_cast<std::size_t>(mask.support());
  if (closed || levels == 0 || k < 2 || n > k - 2) return;
  field.fail(where + "an open curve needs at least " + std::to_string(k - 1) + " points for the " +
             mask.name + " mask (support K = " + std::to_string(k) + ", so N > K - 2), got " +
             std::to_string(n) + "; add points, close the curve or use levels 0");
}

// "batch": {"points": "p.npy", "offsets": "o.npy", "closed": "c.npy"}: the curves from .npy
// files (npy_reader.hpp). "closed" is optional: without it every curve is open.
CurveBatch parse_batch(const Field& batch, const std::filesystem::path& base_dir,
                       const MaskScheme& mask, int levels) {
  batch.expect_object({"points", "offsets", "closed"},
                      "a batch of .npy files {\"points\", \"offsets\", \"closed\" (optional: "
                      "all open without it)}");
  const Field points = batch.member("points", "a .npy file of [points, dim] float32 or float64");
  const Field offsets =
      batch.member("offsets",
                   "a .npy file of [curves + 1] int64 offsets (curve c is rows offsets[c] .. "
                   "offsets[c+1]-1 of \"points\")");
  const std::optional<Field> closed = batch.optional_member("closed");
  NpyCurveFiles files;
  files.points = data_path(points, base_dir);
  files.offsets = data_path(offsets, base_dir);
  if (closed) files.closed = data_path(*closed, base_dir);
  CurveBatch curves;
  try {
    curves = load_curve_batch(files);
  } catch (const CurveFileError& e) {
    switch (e.role()) {
      case CurveFileError::Role::Points:
        points.fail(e.what());
      case CurveFileError::Role::Offsets:
        offsets.fail(e.what());
      case CurveFileError::Role::Closed:
        closed.value_or(batch).fail(e.what());
    }
  }
  for (std::size_t c = 0; c < curves.curve_count(); ++c)
    check_open_curve(curves.curve_size(c), curves.closed[c] != 0, mask, levels, offsets,
                     files.offsets.string() + ": curve " + std::to_string(c) + " (rows " +
                         std::to_string(curves.offsets[c]) + " .. " +
                         std::to_string(curves.offsets[c + 1] - 1) + "): ");
  return curves;
}

// "pieces_file": "r.npy" holding [pieces, r, dim] float32 or float64.
PieceBatch parse_pieces_file(const Field& file, const std::filesystem::path& base_dir,
                             const IfsScheme& ifs, bool bezier) {
  const std::filesystem::path path = data_path(file, base_dir);
  PieceBatch batch;
  try {
    batch = read_pieces(path);
  } catch (const InputError& e) {
    file.fail(e.what());
  }
  if (batch.tuple_size != ifs.tuple_size) {
    const int r = ifs.tuple_size;
    file.fail(path.string() + ": shape (" + std::to_string(batch.piece_count()) + ", " +
              std::to_string(batch.tuple_size) + ", " + std::to_string(batch.dim) +
              "): expected pieces of " +
              (bezier ? std::to_string(r) + " control points (a degree-" + std::to_string(r - 1) +
                            " Bezier curve has degree + 1)"
                      : std::to_string(r) +
                            " points (the scheme's tuple size r = " + std::to_string(r) + ")") +
              ", got " + std::to_string(batch.tuple_size));
  }
  return batch;
}

CurveBatch parse_curves(const Field& curves, const std::filesystem::path& base_dir,
                        const MaskScheme& mask, int levels) {
  const std::size_t count = curves.expect_array("a non-empty array of curves", 1);
  Dimension dimension;
  CurveBatch batch;
  std::vector<std::vector<double>> coords(count);
  std::vector<bool> closed(count);
  for (std::size_t c = 0; c < count; ++c) {
    const Field curve = curves[c];
    curve.expect_object({"closed", "points", "points_file"}, "a curve");
    if (const auto flag = curve.optional_member("closed")) closed[c] = flag->boolean();
    coords[c] = read_curve_points(curve, base_dir, dimension);
  }
  batch.dim = dimension.dim;
  for (std::size_t c = 0; c < count; ++c) {
    const std::size_t n = coords[c].size() / static_cast<std::size_t>(batch.dim);
    const Field curve = curves[c];
    check_open_curve(n, closed[c], mask, levels,
                     Field(curve.json(), curve.file(),
                           curve.child_path(curve.has("points") ? "points" : "points_file")),
                     "");
    batch.add_curve(coords[c], closed[c]);
  }
  return batch;
}

PieceBatch parse_pieces(const Field& pieces, const IfsScheme& ifs, bool bezier) {
  const std::size_t count = pieces.expect_array("a non-empty array of pieces", 1);
  const std::size_t r = static_cast<std::size_t>(ifs.tuple_size);
  const std::string expected =
      bezier
          ? std::to_string(r) + " control points (a degree-" + std::to_string(r - 1) +
                " Bezier curve has degree + 1)"
          : std::to_string(r) + " points (the scheme's tuple size r = " + std::to_string(r) + ")";
  Dimension dimension;
  PieceBatch batch;
  batch.tuple_size = ifs.tuple_size;
  for (std::size_t t = 0; t < count; ++t) {
    const Field piece = pieces[t];
    if (!piece.json().is_array()) piece.fail_expected("an array of " + expected);
    if (piece.json().size() != r)
      piece.fail("expected " + expected + ", got " + std::to_string(piece.json().size()));
    for (std::size_t v = 0; v < r; ++v) read_point(piece[v], dimension, batch.coords);
  }
  batch.dim = dimension.dim;
  return batch;
}

// The levels, within the family's limit (F::kMaxLevels).
template <typename F>
int parse_levels(const Field& root, const SpecOptions& options) {
  const int max = F::kMaxLevels;
  const std::string expected = "an integer from 0 to " + std::to_string(max);
  std::optional<int> levels;
  if (const auto field = root.optional_member("levels")) levels = field->integer(0, max);
  if (options.levels) {
    if (*options.levels < 0 || *options.levels > max)
      throw InputError("--levels: expected " + expected + " for " + F::kInputs + ", got " +
                       std::to_string(*options.levels));
    levels = options.levels;
  }
  if (!levels) root.member("levels", expected + " (or give --levels)");
  return *levels;
}

// Exactly one of two fields that give the same input; fails naming both when both are given.
bool one_of(const Field& root, const char* inline_key, const char* file_key) {
  if (root.has(inline_key) && root.has(file_key))
    root.fail(std::string("both \"") + inline_key + "\" and \"" + file_key + "\" given; \"" +
              file_key + "\" replaces \"" + inline_key + "\", give one of them");
  return root.has(file_key);
}

// The family's input: "curves" or "batch", and where each inline curve's points came from.
void parse_input(const Field& root, const std::filesystem::path& base_dir, const std::string& type,
                 int levels, CurveJob& job) {
  for (const char* key : {"pieces", "pieces_file", "piece"})
    if (const auto field = root.optional_member(key))
      field->fail("not used by a curve scheme (\"" + type +
                  "\"); curves go under \"curves\" or \"batch\"");
  if (one_of(root, "curves", "batch")) {
    job.batch = parse_batch(root.member("batch", ""), base_dir, job.scheme, levels);
    return;
  }
  job.batch = parse_curves(
      root.member("curves", "an array of curves (or \"batch\": curves from .npy files)"), base_dir,
      job.scheme, levels);
  const nlohmann::json& curves = root.json().at("curves");
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const std::string field = "curves[" + std::to_string(c) + "]";
    const auto file = curves[c].find("points_file");
    job.curve_fields.push_back(file != curves[c].end()
                                   ? field + ".points_file (" + file->get<std::string>() + ")"
                                   : field + ".points");
  }
}

// "pieces" or "pieces_file", and what a piece is ("piece").
void parse_input(const Field& root, const std::filesystem::path& base_dir, const std::string& type,
                 int, PieceJob& job) {
  for (const char* key : {"curves", "batch"})
    if (const auto field = root.optional_member(key))
      field->fail("not used by a \"" + type +
                  "\" scheme; its tuples of points go under \"pieces\" or \"pieces_file\"");
  if (one_of(root, "pieces", "pieces_file"))
    job.batch = parse_pieces_file(root.member("pieces_file", ""), base_dir, job.scheme, job.bezier);
  else
    job.batch =
        parse_pieces(root.member("pieces", "an array of pieces (or \"pieces_file\": a .npy file)"),
                     job.scheme, job.bezier);
  const auto piece = root.optional_member("piece");
  job.piece = piece ? parse_piece_kind(*piece, job.scheme.tuple_size)
                    : default_piece_kind(job.bezier, job.scheme.tuple_size, job.batch.dim);
}

// The data files a checked spec names.
void record_inputs(const nlohmann::json& root, const std::filesystem::path& base_dir,
                   std::vector<InputFile>& inputs) {
  const auto resolve = [&](const nlohmann::json& name) {
    std::filesystem::path path(name.get<std::string>());
    return path.is_relative() ? base_dir / path : path;
  };
  if (const auto curves = root.find("curves"); curves != root.end()) {
    for (std::size_t c = 0; c < curves->size(); ++c) {
      const nlohmann::json& curve = (*curves)[c];
      if (const auto file = curve.find("points_file"); file != curve.end())
        inputs.push_back({"curves[" + std::to_string(c) + "].points_file", resolve(*file)});
    }
  }
  if (const auto batch = root.find("batch"); batch != root.end())
    for (const char* key : {"points", "offsets", "closed"})
      if (const auto file = batch->find(key); file != batch->end())
        inputs.push_back({std::string("batch.") + key, resolve(*file)});
  if (const auto file = root.find("pieces_file"); file != root.end())
    inputs.push_back({"pieces_file", resolve(*file)});
}

}  // namespace

Job parse_spec_text(std::string_view text, const std::string& label,
                    const std::filesystem::path& base_dir, const SpecOptions& options) {
  nlohmann::json document;
  try {
    document = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::parse_error& e) {
    std::string message = e.what();
    if (const std::size_t close = message.find("] "); close != std::string::npos)
      message = message.substr(close + 2);
    throw InputError(one_line(label + ": malformed JSON: " + message));
  } catch (const nlohmann::json::exception& e) {  // out_of_range: "number overflow parsing 'X'"
    // Named by its field, found by parsing again (the exception knows the byte offset only).
    std::string message = e.what();
    const std::size_t open = message.find('\''), close = message.rfind('\'');
    if (open != std::string::npos && close > open)
      message = message.substr(open + 1, close - open - 1) + " is outside the range of double";
    const std::string path = failing_path(text);
    throw InputError(one_line(label + ": " + (path.empty() ? "" : path + ": ") + message));
  }
  const Field root(document, label);
  root.expect_object({"version", "description", "scheme", "levels", "curves", "batch", "pieces",
                      "pieces_file", "piece"},
                     "a spec");
  if (const auto version = root.optional_member("version")) {
    if (!version->json().is_number_integer() || version->json().get<std::int64_t>() != 1)
      version->fail_expected("1 (the only spec version)");
  }
  if (const auto description = root.optional_member("description")) description->string();

  const Field scheme = root.member("scheme", "an object with a \"type\"");
  if (!scheme.json().is_object()) scheme.fail_expected("an object with a \"type\"");
  const char* const types = "bspline, chaikin, four-point, mask, ifs, bezier";
  const Field type_field = scheme.member("type", std::string("one of ") + types);
  const std::string type = type_field.string();

  Job job;
  job.label = label;
  if (type == "bspline" || type == "chaikin" || type == "four-point" || type == "mask") {
    job.family = CurveJob{parse_mask_scheme(scheme, type, options), {}, {}};
  } else if (type == "ifs" || type == "bezier") {
    PieceJob pieces;
    pieces.bezier = type == "bezier";
    pieces.scheme = pieces.bezier ? parse_bezier_scheme(scheme) : parse_ifs_scheme(scheme, options);
    job.family = std::move(pieces);
  } else {
    type_field.fail("unknown scheme type \"" + one_line(type) + "\"; expected one of " + types);
  }
  std::visit(
      [&](auto& family) {
        job.levels = parse_levels<std::decay_t<decltype(family)>>(root, options);
        parse_input(root, base_dir, type, job.levels, family);
      },
      job.family);
  record_inputs(document, base_dir, job.inputs);
  return job;
}

Job parse_spec_file(const std::filesystem::path& path, const SpecOptions& options) {
  const std::string text = read_text_file(path, "the spec");
  Job job = parse_spec_text(text, path.string(), path.parent_path(), options);
  job.inputs.insert(job.inputs.begin(), InputFile{"the spec", path});
  return job;
}

}  // namespace subdiv::host
