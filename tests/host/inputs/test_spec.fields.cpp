// The spec parser, the points file reader, sizes and the size estimate, through the host headers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <span>
#include <string>

#include "inputs/points_file.hpp"
#include "inputs/sizes.hpp"
#include "inputs/spec.hpp"
#include "outputs/npy_writer.hpp"
#include "python_numpy.hpp"
#include "subdiv/error.hpp"
#include "test_spec_shared.hpp"
#include "test_support.hpp"

namespace subdiv::host {
namespace {

using namespace spec_test;
using subdiv::test::temp_dir;
using subdiv::test::write_file;

TEST(Spec, BsplineCurves) {
  const Job job = parse(R"({"version": 1, "scheme": {"type": "bspline", "degree": 3},
    "levels": 5, "curves": [{"closed": false, "points": [[0,0],[1,2],[3,1],[4,4]]},
                            {"closed": true, "points": [[5,5],[6,6]]}, {"points": [[1,1],[2,2],[3,3],[4,4]]}]})");
  EXPECT_TRUE(job.is<CurveJob>());
  EXPECT_EQ(job.levels, 5);
  EXPECT_EQ(job.as<CurveJob>().scheme.coefficients,
            (std::vector<double>{0.125, 0.5, 0.75, 0.5, 0.125}));
  ASSERT_EQ(job.as<CurveJob>().batch.curve_count(), 3u);
  EXPECT_EQ(job.as<CurveJob>().batch.dim, 2);
  EXPECT_EQ(job.as<CurveJob>().batch.offsets, (std::vector<std::size_t>{0, 4, 6, 10}));
  EXPECT_EQ(job.as<CurveJob>().batch.closed,
            (std::vector<std::uint8_t>{0, 1, 0}));  // "closed" defaults false
  EXPECT_EQ(job.as<CurveJob>().batch.coords[2], 1.0);
  EXPECT_EQ(job.as<CurveJob>().batch.coords[3], 2.0);
  EXPECT_EQ(job.as<CurveJob>().batch.coords[8], 5.0);
  EXPECT_EQ(job.max_abs_input(), 6.0);
}

TEST(Spec, MaskSchemes) {
  const Job four =
      parse(curve_spec(R"({"type": "mask", "mask": [-1,0,9,16,9,0,-1], "denominator": 16})",
                       R"("curves": [{"closed": true, "points": [[0],[1]]}])"));
  EXPECT_EQ(four.as<CurveJob>().scheme.coefficients, MaskScheme::four_point().coefficients);
  EXPECT_DOUBLE_EQ(four.growth(), 1.125);
  EXPECT_EQ(four.as<CurveJob>().batch.dim, 1);
  const Job plain = parse(curve_spec(R"({"type": "mask", "mask": [0.5, 1, 0.5]})"));
  EXPECT_EQ(plain.as<CurveJob>().scheme.coefficients,
            MaskScheme::bspline(1).coefficients);  // denominator 1
  EXPECT_EQ(parse(curve_spec(R"({"type": "chaikin"})")).as<CurveJob>().scheme.coefficients,
            (std::vector<double>{0.25, 0.75, 0.75, 0.25}));
  EXPECT_EQ(parse(curve_spec(R"({"type": "four-point"})",
                             R"("curves": [{"points": [[0],[1],[2],[3],[4],[5]]}])"))
                .as<CurveJob>()
                .scheme.coefficients,
            MaskScheme::four_point().coefficients);
}

TEST(Spec, LevelsOverride) {
  SpecOptions options;
  options.levels = 7;
  EXPECT_EQ(parse(curve_spec(R"({"type": "bspline", "degree": 2})"), options).levels, 7);
  // "levels" may be left out when --levels gives it.
  EXPECT_EQ(
      parse(R"({"scheme": {"type": "chaikin"}, "curves": [{"points": [[0],[1],[2]]}]})", options)
          .levels,
      7);
  EXPECT_EQ(error_of(R"({"scheme": {"type": "chaikin"}, "curves": [{"points": [[0],[1],[2]]}]})"),
            "spec.json: levels: missing; expected an integer from 0 to 30 (or give --levels)");
  options.levels = 31;
  EXPECT_EQ(error_of(curve_spec(R"({"type": "chaikin"})"), options),
            "--levels: expected an integer from 0 to 30 for curves, got 31");
}

TEST(Spec, PointsFile) {
  const auto dir = temp_dir();
  write_file(dir / "data" / "poly.csv",
             "# a polygon\nx, y\n0,0\n1 2   # trailing comment\n\n 3,\t1\n+4e0 , 4\n");
  write_file(dir / "spec.json", R"({"scheme": {"type": "bspline", "degree": 3}, "levels": 1,
      "curves": [{"points_file": "data/poly.csv", "closed": true}]})");
  const Job job = parse_spec_file(dir / "spec.json");
  EXPECT_EQ(job.as<CurveJob>().batch.dim, 2);
  EXPECT_EQ(job.as<CurveJob>().batch.coords, (std::vector<double>{0, 0, 1, 2, 3, 1, 4, 4}));
  EXPECT_EQ(job.as<CurveJob>().batch.closed[0], 1);
  EXPECT_EQ(job.label, (dir / "spec.json").string());
}

