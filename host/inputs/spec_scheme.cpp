#include "inputs/spec_scheme.hpp"

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

constexpr const char* kAffineHint = "; pass --allow-non-affine to refine it anyway";

std::string number_text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

// Runs an engine factory; its InputError gets the file and the field in front.
template <typename Make>
auto engine_call(const Field& where, Make make) {
  try {
    return make();
  } catch (const InputError& e) {
    where.fail(e.what());
  }
}

double denominator_of(const Field& scheme) {
  const auto field = scheme.optional_member("denominator");
  if (!field) return 1.0;
  const double d = field->number();
  if (d == 0) field->fail("expected a nonzero number, got 0");
  return d;
}

}  // namespace

MaskScheme parse_mask_scheme(const Field& scheme, const std::string& type,
                             const SpecOptions& options) {
  MaskScheme mask;
  if (type == "bspline") {
    scheme.expect_object({"type", "degree"}, "a \"bspline\" scheme");
    const int degree = scheme.member("degree", "an integer from 0 to 60").integer(0, 60);
    mask = engine_call(scheme, [&] { return MaskScheme::bspline(degree); });
  } else if (type == "chaikin") {
    scheme.expect_object({"type"}, "a \"chaikin\" scheme");
    mask = MaskScheme::bspline(2);
    mask.name = "chaikin (bspline degree 2)";
  } else if (type == "four-point") {
    scheme.expect_object({"type"}, "a \"four-point\" scheme");
    mask = MaskScheme::four_point();
  } else {  // "mask"
    scheme.expect_object({"type", "mask", "denominator"}, "a \"mask\" scheme");
    const Field coefficients = scheme.member("mask", "an array of numbers");
    const std::string expected =
        "an array of 1 to " + std::to_string(kMaxMaskSize) + " numbers (the mask s_0 .. s_K-1)";
    const std::size_t k = coefficients.expect_array(expected, 1);
    if (k > static_cast<std::size_t>(kMaxMaskSize)) coefficients.fail_expected(expected);
    std::vector<double> numerators;
    for (std::size_t i = 0; i < k; ++i) numerators.push_back(coefficients[i].number());
    const double denominator = denominator_of(scheme);
    mask = engine_call(
        scheme, [&] { return MaskScheme::from_coefficients(numerators, denominator, "mask"); });
    if (!options.allow_non_affine && !mask.is_affine()) {
      double even = 0, odd = 0;
      for (std::size_t i = 0; i < mask.coefficients.size(); ++i)
        (i % 2 == 0 ? even : odd) += mask.coefficients[i];
      coefficients.fail("not affine: the even-indexed coefficients sum to " + number_text(even) +
                        " and the odd-indexed ones to " + number_text(odd) +
                        " (after the denominator); each must sum to 1" + kAffineHint);
    }
  }
  return mask;
}

