// The subdiv program end to end: the real binary, its files, its exit codes and messages.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "python_numpy.hpp"
#include "subdiv/refine.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using subdiv::test::CliResult;
using subdiv::test::names_in;
using subdiv::test::read_file;
using subdiv::test::run_cli;
using subdiv::test::temp_dir;
using subdiv::test::write_file;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A 1-D open or closed curve spec of the given points.
std::string curve_spec(const std::string& scheme, const std::string& points, bool closed,
                       int levels) {
  return R"({"scheme": )" + scheme + R"(, "levels": )" + std::to_string(levels) +
         R"(, "curves": [{"closed": )" + (closed ? "true" : "false") + R"(, "points": )" + points +
         "}]}";
}

const char* const kCubic = R"({"type": "bspline", "degree": 3})";

// The worked examples of docs/conventions.md, a_n = 10n, one level, on both backends.
class WorkedExamples : public ::testing::TestWithParam<std::string> {};

TEST_P(WorkedExamples, OpenCubic) {
  const fs::path dir = temp_dir();
  write_file(dir / "open.json", curve_spec(kCubic, "[[0],[10],[20],[30],[40]]", false, 1));
  const CliResult r =
      run_cli({"refine", "open.json", "-o", "out.csv", "--backend", GetParam()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(read_file(dir / "out.csv"),
            "curve,index,x\n0,0,5\n0,1,10\n0,2,15\n0,3,20\n0,4,25\n0,5,30\n0,6,35\n");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"open.json", "out.csv"}));
}

TEST_P(WorkedExamples, ClosedCubicAndFourPointToStdout) {
  const fs::path dir = temp_dir();
  write_file(dir / "closed.json", curve_spec(kCubic, "[[0],[10],[20],[30]]", true, 1));
  CliResult r = run_cli({"refine", "closed.json", "-o", "-", "--backend", GetParam()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "curve,index,x\n0,0,25\n0,1,15\n0,2,5\n0,3,5\n0,4,10\n0,5,15\n0,6,20\n0,7,25\n");
  write_file(dir / "four.json", curve_spec(R"({"type": "mask", "mask": [-1,0,9,16,9,0,-1],
      "denominator": 16})",
                                           "[[0],[10],[20],[30]]", true, 1));
  r = run_cli({"refine", "four.json", "-o", "-", "--backend", GetParam()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out,
            "curve,index,x\n0,0,27.5\n0,1,30\n0,2,15\n0,3,0\n0,4,2.5\n0,5,10\n0,6,15\n0,7,20\n");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"closed.json", "four.json"}));
}

TEST_P(WorkedExamples, SierpinskiPiecesInOrder) {
  const fs::path dir = temp_dir();
  write_file(dir / "tri.json", R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 1,
      "pieces": [[[0,0],[1,0],[0,1]], [[0,0],[0,2],[2,0]]]})");
  const CliResult r = run_cli({"refine", "tri.json", "-o", "-", "--backend", GetParam()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 1u + 2 * 3 * 3);
  EXPECT_EQ(lines[0], "root,piece,vertex,x,y");
  // Piece j = M_j T: M_0 keeps vertex 0 and halves the edges from it.
  EXPECT_EQ(lines[1], "0,0,0,0,0");
  EXPECT_EQ(lines[2], "0,0,1,0.5,0");
  EXPECT_EQ(lines[3], "0,0,2,0,0.5");
  EXPECT_EQ(lines[4], "0,1,0,0.5,0");
  EXPECT_EQ(lines[5], "0,1,1,1,0");
  EXPECT_EQ(lines[6], "0,1,2,0.5,0.5");
  EXPECT_EQ(lines[9], "0,2,2,0,1");
  EXPECT_EQ(lines[10], "1,0,0,0,0");  // piece counts within its root
  EXPECT_EQ(lines[11], "1,0,1,0,1");
  EXPECT_EQ(lines[18], "1,2,2,2,0");
}

TEST_P(WorkedExamples, CubicBezierHalves) {
  const fs::path dir = temp_dir();
  write_file(dir / "bez.json", R"({"scheme": {"type": "bezier", "degree": 3}, "levels": 1,
      "pieces": [[[0,0],[1,2],[3,2],[4,0]]]})");
  const CliResult r = run_cli({"refine", "bez.json", "-o", "-", "--backend", GetParam()}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out,
            "root,piece,vertex,x,y\n0,0,0,0,0\n0,0,1,0.5,1\n0,0,2,1.25,1.5\n0,0,3,2,1.5\n"
            "0,1,0,2,1.5\n0,1,1,2.75,1.5\n0,1,2,3.5,1\n0,1,3,4,0\n");
}

INSTANTIATE_TEST_SUITE_P(Backends, WorkedExamples, ::testing::Values("cpu", "vulkan"));