TEST(Spec, PointsFileErrors) {
  const auto message = [](const std::string& text) {
    try {
      parse_points(text, "p.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message("1,2\n3,nan\n"),
            "p.csv:2: coordinate 2: expected a finite number, got \"nan\"");
  EXPECT_EQ(message("1,2\ninf,4\n"),
            "p.csv:2: coordinate 1: expected a finite number, got \"inf\"");
  EXPECT_EQ(message("1,2\n3,1e999\n"),
            "p.csv:2: coordinate 2: expected a finite number, got \"1e999\"");
  EXPECT_EQ(message("1,2\n3,4,5\n"), "p.csv:2: expected 2 coordinates (as on line 1), got 3");
  EXPECT_EQ(message("x,y\n1,2\nfoo,3\n"), "p.csv:3: coordinate 1: expected a number, got \"foo\"");
  EXPECT_EQ(message("1,,2\n"), "p.csv:1: empty field between commas");
  EXPECT_EQ(message("# nothing\nx y\n"), "p.csv: no points (expected one point per line)");
  EXPECT_EQ(message("1 2 3 4 5\n"), "p.csv:1: expected 1 to 4 coordinates per point, got 5");
  EXPECT_EQ(parse_points("x\n1\n2\n", "p").coords, (std::vector<double>{1, 2}));
  EXPECT_EQ(parse_points("1 2 3 4\n", "p").dim, 4);
}

TEST(Spec, PointsFileErrorsNameTheSpecField) {
  const auto dir = temp_dir();
  write_file(dir / "bad.csv", "0 0\n1 1\n2 nan\n");
  write_file(dir / "spec.json", R"({"scheme": {"type": "chaikin"}, "levels": 1,
      "curves": [{"points": [[0,0],[1,1],[2,2]]}, {"points_file": "bad.csv"}, {"points_file": "none.csv"}]})");
  try {
    parse_spec_file(dir / "spec.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "spec.json").string() +
                                         ": curves[1].points_file: " + (dir / "bad.csv").string() +
                                         ":3: coordinate 2: expected a finite number, got \"nan\"");
  }
  write_file(dir / "bad.csv", "0 0 0\n1 1 1\n");
  try {
    parse_spec_file(dir / "spec.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("curves[1].points_file: " + (dir / "bad.csv").string() +
                                         " has points of 3 coordinates, expected 2"),
              std::string::npos)
        << e.what();
  }
  write_file(dir / "bad.csv", "0 0\n1 1\n");
  try {
    parse_spec_file(dir / "spec.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "spec.json").string() +
                  ": curves[2].points_file: " + (dir / "none.csv").string() +
                  ": cannot read the points file: No such file or directory");
  }
}