namespace {

void read_row(const Field& row, std::size_t r, const std::string& what, std::vector<double>& out) {
  const std::string expected = std::to_string(r) + " numbers (" + what + ")";
  if (!row.json().is_array() || row.json().size() != r) {
    if (row.json().is_array())
      row.fail("expected " + expected + ", got " + std::to_string(row.json().size()));
    row.fail_expected(expected);
  }
  for (std::size_t c = 0; c < r; ++c) out.push_back(row[c].number());
}

// The tuple size r from the first row of a matrix: an array of 2..16 numbers.
std::size_t tuple_size_of(const Field& first_row, const std::string& expected) {
  if (!first_row.json().is_array() || first_row.json().size() < 2 || first_row.json().size() > 16)
    first_row.fail_expected(expected);
  return first_row.json().size();
}

// Fails at the first row (rows are r numbers each, already divided) that does not sum to 1.
void refuse_non_affine_rows(const IfsScheme& ifs, const std::vector<Field>& row_fields,
                            const Field& fallback) {
  if (ifs.is_affine()) return;
  const std::size_t r = static_cast<std::size_t>(ifs.tuple_size);
  for (std::size_t q = 0; q < row_fields.size() && (q + 1) * r <= ifs.rows.size(); ++q) {
    double sum = 0, total = 0;
    for (std::size_t i = 0; i < r; ++i) {
      sum += ifs.rows[q * r + i];
      total += std::abs(ifs.rows[q * r + i]);
    }
    if (std::abs(sum - 1.0) > 1e-12 * total)
      row_fields[q].fail("not affine: the row sums to " + number_text(sum) +
                         " (after the denominator) but must sum to 1" + kAffineHint);
  }
  fallback.fail(std::string("not affine: a row does not sum to 1") + kAffineHint);
}

IfsScheme parse_ifs_matrices(const Field& scheme, const SpecOptions& options) {
  scheme.expect_object({"type", "maps", "denominator"}, "an \"ifs\" scheme with \"maps\"");
  const Field maps = scheme.member("maps", "an array of r x r matrices");
  const std::string expected_maps =
      "an array of 1 to " + std::to_string(kMaxMaps) + " matrices (one per map)";
  const std::size_t m = maps.expect_array(expected_maps, 1);
  if (m > static_cast<std::size_t>(kMaxMaps)) maps.fail_expected(expected_maps);
  const Field first = maps[0];
  first.expect_array("a square matrix of 2 to 16 rows (r x r, r = the tuple size)", 1);
  const std::size_t r = tuple_size_of(
      first[0], "a row of 2 to 16 numbers (a square matrix of r rows of r numbers, r = 2..16)");
  std::vector<std::vector<double>> matrices;
  std::vector<Field> row_fields;
  for (std::size_t j = 0; j < m; ++j) {
    const Field matrix = maps[j];
    const std::string rows_expected =
        std::to_string(r) + " rows (a square matrix like " + first.path() + ")";
    if (!matrix.json().is_array()) matrix.fail_expected("an array of " + rows_expected);
    if (matrix.json().size() != r)
      matrix.fail("expected " + rows_expected + ", got " + std::to_string(matrix.json().size()));
    std::vector<double> entries;
    for (std::size_t i = 0; i < r; ++i) {
      read_row(matrix[i], r, "a row of an r x r matrix, r = " + std::to_string(r), entries);
      row_fields.push_back(matrix[i]);
    }
    matrices.push_back(std::move(entries));
  }
  const double denominator = denominator_of(scheme);
  IfsScheme ifs = engine_call(scheme, [&] {
    return IfsScheme::from_matrices(static_cast<int>(r), matrices, denominator, "ifs");
  });
  if (!options.allow_non_affine) refuse_non_affine_rows(ifs, row_fields, maps);
  return ifs;
}

IfsScheme parse_ifs_stacked(const Field& scheme, const SpecOptions& options) {
  scheme.expect_object({"type", "stacked", "denominator"}, "an \"ifs\" scheme with \"stacked\"");
  const Field stacked = scheme.member("stacked", "an object with \"rows\" and \"maps\"");
  stacked.expect_object({"rows", "maps"}, "a stacked scheme");
  const Field rows = stacked.member("rows", "an array of p rows of r numbers");
  const std::size_t p = rows.expect_array("a non-empty array of rows (p rows of r numbers)", 1);
  const std::size_t r =
      tuple_size_of(rows[0], "a row of 2 to 16 numbers (r numbers, r = the tuple size, 2..16)");
  std::vector<double> entries;
  std::vector<Field> row_fields;
  for (std::size_t q = 0; q < p; ++q) {
    read_row(rows[q], r, "a row of r numbers like " + rows[0].path(), entries);
    row_fields.push_back(rows[q]);
  }
  const Field maps = stacked.member("maps", "an array of row-index lists, one per map");
  const std::string expected_maps =
      "an array of 1 to " + std::to_string(kMaxMaps) + " row-index lists (one per map)";
  const std::size_t m = maps.expect_array(expected_maps, 1);
  if (m > static_cast<std::size_t>(kMaxMaps)) maps.fail_expected(expected_maps);
  std::vector<std::vector<int>> indices;
  for (std::size_t j = 0; j < m; ++j) {
    const Field map = maps[j];
    const std::string expected = std::to_string(r) +
                                 " row indices (one per vertex, r = " + std::to_string(r) +
                                 " from " + rows[0].path() + ")";
    if (!map.json().is_array()) map.fail_expected("an array of " + expected);
    if (map.json().size() != r)
      map.fail("expected " + expected + ", got " + std::to_string(map.json().size()));
    std::vector<int> list;
    for (std::size_t v = 0; v < r; ++v) list.push_back(map[v].integer(0, static_cast<int>(p) - 1));
    indices.push_back(std::move(list));
  }
  const double denominator = denominator_of(scheme);
  IfsScheme ifs = engine_call(scheme, [&] {
    return IfsScheme::from_stacked(static_cast<int>(r), entries, indices, denominator,
                                   "ifs stacked");
  });
  if (!options.allow_non_affine) refuse_non_affine_rows(ifs, row_fields, rows);
  return ifs;
}

// A matrix-form scheme as a stacked one: identical rows (bit for bit) are computed once.
IfsScheme stack_distinct_rows(const IfsScheme& ifs, std::string name) {
  const std::size_t r = static_cast<std::size_t>(ifs.tuple_size);
  std::vector<double> rows;
  std::vector<std::vector<int>> maps;
  for (const std::vector<int>& map : ifs.maps) {
    std::vector<int> list;
    for (int q : map) {
      const double* row = &ifs.rows[static_cast<std::size_t>(q) * r];
      std::size_t found = rows.size() / r;
      for (std::size_t s = 0; s < rows.size() / r; ++s)
        if (std::equal(row, row + r, rows.begin() + static_cast<std::ptrdiff_t>(s * r))) {
          found = s;
          break;
        }
      if (found == rows.size() / r) rows.insert(rows.end(), row, row + r);
      list.push_back(static_cast<int>(found));
    }
    maps.push_back(std::move(list));
  }
  return IfsScheme::from_stacked(ifs.tuple_size, std::move(rows), std::move(maps), 1.0,
                                 std::move(name));
}

IfsScheme parse_ifs_preset(const Field& scheme) {
  scheme.expect_object({"type", "preset", "form"}, "an \"ifs\" scheme with \"preset\"");
  const Field preset = scheme.member("preset", "\"sierpinski\" or \"four-thirds\"");
  const std::string name = preset.string();
  bool stacked = name == "four-thirds";  // each preset's natural form
  if (const auto form = scheme.optional_member("form")) {
    const std::string text = form->string();
    if (text != "matrix" && text != "stacked") form->fail_expected("\"matrix\" or \"stacked\"");
    stacked = text == "stacked";
  }
  if (name == "sierpinski") {
    IfsScheme ifs = IfsScheme::sierpinski();
    return stacked ? stack_distinct_rows(ifs, "sierpinski stacked") : ifs;
  }
  if (name == "four-thirds") return IfsScheme::four_thirds(stacked);
  preset.fail_expected("\"sierpinski\" or \"four-thirds\"");
}

}  // namespace

