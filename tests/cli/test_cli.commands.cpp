// The subdiv program end to end: devices, demo, the version and the help, usage errors.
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

}  // namespace