TEST(Spec, IfsForms) {
  const Job maps = parse(ifs_spec(R"({"type": "ifs", "denominator": 2, "maps": [
      [[2,0,0],[1,1,0],[1,0,1]], [[1,1,0],[0,2,0],[0,1,1]], [[1,0,1],[0,1,1],[0,0,2]]]})"));
  const IfsScheme sierpinski = IfsScheme::sierpinski();
  EXPECT_TRUE(maps.is<PieceJob>());
  EXPECT_EQ(maps.as<PieceJob>().scheme.tuple_size, 3);
  EXPECT_EQ(maps.as<PieceJob>().scheme.rows, sierpinski.rows);
  EXPECT_EQ(maps.as<PieceJob>().scheme.maps, sierpinski.maps);
  EXPECT_EQ(maps.as<PieceJob>().batch.piece_count(), 1u);
  EXPECT_EQ(maps.as<PieceJob>().batch.coords, (std::vector<double>{0, 0, 1, 0, 0, 1}));

  const Job stacked = parse(ifs_spec(R"({"type": "ifs", "denominator": 3, "stacked": {
      "rows": [[3,0,0],[2,1,0],[2,0,1],[1,2,0],[0,3,0],[0,2,1],[1,0,2],[0,1,2],[0,0,3]],
      "maps": [[0,1,2],[2,3,4],[4,5,6],[6,7,8]]}})"));
  const IfsScheme thirds = IfsScheme::four_thirds(true);
  EXPECT_EQ(stacked.as<PieceJob>().scheme.rows, thirds.rows);
  EXPECT_EQ(stacked.as<PieceJob>().scheme.maps, thirds.maps);
  EXPECT_EQ(stacked.as<PieceJob>().scheme.row_count(), 9);

  const Job preset =
      parse(ifs_spec(R"({"type": "ifs", "preset": "four-thirds", "form": "matrix"})"));
  EXPECT_EQ(preset.as<PieceJob>().scheme.row_count(), 12);
  for (int j = 0; j < 4; ++j)
    EXPECT_EQ(preset.as<PieceJob>().scheme.matrix(j), thirds.matrix(j)) << j;

  // Sierpinski in stacked form: its 9 rows hold 6 distinct points.
  const Job tri = parse(ifs_spec(R"({"type": "ifs", "preset": "sierpinski", "form": "stacked"})"));
  EXPECT_EQ(tri.as<PieceJob>().scheme.row_count(), 6);
  for (int j = 0; j < 3; ++j)
    EXPECT_EQ(tri.as<PieceJob>().scheme.matrix(j), sierpinski.matrix(j)) << j;
  EXPECT_EQ(parse(ifs_spec(R"({"type": "ifs", "preset": "sierpinski"})"))
                .as<PieceJob>()
                .scheme.row_count(),
            9);
}

TEST(Spec, Bezier) {
  const Job cubic =
      parse(ifs_spec(R"({"type": "bezier", "degree": 3})", R"([[[0,0],[1,2],[3,2],[4,0]]])"));
  EXPECT_TRUE(cubic.as<PieceJob>().bezier);
  EXPECT_EQ(cubic.as<PieceJob>().scheme.tuple_size, 4);
  EXPECT_EQ(cubic.as<PieceJob>().scheme.matrix(0),
            (std::vector<double>{1, 0, 0, 0, 0.5, 0.5, 0, 0, 0.25, 0.5, 0.25, 0, 0.125, 0.375,
                                 0.375, 0.125}));
  const Job split =
      parse(ifs_spec(R"({"type": "bezier", "degree": 2, "split": 0.3})", R"([[[0],[1],[2]]])"));
  EXPECT_EQ(split.as<PieceJob>().scheme.matrix(0), IfsScheme::bezier(2, 0.3).matrix(0));
  EXPECT_DOUBLE_EQ(split.as<PieceJob>().scheme.matrix(0)[3], 0.7);  // Left(t)[1][0] = 1 - t
  EXPECT_EQ(error_of(ifs_spec(R"({"type": "bezier", "degree": 3})", R"([[[0,0],[1,2],[3,2]]])")),
            "spec.json: pieces[0]: expected 4 control points (a degree-3 Bezier curve has degree + "
            "1), got 3");
  EXPECT_EQ(error_of(ifs_spec(R"({"type": "bezier", "degree": 3, "split": 1})")),
            "spec.json: scheme.split: expected a number strictly between 0 and 1, got 1");
  EXPECT_EQ(error_of(ifs_spec(R"({"type": "bezier", "degree": 16})")),
            "spec.json: scheme.degree: expected an integer from 1 to 15, got the number 16");
}