IfsScheme parse_ifs_scheme(const Field& scheme, const SpecOptions& options) {
  std::vector<std::string> given;
  for (const char* key : {"maps", "stacked", "preset"})
    if (scheme.has(key)) given.emplace_back(key);
  if (given.size() != 1)
    scheme.fail(
        "an \"ifs\" scheme needs exactly one of \"maps\", \"stacked\" or \"preset\"" +
        (given.empty() ? std::string(", got none") : ", got " + given[0] + " and " + given[1]));
  if (given[0] == "maps") return parse_ifs_matrices(scheme, options);
  if (given[0] == "stacked") return parse_ifs_stacked(scheme, options);
  return parse_ifs_preset(scheme);
}

IfsScheme parse_bezier_scheme(const Field& scheme) {
  scheme.expect_object({"type", "degree", "split"}, "a \"bezier\" scheme");
  const int degree = scheme.member("degree", "an integer from 1 to 15").integer(1, 15);
  double split = 0.5;
  if (const auto field = scheme.optional_member("split")) {
    split = field->number();
    if (!(split > 0 && split < 1))
      field->fail("expected a number strictly between 0 and 1, got " + number_text(split));
  }
  return engine_call(scheme, [&] { return IfsScheme::bezier(degree, split); });
}

}  // namespace subdiv::host
