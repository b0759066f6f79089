// The subdiv program end to end: bad inputs (exit 2, one line, no file) and interrupted runs.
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
#include "test_cli_shared.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace subdiv::test;  // the shared support, test_support.hpp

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

}  // namespace