struct BadSpec {
  std::string text;
  std::string message;
};

void PrintTo(const BadSpec& bad, std::ostream* out) { *out << bad.text; }

class SpecErrors : public ::testing::TestWithParam<BadSpec> {};

TEST_P(SpecErrors, NameTheFieldAndWhatWasExpected) {
  EXPECT_EQ(error_of(GetParam().text), GetParam().message);
}

const std::string kBsp = R"({"type": "bspline", "degree": 3})";

INSTANTIATE_TEST_SUITE_P(
    Curves, SpecErrors,
    ::testing::Values(
        BadSpec{R"({"scheme": {"type": "chaikin"}, "levels": 2,})",
                "spec.json: malformed JSON: parse error at line 1, column 45: syntax error while "
                "parsing object key - unexpected '}'; expected string literal"},
        BadSpec{"",
                "spec.json: malformed JSON: parse error at line 1, column 1: syntax error "
                "while parsing value - unexpected end of input; expected '[', '{', or a "
                "literal"},
        BadSpec{"[1, 2]", "spec.json: expected a spec (a JSON object), got an array of 2 elements"},
        BadSpec{curve_spec(R"({"type": "nurbs"})"),
                "spec.json: scheme.type: unknown scheme type \"nurbs\"; expected one of bspline, "
                "chaikin, four-point, mask, ifs, bezier"},
        BadSpec{curve_spec(R"({"degree": 3})"),
                "spec.json: scheme.type: missing; expected one of bspline, chaikin, four-point, "
                "mask, ifs, bezier"},
        BadSpec{curve_spec(R"({"type": "bspline"})"),
                "spec.json: scheme.degree: missing; expected an integer from 0 to 60"},
        BadSpec{curve_spec(R"({"type": "bspline", "degree": "3"})"),
                "spec.json: scheme.degree: expected an integer from 0 to 60, got the string \"3\""},
        BadSpec{curve_spec(R"({"type": "bspline", "degre": 3})"),
                "spec.json: scheme.degre: unknown field in a \"bspline\" scheme; allowed: type, "
                "degree"},
        BadSpec{R"({"scheme": {"type": "chaikin"}, "levels": 2, "curve": []})",
                "spec.json: curve: unknown field in a spec; allowed: version, description, "
                "scheme, levels, curves, batch, pieces, pieces_file, piece"},
        BadSpec{
            curve_spec(kBsp, R"("curves": [{"points": [[0,0],[1,1],[2,2],[3,3]], "close": true}])"),
            "spec.json: curves[0].close: unknown field in a curve; allowed: closed, points, "
            "points_file"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"closed": 1, "points": [[0,0]]}])"),
                "spec.json: curves[0].closed: expected true or false, got the number 1"},
        BadSpec{R"({"version": 2, "scheme": {"type": "chaikin"}, "levels": 2, "curves": []})",
                "spec.json: version: expected 1 (the only spec version), got the number 2"},
        BadSpec{R"({"scheme": {"type": "chaikin"}, "levels": -1, "curves": []})",
                "spec.json: levels: expected an integer from 0 to 30, got the number -1"},
        BadSpec{R"({"scheme": {"type": "chaikin"}, "levels": 31, "curves": []})",
                "spec.json: levels: expected an integer from 0 to 30, got the number 31"},
        BadSpec{R"({"scheme": {"type": "chaikin"}, "levels": 2.5, "curves": []})",
                "spec.json: levels: expected an integer from 0 to 30, got the number 2.5"},
        BadSpec{R"({"scheme": {"type": "chaikin"}, "levels": 2})",
                "spec.json: curves: missing; expected an array of curves (or \"batch\": curves "
                "from .npy files)"},
        BadSpec{curve_spec(kBsp, R"("curves": [])"),
                "spec.json: curves: expected a non-empty array of curves, got an empty array"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": []}])"),
                "spec.json: curves[0].points: expected a non-empty array of points, got an empty "
                "array"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"closed": true}])"),
                "spec.json: curves[0]: expected exactly one of \"points\" or \"points_file\", got "
                "neither"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": [[0,0]], "points_file": "a.csv"}])"),
                "spec.json: curves[0]: expected exactly one of \"points\" or \"points_file\", got "
                "both"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": [[0,0],[1,1],[2,2],[3,3]]},
                {"points": [[0,0],[1,1],[2,2],[3,3],[4,4],[5,5],[6,6],[7,7,7]]}])"),
                "spec.json: curves[1].points[7]: expected 2 numbers, got 3 (points have the "
                "dimension of curves[0].points[0])"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": [[0,0,0,0,0]]}])"),
                "spec.json: curves[0].points[0]: expected 1 to 4 numbers (a point's "
                "coordinates), got 5"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": [[]]}])"),
                "spec.json: curves[0].points[0]: expected 1 to 4 numbers (a point's "
                "coordinates), got 0"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": [[0,0],[1,"a"]]}])"),
                "spec.json: curves[0].points[1][1]: expected a number, got the string \"a\""},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": [[0,0],[1,1e999]]}])"),
                "spec.json: curves[0].points[1][1]: 1e999 is outside the range of double"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": [[0,0],[1,2],[3,4]]},
                {"closed": true, "points": [[0,0],[1,2],[3,4]]},
                {"points": [[0,0],[1,1],[2,2],[-1e309,3]]}])"),
                "spec.json: curves[2].points[3][0]: -1e309 is outside the range of double"},
        BadSpec{R"({"scheme": {"type": "mask", "mask": [1, 2, 1], "denominator": 1e309}})",
                "spec.json: scheme.denominator: 1e309 is outside the range of double"},
        BadSpec{"1e309", "spec.json: 1e309 is outside the range of double"},
        BadSpec{curve_spec(kBsp, R"("curves": [{"points": [[0,0],[1,1],[2,2]]}])"),
                "spec.json: curves[0].points: an open curve needs at least 4 points for the "
                "bspline degree 3 mask (support K = 5, so N > K - 2), got 3; add points, close "
                "the curve or use levels 0"},
        BadSpec{curve_spec(R"({"type": "mask", "mask": [1, 2, 1], "denominator": 4})"),
                "spec.json: scheme.mask: not affine: the even-indexed coefficients sum to 0.5 and "
                "the odd-indexed ones to 0.5 (after the denominator); each must sum to 1; pass "
                "--allow-non-affine to refine it anyway"},
        BadSpec{curve_spec(R"({"type": "mask", "mask": []})"),
                "spec.json: scheme.mask: expected an array of 1 to 1024 numbers (the mask s_0 .. "
                "s_K-1), got an empty array"},
        BadSpec{curve_spec(R"({"type": "mask", "mask": [1, 1], "denominator": 0})"),
                "spec.json: scheme.denominator: expected a nonzero number, got 0"},
        BadSpec{
            curve_spec(kBsp, R"("curves": [{"points": [[0,0],[1,1],[2,2],[3,3]]}], "pieces": [])"),
            "spec.json: pieces: not used by a curve scheme (\"bspline\"); curves go under "
            "\"curves\" or \"batch\""}));

