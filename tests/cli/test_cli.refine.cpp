// The subdiv program end to end: refine and check, their worked examples and formats.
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