TEST(Refine, NumbersRoundTripInTheirPrecision) {
  const fs::path dir = temp_dir();
  write_file(dir / "tenth.json", curve_spec(kCubic, "[[0.1],[0.1],[0.1],[0.1]]", true, 0));
  CliResult r = run_cli({"refine", "tenth.json", "-o", "-", "--backend", "vulkan"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines_of(r.out).at(1), "0,0,0.100000001");  // float(0.1), 9 digits
  r = run_cli({"refine", "tenth.json", "-o", "-", "--precision", "f64"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines_of(r.out).at(1), "0,0,0.10000000000000001");  // 17 digits
  r = run_cli({"refine", "tenth.json", "-o", "-", "--backend", "cpu"}, dir);
  EXPECT_EQ(lines_of(r.out).at(1), "0,0,0.10000000000000001");  // the CPU computes in double
}

TEST(Refine, LevelsOverrideAndAllLevels) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", curve_spec(kCubic, "[[0],[10],[20],[30],[40]]", false, 9));
  CliResult r = run_cli({"refine", "s.json", "-o", "-", "--levels", "2", "--backend", "cpu"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 5 -> 7 -> 11 points; linear data stays linear: level 2 output i is 7.5 + 2.5 i.
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 12u);
  EXPECT_EQ(lines[1], "0,0,7.5");
  EXPECT_EQ(lines[11], "0,10,32.5");
  r = run_cli({"refine", "s.json", "-o", "all.csv", "--levels", "1", "--all-levels"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "all.csv"),
            "level,curve,index,x\n0,0,0,0\n0,0,1,10\n0,0,2,20\n0,0,3,30\n0,0,4,40\n"
            "1,0,0,5\n1,0,1,10\n1,0,2,15\n1,0,3,20\n1,0,4,25\n1,0,5,30\n1,0,6,35\n");
}

TEST(Refine, ObjWeldsVerticesAndSvgDraws) {
  const fs::path dir = temp_dir();
  write_file(dir / "tri.json", R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 2,
      "pieces": [[[0,0],[1,0],[0.5,0.75]]]})");
  CliResult r = run_cli({"refine", "tri.json", "-o", "tri.obj"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int v = 0, f = 0;
  for (const std::string& line : lines_of(read_file(dir / "tri.obj"))) {
    v += line.rfind("v ", 0) == 0;
    f += line.rfind("f ", 0) == 0;
  }
  EXPECT_EQ(v, 15);  // 9 triangles of level 2 share corners: 15 distinct points
  EXPECT_EQ(f, 9);
  EXPECT_NE(read_file(dir / "tri.obj").find("\nv 0.5 0.75 0\n"), std::string::npos);
  r = run_cli({"refine", "tri.json", "-o", "tri.svg"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = read_file(dir / "tri.svg");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(svg.find("M0.375,-0.5625L0.625,-0.5625L0.5,-0.75Z"), std::string::npos);  // M_2 M_2 T
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  // --format wins over the extension.
  r = run_cli({"refine", "tri.json", "-o", "tri.txt", "--format", "csv"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines_of(read_file(dir / "tri.txt")).size(), 1u + 9 * 3);
}

TEST(Refine, BezierObjIsPolylines) {
  const fs::path dir = temp_dir();
  write_file(dir / "b.json", R"({"scheme": {"type": "bezier", "degree": 2}, "levels": 1,
      "pieces": [[[0,0,0],[1,2,3],[2,0,0]]]})");
  const CliResult r = run_cli({"refine", "b.json", "-o", "b.obj", "--backend", "cpu"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string obj = read_file(dir / "b.obj");
  // Halves (0,0,0) (0.5,1,1.5) (1,1,1.5) and (1,1,1.5) (1.5,1,1.5) (2,0,0): 5 welded vertices.
  EXPECT_NE(obj.find("v 1 1 1.5\n"), std::string::npos);
  EXPECT_NE(obj.find("\nl 1 2 3\nl 3 4 5\n"), std::string::npos) << obj;
}

TEST(Check, WithinTolerance) {
  const fs::path dir = temp_dir();
  write_file(dir / "c.json", R"({"scheme": {"type": "mask", "mask": [-1,0,9,16,9,0,-1],
      "denominator": 16}, "levels": 4, "curves": [{"closed": true, "points": [[0.1,0.7],[1.3,0.2],
      [2.9,1.1],[1.7,2.3],[0.3,1.9]]}]})");
  CliResult r = run_cli({"check", "c.json"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 4u + 5 + 1) << r.out;
  EXPECT_NE(lines[1].find("llvmpipe"), std::string::npos) << r.out;
  EXPECT_EQ(lines[4].substr(0, 6), "0     ");
  EXPECT_NE(lines[8].find("80"), std::string::npos);  // level 4 of 5 closed points: 80
  EXPECT_NE(lines[8].find(" ok"), std::string::npos);
  EXPECT_EQ(lines.back(), "all 5 levels within tolerance");
  r = run_cli({"check", "c.json", "--precision", "f64", "--levels", "2"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(lines_of(r.out).back(), "all 3 levels within tolerance");
}

TEST(Devices, ListsLavapipe) {
  const CliResult r = run_cli({"devices"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("llvmpipe"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("float64:                  yes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("int64:                    yes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("max storage buffer range: 128.0 MiB (134217728 bytes)"), std::string::npos)
      << r.out;
  // lavapipe: 2^27 texels of 16 bytes (Mesa 22.3), which the kernels read on CPU devices.
  EXPECT_NE(
      r.out.find("texel input:              yes, up to 2.00 GiB (2147483648 bytes) a binding"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("default: device "), std::string::npos);
}

TEST(Devices, NoVulkanIsAClearDeviceError) {
  const fs::path dir = temp_dir();
  const std::vector<std::string> env{"VK_ICD_FILENAMES=" + (dir / "none.json").string(),
                                     "VK_DRIVER_FILES=" + (dir / "none.json").string()};
  CliResult r = run_cli({"devices"}, dir, env);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err.rfind("subdiv: error: no Vulkan devices found", 0), 0u) << r.err;
  EXPECT_EQ(lines_of(r.err).size(), 1u);
  write_file(dir / "s.json", curve_spec(kCubic, "[[0],[10],[20],[30]]", true, 1));
  r = run_cli({"refine", "s.json", "-o", "out.csv"}, dir, env);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("(--backend cpu runs without Vulkan)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.csv"));
  r = run_cli({"refine", "s.json", "-o", "out.csv", "--backend", "cpu"}, dir, env);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines_of(read_file(dir / "out.csv")).size(), 9u);
}

TEST(Demo, WritesEveryExample) {
  const fs::path dir = temp_dir();
  const CliResult r = run_cli({"demo"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("device: llvmpipe"), std::string::npos) << r.out;
  int specs = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(SUBDIV_SOURCE_DIR) / "examples")) {
    if (entry.path().extension() != ".json") continue;
    ++specs;
    const std::string stem = entry.path().stem();
    for (const char* ext : {".csv", ".svg"}) {
      const fs::path file = dir / "out" / (stem + ext);
      EXPECT_TRUE(fs::exists(file)) << file;
      EXPECT_GT(fs::file_size(file), 100u) << file;
      EXPECT_NE(r.out.find("wrote " + ("out" / fs::path(stem + ext)).string() + "\n"),
                std::string::npos)
          << r.out;
    }
  }
  EXPECT_GE(specs, 14);
  EXPECT_EQ(names_in(dir / "out").size(), 2u * specs);
  const std::string tri = read_file(dir / "out" / "sierpinski.csv");
  EXPECT_EQ(lines_of(tri).size(), 1u + 729 * 3);  // 3^6 triangles
  EXPECT_NE(r.out.find(std::to_string(specs) + " examples refined on llvmpipe"), std::string::npos);
}

TEST(Demo, CpuBackend) {
  const fs::path dir = temp_dir();
  const CliResult r = run_cli({"demo", "--backend", "cpu", "--out", "pictures"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("device: the CPU reference"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "pictures" / "bspline-degree3.svg"));
  // The worked example is the second curve of bspline-degree3.json: level 5 is linear again.
  // Output i sits at t = (i + 3 (2^5 - 1) + 2) / 2^5 on the curve 10 (t - 2): 9.6875 for i = 0.
  const std::string csv = read_file(dir / "pictures" / "bspline-degree3.csv");
  EXPECT_NE(csv.find("\n1,0,9.6875,-2\n"), std::string::npos);
  EXPECT_NE(csv.find("\n1,66,30.3125,-2\n"), std::string::npos);  // 5 -> 7 -> 11 -> 19 -> 35 -> 67
  EXPECT_EQ(csv.find("\n1,67,"), std::string::npos);
}

TEST(Usage, VersionAndHelp) {
  CliResult r = run_cli({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out.rfind(std::string("subdiv ") + subdiv::version() + " (commit ", 0), 0u);
  // (test_cli_help.cpp: the commit, the help command and typos.)
  r = run_cli({"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* word : {"refine", "check", "devices", "demo", "Exit codes"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
  r = run_cli({"refine", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* word : {"--levels", "--backend", "--precision", "--format", "--memory-limit",
                           "--allow-non-affine", "--device"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
}

TEST(Usage, ParseErrorsExitTwoOnOneLine) {
  const std::vector<std::vector<std::string>> cases{
      {},
      {"refine"},
      {"refine", "s.json"},
      {"frobnicate"},
      {"refine", "s.json", "-o", "o.csv", "--backend", "opencl"},
      {"refine", "s.json", "-o", "o.csv", "--precision", "f16"},
      {"refine", "s.json", "-o", "o.csv", "--levels", "two"},
      {"refine", "s.json", "-o", "o.csv", "--bogus"},
      {"check", "s.json", "--backend", "cpu"}};
  for (const auto& args : cases) {
    const CliResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << testing::PrintToString(args);
    EXPECT_EQ(r.err.rfind("subdiv: error: ", 0), 0u) << r.err;
    EXPECT_EQ(lines_of(r.err).size(), 1u) << r.err;
  }
}

// A bad input: exit 2, one line naming what is wrong, and no output (nor temporary) file.
struct BadRun {
  std::string spec;                  // written to spec.json ("" writes nothing)
  std::vector<std::string> extra;    // more arguments
  std::string message;               // expected after "subdiv: error: "
  std::vector<std::string> files{};  // more files: name, text, name, text...
  int code = 2;
};

void PrintTo(const BadRun& bad, std::ostream* out) { *out << bad.message; }

class BadInput : public ::testing::TestWithParam<BadRun> {};

TEST_P(BadInput, ExitsWithOneLineAndNoOutput) {
  const BadRun& bad = GetParam();
  const fs::path dir = temp_dir();
  if (!bad.spec.empty()) write_file(dir / "spec.json", bad.spec);
  for (std::size_t i = 0; i + 1 < bad.files.size(); i += 2)
    write_file(dir / bad.files[i], bad.files[i + 1]);
  const std::vector<std::string> before = names_in(dir);
  std::vector<std::string> args{"refine", "spec.json", "-o", "out.csv", "--backend", "cpu"};
  args.insert(args.end(), bad.extra.begin(), bad.extra.end());
  const CliResult r = run_cli(args, dir);
  EXPECT_EQ(r.exit_code, bad.code) << r.err;
  EXPECT_EQ(r.err, "subdiv: error: " + bad.message + "\n");
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(names_in(dir), before);  // no out.csv, no .out.csv.tmp-*
}

const std::string kTri = R"([[[0,0],[1,0],[0,1]]])";
std::string ifs(const std::string& scheme, int levels = 2, const std::string& pieces = kTri) {
  return R"({"scheme": )" + scheme + R"(, "levels": )" + std::to_string(levels) +
         R"(, "pieces": )" + pieces + "}";
}

INSTANTIATE_TEST_SUITE_P(
    Curves, BadInput,
    ::testing::Values(
        BadRun{"", {}, "spec.json: cannot read the spec: No such file or directory"},
        BadRun{"{\"scheme\": {\"type\": \"chaikin\"},\n \"levels\": 2\n \"curves\": []}",
               {},
               "spec.json: malformed JSON: parse error at line 3, column 9: syntax error while "
               "parsing object - unexpected string literal; expected '}'"},
        BadRun{curve_spec(R"({"type": "spline"})", "[[0],[1]]", true, 1),
               {},
               "spec.json: scheme.type: unknown scheme type \"spline\"; expected one of bspline, "
               "chaikin, four-point, mask, ifs, bezier"},
        BadRun{R"({"scheme": {"type": "chaikin"}, "levels": "2", "curves": []})",
               {},
               "spec.json: levels: expected an integer from 0 to 30, got the string \"2\""},
        BadRun{R"({"scheme": {"type": "chaikin"}, "levels": 2, "curvs": []})",
               {},
               "spec.json: curvs: unknown field in a spec; allowed: version, description, scheme, "
               "levels, curves, batch, pieces, pieces_file, piece"},
        BadRun{curve_spec(kCubic, "[[0,0],[1,1],[2,2],[3]]", true, 1),
               {},
               "spec.json: curves[0].points[3]: expected 2 numbers, got 1 (points have the "
               "dimension of curves[0].points[0])"},
        BadRun{curve_spec(kCubic, "[]", true, 1),
               {},
               "spec.json: curves[0].points: expected a non-empty array of points, got an empty "
               "array"},
        BadRun{curve_spec(kCubic, "[[1,2,3,4,5]]", true, 1),
               {},
               "spec.json: curves[0].points[0]: expected 1 to 4 numbers (a point's coordinates), "
               "got 5"},
        BadRun{
            R"({"scheme": {"type": "chaikin"}, "levels": 1, "curves": [{"points_file": "p.csv"}]})",
            {},
            "spec.json: curves[0].points_file: p.csv:3: coordinate 2: expected a finite "
            "number, got \"inf\"",
            {"p.csv", "x y\n0 0\n1 inf\n"}},
        BadRun{curve_spec(kCubic, "[[0],[1],[2]]", true, -1),
               {},
               "spec.json: levels: expected an integer from 0 to 30, got the number -1"},
        BadRun{curve_spec(kCubic, "[[0],[1],[2]]", true, 1),
               {"--levels", "40"},
               "--levels: expected an integer from 0 to 30 for curves, got 40"},
        BadRun{curve_spec(kCubic, "[[0],[1],[2]]", false, 1),
               {},
               "spec.json: curves[0].points: an open curve needs at least 4 points for the "
               "bspline degree 3 mask (support K = 5, so N > K - 2), got 3; add points, close "
               "the curve or use levels 0"},
        BadRun{curve_spec(R"({"type": "mask", "mask": [1, 1, 1]})", "[[0],[1],[2]]", true, 1),
               {},
               "spec.json: scheme.mask: not affine: the even-indexed coefficients sum to 2 and "
               "the odd-indexed ones to 1 (after the denominator); each must sum to 1; pass "
               "--allow-non-affine to refine it anyway"},
        // Formats written whole (SVG, OBJ, --all-levels) are checked against the limit up
        // front; the others stream (see Streaming below).
        BadRun{curve_spec(kCubic, "[[0],[1],[2]]", true, 30),
               {"--memory-limit", "1G", "--format", "svg"},
               "spec.json: levels: the job needs about 60.0 GiB (level 30 has 3221225472 points "
               "of 1 coordinates), over the memory limit of 1.00 GiB (--memory-limit 1G); lower "
               "the levels or raise --memory-limit",
               {},
               2},
        BadRun{curve_spec(kCubic, "[[0],[1],[2]]", true, 1),
               {"--memory-limit", "lots"},
               "--memory-limit: expected a size such as 1048576, 512K, 64M or 2G (powers of "
               "1024), got 'lots'"},
        BadRun{curve_spec(kCubic, "[[0],[1],[2]]", true, 1),
               {"--format", "png"},
               "--format: png not in {csv,svg,obj,npy,ply,raw} (see subdiv --help)"},
        BadRun{curve_spec(kCubic, "[[0],[1],[2]]", true, 1),
               {"--all-levels", "--format", "svg"},
               "--all-levels: only CSV output holds every level, not svg"}));

INSTANTIATE_TEST_SUITE_P(
    Ifs, BadInput,
    ::testing::Values(
        BadRun{ifs(R"({"type": "ifs", "maps": [[[1,0],[0,1]], [[1,0],[0,1,0]]]})"),
               {},
               "spec.json: scheme.maps[1][1]: expected 2 numbers (a row of an r x r matrix, r = "
               "2), got 3"},
        BadRun{ifs(R"({"type": "ifs", "maps": [[[1,0,0],[0,1,0],[0,0,1]], [[1,0],[0,1]]]})"),
               {},
               "spec.json: scheme.maps[1]: expected 3 rows (a square matrix like scheme.maps[0]), "
               "got 2"},
        BadRun{
            ifs(R"({"type": "ifs", "stacked": {"rows": [[1,0,0],[0,1,0],[0,0,1]], "maps": [[0,1,3]]}})"),
            {},
            "spec.json: scheme.stacked.maps[0][2]: expected an integer from 0 to 2, got "
            "the number 3"},
        BadRun{ifs(R"({"type": "ifs", "maps": [[[1]]]})"),
               {},
               "spec.json: scheme.maps[0][0]: expected a row of 2 to 16 numbers (a square matrix "
               "of r rows of r numbers, r = 2..16), got an array of 1 element"},
        BadRun{ifs(R"({"type": "ifs", "maps": []})"),
               {},
               "spec.json: scheme.maps: expected an array of 1 to 1024 matrices (one per map), "
               "got an empty array"},
        BadRun{ifs(R"({"type": "ifs", "preset": "sierpinski"})", 2, "[[[0,0],[1,0],[1e400,1]]]"),
               {},
               "spec.json: pieces[0][2][0]: 1e400 is outside the range of double"},
        BadRun{ifs(R"({"type": "ifs", "preset": "sierpinski"})", 2, "[[[0,0],[1,0]]]"),
               {},
               "spec.json: pieces[0]: expected 3 points (the scheme's tuple size r = 3), got 2"},
        BadRun{ifs(R"({"type": "bezier", "degree": 3})", 2, kTri),
               {},
               "spec.json: pieces[0]: expected 4 control points (a degree-3 Bezier curve has "
               "degree + 1), got 3"},
        BadRun{ifs(R"({"type": "ifs", "maps": [[[1,0,0],[1,1,0],[0,0,1]]]})"),
               {},
               "spec.json: scheme.maps[0][1]: not affine: the row sums to 2 (after the "
               "denominator) but must sum to 1; pass --allow-non-affine to refine it anyway"},
        BadRun{ifs(R"({"type": "ifs", "preset": "sierpinski"})", 20),
               {"--memory-limit", "1G", "--format", "obj"},
               "spec.json: levels: the job needs about 363.7 GiB (level 20 has 10460353203 points "
               "of 2 coordinates), over the memory limit of 1.00 GiB (--memory-limit 1G); lower "
               "the levels or raise --memory-limit"},
        BadRun{ifs(R"({"type": "ifs", "preset": "sierpinski"})", 8),
               {"--memory-limit", "64K", "--all-levels"},
               "spec.json: levels: the job needs about 871.4 KiB (level 8 has 19683 points of 2 "
               "coordinates), over the memory limit of 64.0 KiB (--memory-limit 64K); lower the "
               "levels or raise --memory-limit"},
        // A streamed job that cannot fit even in the smallest chunks fails up front, naming
        // the levels and the most that fit (test_cli_messages.cpp: more of these).
        BadRun{ifs(R"({"type": "ifs", "preset": "sierpinski"})", 8),
               {"--memory-limit", "4K"},
               "spec.json: levels: 8 levels do not fit in 4.0 KiB even in the smallest chunks "
               "(the split level needs 307.6 KiB with the input); at most 2 do"}));

TEST(BadInput, NonAffineAcceptedWhenAllowed) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json",
             curve_spec(R"({"type": "mask", "mask": [1, 1, 1]})", "[[1],[2]]", true, 1));
  const CliResult r =
      run_cli({"refine", "s.json", "-o", "-", "--allow-non-affine", "--backend", "cpu"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // b_m = sum_n s_{m-2n} a_n on a periodic (1, 2): b_0 = s0 a0 + s2 a_-1 = 3, b_1 = s1 a0 = 1.
  EXPECT_EQ(r.out, "curve,index,x\n0,0,3\n0,1,1\n0,2,3\n0,3,2\n");
}

TEST(BadInput, FailedRunKeepsTheOldOutputAndBadPathsFail) {
  const fs::path dir = temp_dir();
  write_file(dir / "out.csv", "old\n");
  write_file(dir / "bad.json", R"({"scheme": {"type": "chaikin"}})");
  CliResult r = run_cli({"refine", "bad.json", "-o", "out.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(read_file(dir / "out.csv"), "old\n");
  write_file(dir / "s.json", curve_spec(kCubic, "[[0],[10],[20],[30]]", true, 1));
  r = run_cli({"refine", "s.json", "-o", "no/such/folder/out.csv", "--backend", "cpu"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: -o no/such/folder/out.csv: cannot create a file in "
            "no/such/folder: No such file or directory\n");
  r = run_cli({"refine", "s.json", "-o", "out.png", "--backend", "cpu"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: -o out.png: cannot tell the format from the extension '.png'; "
            "use .csv, .svg, .obj, .npy, .ply or .raw, or give --format\n");
  r = run_cli({"refine", "s.json", "-o", "out.csv", "--device", "no-such-gpu"}, dir);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no-such-gpu"), std::string::npos) << r.err;
  EXPECT_EQ(read_file(dir / "out.csv"), "old\n");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"bad.json", "out.csv", "s.json"}));
}

// Starts the CLI without waiting for it; returns its pid. `env`: NAME=VALUE settings added.
pid_t spawn_cli(const std::vector<std::string>& args, const fs::path& cwd,
                std::vector<std::string> env = {}) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    for (std::string& setting : env) ::putenv(setting.data());
    std::vector<std::string> copy = args;
    std::string program = SUBDIV_CLI;
    std::vector<char*> argv{program.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// A signal while a long job runs removes the temporary output and exits 128 + the signal. The
// named temporary file (the fallback where O_TMPFILE is missing) is forced, to be seen.
class Interrupted : public ::testing::TestWithParam<int> {};

TEST_P(Interrupted, LeavesNoFile) {
  const fs::path dir = temp_dir();
  // 4 * 2^20 points: seconds of work, far longer than the wait for the temporary file.
  write_file(dir / "long.json", curve_spec(kCubic, "[[0,0],[1,0],[1,1],[0,1]]", true, 20));
  const pid_t pid = spawn_cli({"refine", "long.json", "-o", "out.csv", "--backend", "cpu"}, dir,
                              {"SUBDIV_NAMED_TEMP=1"});
  ASSERT_GT(pid, 0);
  bool started = false;
  for (int i = 0; i < 2000 && !started; ++i) {
    for (const std::string& name : names_in(dir))
      started = started || name.rfind(".out.csv.tmp-", 0) == 0;
    if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, GetParam());
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(started) << "the temporary output never appeared";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + GetParam());
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"long.json"}));
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupted, ::testing::Values(SIGTERM, SIGINT));

// --- Big-data outputs: .npy, .ply, .raw -------------------------------------------------------

// Two 2-D curves (one closed) refined three levels, and a two-root Sierpinski job.
const char* const kTwoCurves = R"({"scheme": {"type": "bspline", "degree": 3}, "levels": 3,
    "curves": [{"points": [[0,0],[1,2.5],[3,1],[4,4.25],[6,0.1]]},
               {"closed": true, "points": [[0.3,0],[1,1.7],[0,1]]}]})";
const char* const kTwoTriangles = R"({"scheme": {"type": "ifs", "preset": "sierpinski"},
    "levels": 3, "pieces": [[[0,0],[1,0],[0,1]], [[0.1,0.2],[0.3,2],[2,0.7]]]})";

// A backend and precision, and the dtype their binary outputs hold.
struct Precise {
  const char* backend;
  const char* precision;
  const char* descr;
};

class BinaryOutputs : public ::testing::TestWithParam<Precise> {
 protected:
  CliResult refine(const fs::path& dir, const std::string& spec, const std::string& out,
                   std::vector<std::string> more = {}) {
    std::vector<std::string> args{"refine",      spec,
                                  "-o",          out,
                                  "--backend",   GetParam().backend,
                                  "--precision", GetParam().precision};
    args.insert(args.end(), more.begin(), more.end());
    return run_cli(args, dir);
  }
};

// NumPy reads the .npy outputs back; they hold exactly the CSV output's numbers (which
// round-trip: %.9g for float32, %.17g for float64), in the job's precision.
TEST_P(BinaryOutputs, NpyReadByNumPyEqualsTheCsv) {
  const fs::path dir = temp_dir();
  write_file(dir / "curves.json", kTwoCurves);
  write_file(dir / "tri.json", kTwoTriangles);
  for (const auto& [spec, out] : {std::pair{"curves.json", "curves"}, {"tri.json", "tri"}}) {
    CliResult r = refine(dir, spec, std::string(out) + ".csv");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = refine(dir, spec, std::string(out) + ".npy");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
  }
  EXPECT_EQ(names_in(dir),
            (std::vector<std::string>{"curves.csv", "curves.json", "curves.npy",
                                      "curves.offsets.npy", "tri.csv", "tri.json", "tri.npy"}));
  const subdiv::test::PythonOutput run = subdiv::test::python_in(dir, R"(
import numpy as np
p = np.load('curves.npy', allow_pickle=False)
o = np.load('curves.offsets.npy', allow_pickle=False)
csv = np.loadtxt('curves.csv', delimiter=',', skiprows=1, dtype=np.float64, ndmin=2)
print('curves', p.dtype.str, p.shape, o.dtype.str, o.shape, p.flags.c_contiguous)
curve = csv[:, 0].astype(np.int64)
print('offsets', list(o) == [0] + [int(np.sum(curve <= c)) for c in range(curve.max() + 1)])
print('index', bool(np.all(csv[:, 1] == np.concatenate([np.arange(o[c + 1] - o[c]) for c in range(len(o) - 1)]))))
print('points', bool(np.array_equal(p, csv[:, 2:].astype(p.dtype))))
t = np.load('tri.npy', allow_pickle=False)
csv = np.loadtxt('tri.csv', delimiter=',', skiprows=1, dtype=np.float64, ndmin=2)
print('pieces', t.dtype.str, t.shape)
print('order', bool(np.array_equal(t.reshape(-1, 2), csv[:, 3:].astype(t.dtype))))
)");
  ASSERT_EQ(run.status, 0) << run.output;
  const std::string d = GetParam().descr;
  // Levels 3: the open curve 5 -> 7 -> 11 -> 19 points, the closed one 3 -> 24.
  EXPECT_EQ(run.output, "curves " + d + " (43, 2) <i8 (3,) True\noffsets True\nindex True\n" +
                            "points True\npieces " + d + " (54, 3, 2)\norder True\n");
}

// PLY: the header for the job, then the vertices in order (x, y, z = 0), equal to the CSV's.
TEST_P(BinaryOutputs, PlyHoldsTheCsvPoints) {
  const fs::path dir = temp_dir();
  write_file(dir / "curves.json", kTwoCurves);
  CliResult r = refine(dir, "curves.json", "out.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = refine(dir, "curves.json", "out.ply");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string ply = read_file(dir / "out.ply");
  const bool f64 = std::string(GetParam().descr) == "<f8";
  const std::string scalar = f64 ? "double" : "float";
  // 18 edges along the open curve, 24 around the closed one.
  const std::string header =
      "ply\nformat binary_little_endian 1.0\n"
      "comment subdiv curves: 2 curves, dim 2\nelement vertex 43\n"
      "property " +
      scalar + " x\nproperty " + scalar + " y\nproperty " + scalar +
      " z\nelement face 42\nproperty list uchar int vertex_indices\nend_header\n";
  ASSERT_EQ(ply.substr(0, header.size()), header);
  const std::size_t size = f64 ? 8 : 4;
  ASSERT_EQ(ply.size(), header.size() + 43 * 3 * size + 42 * (1 + 2 * 4));  // segments: 2-faces
  const std::vector<std::string> rows = lines_of(read_file(dir / "out.csv"));
  ASSERT_EQ(rows.size(), 44u);
  for (std::size_t i = 0; i < 43; ++i) {
    std::istringstream row(rows[i + 1]);
    std::string curve, index, x, y;
    std::getline(row, curve, ',');
    std::getline(row, index, ',');
    std::getline(row, x, ',');
    std::getline(row, y, ',');
    const double expected[3] = {std::stod(x), std::stod(y), 0.0};
    for (std::size_t c = 0; c < 3; ++c) {
      const char* at = ply.data() + header.size() + (i * 3 + c) * size;
      double value;
      if (f64) {
        std::memcpy(&value, at, 8);
      } else {
        float f;
        std::memcpy(&f, at, 4);
        value = f;
      }
      EXPECT_EQ(value, f64 ? expected[c] : static_cast<float>(expected[c])) << i << "," << c;
    }
  }
  // The first edges join consecutive points; the closed curve's last edge returns to its start.
  std::int32_t edge[2];
  EXPECT_EQ(ply[header.size() + 43 * 3 * size], 2);
  std::memcpy(edge, ply.data() + header.size() + 43 * 3 * size + 1, 8);
  EXPECT_EQ(edge[0], 0);
  EXPECT_EQ(edge[1], 1);
  std::memcpy(edge, ply.data() + ply.size() - 8, 8);
  EXPECT_EQ(edge[0], 42);
  EXPECT_EQ(edge[1], 19);
}

// Raw: the data, the offsets and a sidecar that says how to read them; NumPy's fromfile with
// the sidecar's dtype and shape gives the .npy output's array.
TEST_P(BinaryOutputs, RawWithSidecarEqualsTheNpy) {
  const fs::path dir = temp_dir();
  write_file(dir / "curves.json", kTwoCurves);
  write_file(dir / "tri.json", kTwoTriangles);
  for (const char* out : {"c.npy", "c.raw"}) {
    const CliResult r = refine(dir, "curves.json", out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  for (const char* out : {"t.npy", "t.raw"}) {
    const CliResult r = refine(dir, "tri.json", out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"c.npy", "c.offsets.npy", "c.offsets.raw",
                                                     "c.raw", "c.raw.json", "curves.json", "t.npy",
                                                     "t.raw", "t.raw.json", "tri.json"}));
  const nlohmann::json side = nlohmann::json::parse(read_file(dir / "c.raw.json"));
  EXPECT_EQ(side["format"], "subdiv-raw");
  EXPECT_EQ(side["family"], "curves");
  EXPECT_EQ(side["file"], "c.raw");
  EXPECT_EQ(side["numpy_descr"], GetParam().descr);
  EXPECT_EQ(side["shape"], nlohmann::json::array({43, 2}));
  EXPECT_EQ(side["curves"], 2);
  EXPECT_EQ(side["offsets"]["file"], "c.offsets.raw");
  EXPECT_EQ(side["scheme"], "bspline degree 3");
  EXPECT_EQ(side["level"], 3);
  EXPECT_EQ(side["bytes"], fs::file_size(dir / "c.raw"));
  const nlohmann::json tri = nlohmann::json::parse(read_file(dir / "t.raw.json"));
  EXPECT_EQ(tri["family"], "pieces");
  EXPECT_EQ(tri["shape"], nlohmann::json::array({54, 3, 2}));
  const subdiv::test::PythonOutput run = subdiv::test::python_in(dir, R"(
import json
import numpy as np
for name in ['c', 't']:
    side = json.load(open(name + '.raw.json'))
    a = np.fromfile(side['file'], dtype=side['numpy_descr']).reshape(side['shape'])
    print(name, bool(np.array_equal(a, np.load(name + '.npy'))), a.dtype == np.load(name + '.npy').dtype)
    if 'offsets' in side:
        o = np.fromfile(side['offsets']['file'], dtype=side['offsets']['numpy_descr'])
        print('offsets', bool(np.array_equal(o, np.load(name + '.offsets.npy'))))
)");
  ASSERT_EQ(run.status, 0) << run.output;
  EXPECT_EQ(run.output, "c True True\noffsets True\nt True True\n");
}

INSTANTIATE_TEST_SUITE_P(
    Precisions, BinaryOutputs,
    ::testing::Values(Precise{"vulkan", "f32", "<f4"}, Precise{"vulkan", "f64", "<f8"},
                      Precise{"cpu", "f32", "<f4"}, Precise{"cpu", "f64", "<f8"}),
    [](const auto& info) { return std::string(info.param.backend) + "_" + info.param.precision; });

TEST(Formats, FormatOverridesTheExtension) {
  const fs::path dir = temp_dir();
  write_file(dir / "curves.json", kTwoCurves);
  write_file(dir / "tri.json", kTwoTriangles);
  CliResult r = run_cli(
      {"refine", "curves.json", "-o", "out.dat", "--format", "npy", "--backend", "cpu"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "out.dat").substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(read_file(dir / "out.dat.offsets.npy").substr(0, 6), "\x93NUMPY");
  r = run_cli({"refine", "curves.json", "-o", "out.csv", "--format", "ply", "--backend", "cpu"},
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir / "out.csv").substr(0, 4), "ply\n");
  r = run_cli({"refine", "curves.json", "-o", "out.npy", "--format", "csv", "--backend", "cpu"},
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines_of(read_file(dir / "out.npy")).at(0), "curve,index,x,y");
  r = run_cli({"refine", "curves.json", "-o", "out.bin", "--format", "raw", "--backend", "cpu"},
              dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(fs::file_size(dir / "out.bin"), 43u * 2 * 8);
  EXPECT_EQ(fs::file_size(dir / "out.offsets.bin"), 3u * 8);
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "out.bin.json"))["file"], "out.bin");
  // Pieces fit one .npy file, so they may go to stdout; curves need the offsets file.
  r = run_cli({"refine", "tri.json", "-o", "-", "--format", "npy", "--backend", "cpu"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(r.out.size(), 128u + 54 * 3 * 2 * 8);
  r = run_cli({"refine", "curves.json", "-o", "-", "--format", "npy", "--backend", "cpu"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: -o -: npy curves need a file name (the offsets go to a second file, "
            "out.offsets.npy)\n");
  r = run_cli({"refine", "tri.json", "-o", "-", "--format", "raw", "--backend", "cpu"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: -o -: the raw format needs a file name (its JSON sidecar goes beside "
            "it)\n");
  for (const char* out : {"all.npy", "all.ply", "all.raw"}) {
    r = run_cli({"refine", "curves.json", "-o", out, "--all-levels", "--backend", "cpu"}, dir);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, std::string("subdiv: error: --all-levels: only CSV output holds every "
                                 "level, not ") +
                         fs::path(out).extension().string().substr(1) + "\n");
  }
  r = run_cli({"refine", "curves.json", "-o", "x.npy", "--format", "hdf5"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--format"), std::string::npos) << r.err;
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"curves.json", "out.bin", "out.bin.json",
                                                     "out.csv", "out.dat", "out.dat.offsets.npy",
                                                     "out.npy", "out.offsets.bin", "tri.json"}));
}

// Waits (up to 10 s) until every name in `prefixes` starts some file in `dir`.
bool wait_for_files(const fs::path& dir, const std::vector<std::string>& prefixes) {
  for (int i = 0; i < 2000; ++i) {
    bool all = true;
    for (const std::string& prefix : prefixes) {
      bool found = false;
      for (const std::string& name : names_in(dir)) found = found || name.rfind(prefix, 0) == 0;
      all = all && found;
    }
    if (all) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// SIGTERM while a long job writes an output of several files removes every temporary file.
class InterruptedMultiFile : public ::testing::TestWithParam<std::string> {};

TEST_P(InterruptedMultiFile, LeavesNoFile) {
  const fs::path dir = temp_dir();
  write_file(dir / "long.json", curve_spec(kCubic, "[[0,0],[1,0],[1,1],[0,1]]", true, 20));
  const std::string out = GetParam();
  const pid_t pid = spawn_cli({"refine", "long.json", "-o", out, "--backend", "cpu"}, dir,
                              {"SUBDIV_NAMED_TEMP=1"});
  ASSERT_GT(pid, 0);
  std::vector<std::string> temps{"." + out + ".tmp-"};
  if (out == "out.npy") temps.push_back(".out.offsets.npy.tmp-");
  if (out == "out.raw") {
    temps.push_back(".out.offsets.raw.tmp-");
    temps.push_back(".out.raw.json.tmp-");
  }
  const bool started = wait_for_files(dir, temps);
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(started) << "the temporary outputs never appeared";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"long.json"}));
}

INSTANTIATE_TEST_SUITE_P(Outputs, InterruptedMultiFile,
                         ::testing::Values("out.npy", "out.raw", "out.ply"),
                         [](const auto& info) { return info.param.substr(4); });

// When the main file cannot be renamed into place (here a folder appeared at its name during
// the run), the companions already renamed are removed: no offsets file without its points.
TEST(Formats, FailedRenameRemovesTheCompanions) {
  const fs::path dir = temp_dir();
  write_file(dir / "long.json", curve_spec(kCubic, "[[0,0],[1,0],[1,1],[0,1]]", true, 20));
  const pid_t pid = spawn_cli({"refine", "long.json", "-o", "out.raw", "--backend", "cpu"}, dir,
                              {"SUBDIV_NAMED_TEMP=1"});
  ASSERT_GT(pid, 0);
  const bool started = wait_for_files(dir, {".out.raw.tmp-", ".out.offsets.raw.tmp-"});
  fs::create_directory(dir / "out.raw");
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(started) << "the temporary outputs never appeared";
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"long.json", "out.raw"}));
  EXPECT_TRUE(fs::is_empty(dir / "out.raw"));
}

// --dry-run prints the plan (per level the points, bytes and dispatches) and writes nothing.
// --indexed writes each parent's distinct points once; its faces pick the same points, bit
// for bit, as the plain PLY's, both made level by level (fused, the last two levels' points are
// shared per grandparent: fewer still, tested in test_gpu_ifs).
TEST(Refine, IndexedMeshPly) {
  const fs::path dir = temp_dir();
  write_file(dir / "ft.json",
             R"({"scheme": {"type": "ifs", "preset": "four-thirds"}, "levels": 4,
                 "pieces": [[[0,0],[1,0],[0.5,0.8]]]})");
  // Level by level, as the mesh is made (fused pairs of levels round differently).
  ASSERT_EQ(run_cli({"refine", "ft.json", "-o", "plain.ply"}, dir, {"SUBDIV_FUSE_IFS=0"}).exit_code,
            0);
  const CliResult r =
      run_cli({"refine", "ft.json", "-o", "mesh.ply", "--indexed"}, dir, {"SUBDIV_FUSE_IFS=0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string plain = read_file(dir / "plain.ply"), mesh = read_file(dir / "mesh.ply");
  const auto body = [](const std::string& ply) {
    return ply.substr(ply.find("end_header\n") + 11);
  };
  EXPECT_NE(mesh.find("element vertex 576\n"), std::string::npos);   // 64 parents x 9
  EXPECT_NE(plain.find("element vertex 768\n"), std::string::npos);  // 256 pieces x 3
  const std::string pb = body(plain), mb = body(mesh);
  const std::size_t vertex_bytes = 12, face_bytes = 13;  // x y z floats; uchar + 3 ints
  for (std::size_t f = 0; f < 256; ++f)
    for (std::size_t v = 0; v < 3; ++v) {
      std::int32_t index = 0;
      std::memcpy(&index, mb.data() + 576 * vertex_bytes + f * face_bytes + 1 + 4 * v, 4);
      ASSERT_LT(index, 576);
      EXPECT_EQ(mb.substr(static_cast<std::size_t>(index) * vertex_bytes, vertex_bytes),
                pb.substr((3 * f + v) * vertex_bytes, vertex_bytes))
          << "face " << f << " vertex " << v;
    }
  EXPECT_EQ(run_cli({"refine", "ft.json", "-o", "x.npy", "--indexed"}, dir).err,
            "subdiv: error: --indexed: writes PLY meshes only, not npy\n");
}

TEST(Refine, DryRunPrintsThePlanAndWritesNothing) {
  const fs::path dir = temp_dir();
  write_file(dir / "spec.json", curve_spec(kCubic, "[[0],[10],[20],[30],[40]]", false, 2));
  for (const std::string backend : {"vulkan", "cpu"}) {
    // Level by level (as a job this small is on lavapipe), whatever the environment says.
    const CliResult r =
        run_cli({"refine", "spec.json", "-o", "out.csv", "--dry-run", "--backend", backend}, dir,
                {"SUBDIV_FUSE_MASKS=0"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::vector<std::string> lines = lines_of(r.out);
    ASSERT_GE(lines.size(), 6u) << r.out;
    EXPECT_NE(lines[0].find("bspline degree 3, 2 level(s), 1 curve(s) of dimension 1"),
              std::string::npos)
        << lines[0];
    // Levels of 5, 7 and 11 points (2N - 3 each), one dispatch each after the input.
    EXPECT_EQ(lines[2].substr(0, 22), "    0               5 ") << lines[2];
    EXPECT_EQ(lines[3].substr(0, 22), "    1               7 ") << lines[3];
    EXPECT_EQ(lines[4].substr(0, 22), "    2              11 ") << lines[4];
    // The last two columns: dispatches (none on the CPU) and chunks (one: not streamed).
    EXPECT_EQ(lines[3].substr(lines[3].size() - 11),
              backend == "cpu" ? "0         1" : "1         1")
        << lines[3];
    EXPECT_EQ(r.out.find("streamed:"), std::string::npos) << r.out;
    // The kernel, on the device only: float32 on a CPU device moves 64-bit words where it can.
    if (backend == "cpu")
      EXPECT_EQ(r.out.find("kernel:"), std::string::npos) << r.out;
    else
      EXPECT_TRUE(subdiv::test::HasSubstr(r.out, "kernel: mask_level_f32")) << r.out;
    EXPECT_NE(r.out.find("output: 11 points as csv"), std::string::npos) << r.out;
    EXPECT_EQ(names_in(dir), std::vector<std::string>{"spec.json"});
  }
  {
    // Levels fused in pairs (forced here; large jobs and GPUs fuse by themselves): the level
    // between a pair is marked, with no bytes and no dispatch.
    const CliResult fused = run_cli({"refine", "spec.json", "-o", "out.csv", "--dry-run"}, dir,
                                    {"SUBDIV_FUSE_MASKS=1"});
    ASSERT_EQ(fused.exit_code, 0) << fused.err;
    const std::vector<std::string> lines = lines_of(fused.out);
    ASSERT_GE(lines.size(), 6u) << fused.out;
    EXPECT_NE(
        lines[3].find("0 B           0         1  (fused: made in one dispatch with a later level"),
        std::string::npos)
        << lines[3];
    EXPECT_EQ(lines[4].find("fused"), std::string::npos) << lines[4];
  }
  // In small chunks the plan is streamed: whole up to a split level, then chunks.
  write_file(dir / "deep.json", curve_spec(kCubic, "[[0],[10],[20],[30],[40]]", true, 14));
  const CliResult streamed =
      run_cli({"refine", "deep.json", "-o", "out.npy", "--dry-run", "--chunk-points", "4096"}, dir);
  ASSERT_EQ(streamed.exit_code, 0) << streamed.err;
  EXPECT_TRUE(subdiv::test::HasSubstr(streamed.out, "streamed: "));
  EXPECT_TRUE(subdiv::test::HasSubstr(streamed.out, "chunks of at most 3971 output points"));
  EXPECT_TRUE(subdiv::test::HasSubstr(streamed.out, "output: 81920 points as npy"));
  // A job beyond the limit fails up front, as without --dry-run.
  const CliResult big =
      run_cli({"refine", "spec.json", "-o", "out.csv", "--dry-run", "--levels", "40"}, dir);
  EXPECT_EQ(big.exit_code, 2) << big.err;
}

}  // namespace