const std::string kTri = R"([[[0,0],[1,0],[0,1]]])";

INSTANTIATE_TEST_SUITE_P(
    Ifs, SpecErrors,
    ::testing::Values(
        BadSpec{
            ifs_spec(
                R"({"type": "ifs", "maps": [[[2,0,0],[1,1,0],[1,0,1]], [[1,1,0],[0,2],[0,1,1]]], "denominator": 2})"),
            "spec.json: scheme.maps[1][1]: expected 3 numbers (a row of an r x r matrix, r = "
            "3), got 2"},
        BadSpec{
            ifs_spec(
                R"({"type": "ifs", "maps": [[[2,0,0],[1,1,0],[1,0,1]], [[1,1,0],[0,2,0]]], "denominator": 2})"),
            "spec.json: scheme.maps[1]: expected 3 rows (a square matrix like scheme.maps[0]), "
            "got 2"},
        BadSpec{ifs_spec(R"({"type": "ifs", "maps": []})"),
                "spec.json: scheme.maps: expected an array of 1 to 1024 matrices (one per map), "
                "got an empty array"},
        BadSpec{ifs_spec(R"({"type": "ifs", "maps": [[[1]]]})"),
                "spec.json: scheme.maps[0][0]: expected a row of 2 to 16 numbers (a square matrix "
                "of r rows of r numbers, r = 2..16), got an array of 1 element"},
        BadSpec{ifs_spec(R"({"type": "ifs", "maps": [[[1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]]]})"),
                "spec.json: scheme.maps[0][0]: expected a row of 2 to 16 numbers (a square matrix "
                "of r rows of r numbers, r = 2..16), got an array of 17 elements"},
        BadSpec{
            ifs_spec(
                R"({"type": "ifs", "maps": [[[2,0,0],[1,1,0],[1,0,1]], [[1,1,0],[0,1,0],[0,1,1]]], "denominator": 2})"),
            "spec.json: scheme.maps[1][1]: not affine: the row sums to 0.5 (after the "
            "denominator) but must sum to 1; pass --allow-non-affine to refine it anyway"},
        BadSpec{ifs_spec(R"({"type": "ifs", "stacked": {"rows": [[1,0],[0,1]], "maps": [[0,2]]}})"),
                "spec.json: scheme.stacked.maps[0][1]: expected an integer from 0 to 1, got the "
                "number 2"},
        BadSpec{
            ifs_spec(R"({"type": "ifs", "stacked": {"rows": [[1,0],[0,1]], "maps": [[0,1,1]]}})"),
            "spec.json: scheme.stacked.maps[0]: expected 2 row indices (one per vertex, r = 2 "
            "from scheme.stacked.rows[0]), got 3"},
        BadSpec{
            ifs_spec(R"({"type": "ifs", "stacked": {"rows": [[1,0],[0,1,0]], "maps": [[0,1]]}})"),
            "spec.json: scheme.stacked.rows[1]: expected 2 numbers (a row of r numbers like "
            "scheme.stacked.rows[0]), got 3"},
        BadSpec{ifs_spec(R"({"type": "ifs", "stacked": {"rows": [[1,0]], "maps": []}})"),
                "spec.json: scheme.stacked.maps: expected an array of 1 to 1024 row-index lists "
                "(one per map), got an empty array"},
        BadSpec{ifs_spec(R"({"type": "ifs", "preset": "koch"})"),
                "spec.json: scheme.preset: expected \"sierpinski\" or \"four-thirds\", got the "
                "string \"koch\""},
        BadSpec{ifs_spec(R"({"type": "ifs", "preset": "sierpinski", "maps": []})"),
                "spec.json: scheme: an \"ifs\" scheme needs exactly one of \"maps\", \"stacked\" "
                "or \"preset\", got maps and preset"},
        BadSpec{ifs_spec(R"({"type": "ifs", "preset": "sierpinski", "denominator": 2})"),
                "spec.json: scheme.denominator: unknown field in an \"ifs\" scheme with "
                "\"preset\"; allowed: type, preset, form"},
        BadSpec{ifs_spec(R"({"type": "ifs", "preset": "sierpinski"})",
                         R"([[[0,0],[1,0],[0,1],[1,1]]])"),
                "spec.json: pieces[0]: expected 3 points (the scheme's tuple size r = 3), got 4"},
        BadSpec{ifs_spec(R"({"type": "ifs", "preset": "sierpinski"})",
                         R"([[[0,0],[1,0],[0,1]], [[0,0],[1,0],[0,1,2]]])"),
                "spec.json: pieces[1][2]: expected 2 numbers, got 3 (points have the dimension of "
                "pieces[0][0])"},
        BadSpec{ifs_spec(R"({"type": "ifs", "preset": "sierpinski"})", R"([])"),
                "spec.json: pieces: expected a non-empty array of pieces, got an empty array"},
        BadSpec{
            R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 65, "pieces": [[[0],[1],[2]]]})",
            "spec.json: levels: expected an integer from 0 to 64, got the number 65"},
        BadSpec{R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 1, "curves": []})",
                "spec.json: curves: not used by a \"ifs\" scheme; its tuples of points go under "
                "\"pieces\" or \"pieces_file\""}));

