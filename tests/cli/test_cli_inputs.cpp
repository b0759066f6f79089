// The subdiv program on the inputs a fuzzing probe found mishandled: a job estimated beyond 2^64
// bytes, endless inputs, streams, and numbers too small for a double.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using subdiv::test::CliResult;
using subdiv::test::HasSubstr;
using subdiv::test::read_file;
using subdiv::test::run_cli;
using subdiv::test::temp_dir;
using subdiv::test::write_file;

// The stacked Sierpinski triangle at level 39, held whole for SVG: about 2^68 bytes, whose
// conversion to an integer was undefined behaviour (UBSan: "1.84467e+19 is outside the range of
// representable values"). A clean refusal, exit 2, and nothing written.
TEST(CliInputs, JobBeyond2To64BytesIsRefusedCleanly) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json",
             R"({"scheme": {"type": "ifs", "preset": "sierpinski", "form": "stacked"},
                 "levels": 39, "pieces": [[[0,0],[1,0],[0.5,0.866]]]})");
  for (const char* out : {"x.svg", "x.obj"}) {
    const CliResult r =
        run_cli({"refine", "s.json", "-o", out, "--memory-limit", "1G", "--quiet"}, dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(r.err,
              "subdiv: error: s.json: levels: the job needs about 281.2 EiB (level 39 has "
              "12157665459056928768 points of 2 coordinates), over the memory limit of 1.00 GiB "
              "(--memory-limit 1G); lower the levels or raise --memory-limit\n");
    EXPECT_FALSE(fs::exists(dir / out));
  }
}

// /dev/zero never ends: read up to the stated bound, then refused naming the file.
TEST(CliInputs, EndlessSpecIsRefusedAtTheBound) {
  const CliResult r = run_cli({"refine", "/dev/zero", "-o", "x.csv"}, temp_dir());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err,
            "subdiv: error: /dev/zero: cannot read the spec: it holds more than 256.0 MiB, the "
            "most a text input may hold (give big data in .npy files)\n");
  EXPECT_LT(r.peak_rss_kib, 1024 * 1024) << "read into a bounded buffer";
}

TEST(CliInputs, EndlessPointsFileIsRefusedAtTheBound) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", R"({"scheme": {"type": "chaikin"}, "levels": 1,
                                 "curves": [{"points_file": "/dev/zero"}]})");
  const CliResult r = run_cli({"refine", "s.json", "-o", "x.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err,
            "subdiv: error: s.json: curves[0].points_file: /dev/zero: cannot read the points "
            "file: it holds more than 256.0 MiB, the most a text input may hold (give big data "
            "in .npy files)\n");
  EXPECT_FALSE(fs::exists(dir / "x.csv"));
}

// `subdiv refine <(cat spec.json)`: the spec is a pipe (/dev/fd/N), read as a stream.
TEST(CliInputs, ProcessSubstitutionSpecIsReadAsAStream) {
  const fs::path dir = temp_dir();
  write_file(dir / "spec.json", R"({"scheme": {"type": "bspline", "degree": 1}, "levels": 1,
                                    "curves": [{"points": [[0],[10],[20]]}]})");
  const std::string command = "cd '" + dir.string() + "' && SUBDIV_VALIDATION=1 '" + SUBDIV_CLI +
                              "' refine <(cat spec.json) -o x.csv 2>err.txt";
  const int status = std::system(("bash -c \"" + command + "\"").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << read_file(dir / "err.txt");
  EXPECT_EQ(read_file(dir / "x.csv"), "curve,index,x\n0,0,0\n0,1,5\n0,2,10\n0,3,15\n0,4,20\n");
}

// 1e-400 reads as 0 (of its sign) inline and in a points file alike; 1e999 is refused in both.
TEST(CliInputs, TinyNumbersReadAsZeroInlineAndInPointsFiles) {
  const fs::path dir = temp_dir();
  const std::string head = R"({"scheme": {"type": "bspline", "degree": 1}, "levels": 0, )";
  write_file(dir / "p.csv", "1e-400\n-1e-400\n3\n");
  write_file(dir / "file.json", head + R"("curves": [{"points_file": "p.csv"}]})");
  write_file(dir / "inline.json", head + R"("curves": [{"points": [[1e-400],[-1e-400],[3]]}]})");
  for (const char* spec : {"file.json", "inline.json"}) {
    const CliResult r = run_cli({"refine", spec, "-o", "-", "--backend", "cpu"}, dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "curve,index,x\n0,0,0\n0,1,-0\n0,2,3\n") << spec;
  }
  write_file(dir / "big.csv", "1e999\n2\n");
  write_file(dir / "big.json", head + R"("curves": [{"points_file": "big.csv"}]})");
  const CliResult r = run_cli({"refine", "big.json", "-o", "-", "--backend", "cpu"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(HasSubstr(r.err, "big.csv:1: coordinate 1: expected a finite number, got \"1e999\""))
      << r.err;
}

}  // namespace
