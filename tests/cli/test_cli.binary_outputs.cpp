// The subdiv program end to end: the big-data outputs (.npy, .ply, .raw) and their files.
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

}  // namespace