TEST(Spec, NonAffineAllowedWhenAsked) {
  SpecOptions options;
  options.allow_non_affine = true;
  const Job job =
      parse(curve_spec(R"({"type": "mask", "mask": [1, 2, 1], "denominator": 4})"), options);
  EXPECT_FALSE(job.as<CurveJob>().scheme.is_affine());
  EXPECT_EQ(job.as<CurveJob>().scheme.coefficients, (std::vector<double>{0.25, 0.5, 0.25}));
  const Job ifs =
      parse(ifs_spec(R"({"type": "ifs", "maps": [[[1,0,0],[0,1,0],[0,0,2]]]})"), options);
  EXPECT_FALSE(ifs.as<PieceJob>().scheme.is_affine());
}

TEST(Spec, UnreadableFile) {
  const auto dir = temp_dir();
  try {
    parse_spec_file(dir / "missing.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing.json").string() +
                                         ": cannot read the spec: No such file or directory");
  }
  try {
    parse_spec_file(dir);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() + ": cannot read the spec: it is a folder");
  }
}

TEST(Sizes, ParseAndFormat) {
  EXPECT_EQ(parse_size("1048576"), 1048576u);
  EXPECT_EQ(parse_size("512K"), 524288u);
  EXPECT_EQ(parse_size("64M"), 64u << 20);
  EXPECT_EQ(parse_size("2G"), 2ull << 30);
  EXPECT_EQ(parse_size("1.5g"), 3ull << 29);
  EXPECT_EQ(parse_size("3MiB"), 3u << 20);
  EXPECT_EQ(parse_size("1T"), 1ull << 40);
  EXPECT_THROW(parse_size("abc"), InputError);
  EXPECT_THROW(parse_size("0"), InputError);
  EXPECT_THROW(parse_size("-5M"), InputError);
  EXPECT_THROW(parse_size("5X"), InputError);
  EXPECT_EQ(format_bytes(512), "512 B");
  EXPECT_EQ(format_bytes(3u << 20), "3.00 MiB");
  EXPECT_EQ(format_bytes(1536.0 * (1 << 30)), "1.50 TiB");
  EXPECT_GT(default_memory_limit(), 0u);
}

TEST(Estimate, CountsPointsAndRefusesOverTheLimit) {
  const Job curves =
      parse(curve_spec(kBsp, R"("curves": [{"points": [[0,0],[1,1],[2,2],[3,3],[4,4]]},
      {"closed": true, "points": [[0,0],[1,1],[2,2]]}])"));
  // Open, N = 5, K = 5: 5 -> 7 -> 11 -> 19; closed: 3 -> 6 -> 12 -> 24.
  EXPECT_EQ(points_at_level(curves, 0), 8);
  EXPECT_EQ(points_at_level(curves, 1), 13);
  EXPECT_EQ(points_at_level(curves, 3), 43);
  Job pieces = parse(ifs_spec(R"({"type": "ifs", "preset": "sierpinski"})",
                              R"([[[0,0],[1,0],[0,1]], [[0,0],[1,0],[0,1]]])"));
  EXPECT_EQ(points_at_level(pieces, 4), 2 * 3 * 81);
  pieces.levels = 12;  // 2 * 3^12 pieces of 3 points of 2 doubles, plus the f32 working set
  const SizeEstimate size = estimate_size(pieces, Precision::F32, Backend::Vulkan, false);
  const double points = 2.0 * 3 * 531441;
  EXPECT_EQ(size.output_points, points);
  EXPECT_EQ(size.bytes, points * 2 * 8 + (points + points / 3) * 2 * 4);
  EXPECT_NO_THROW(check_size(pieces, Precision::F32, Backend::Vulkan, false, 1ull << 30, "test"));
  try {
    check_size(pieces, Precision::F32, Backend::Vulkan, false, 1u << 20, "--memory-limit 1M");
    FAIL() << "no error";
  } catch (const CapacityError& e) {
    EXPECT_EQ(e.needed_bytes(), static_cast<std::uint64_t>(size.bytes));
    EXPECT_EQ(std::string(e.what()),
              "spec.json: levels: the job needs about 81.1 MiB (level 12 has 3188646 points of 2 "
              "coordinates), over the memory limit of 1.00 MiB (--memory-limit 1M); lower the "
              "levels or raise --memory-limit");
  }
}

}  // namespace
}  // namespace subdiv::host
