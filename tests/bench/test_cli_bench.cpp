// subdiv bench as a smoke test: one small case through the real program, its table and its
// JSON; the case list; an unknown case; the host processor it names. No timing is checked.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "bench/cases.hpp"
#include "bench/host_ceilings.hpp"
#include "test_support.hpp"

namespace {

using subdiv::test::CliResult;
using subdiv::test::read_file;
using subdiv::test::run_cli;
using subdiv::test::temp_dir;

TEST(CliBench, QuickCaseVerifiesAndWritesJson) {
  const auto dir = temp_dir();
  const CliResult r = run_cli(
      {"bench", "--quick", "--case", "bspline3-closed-d3-L4", "--runs", "2", "--json", "out.json"},
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  // The ceilings, the table's header and the case's row, verified against the reference.
  EXPECT_NE(r.out.find("memcpy, 1 thread"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("copy_buffer"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wall ms"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  bar  xcopy  xvec4"), std::string::npos) << r.out;
  const auto row = r.out.find("\nbspline3-closed-d3-L4 ");
  ASSERT_NE(row, std::string::npos) << r.out;
  const std::string line = r.out.substr(row + 1, r.out.find('\n', row + 1) - row - 1);
  EXPECT_NE(line.find("full"), std::string::npos) << line;
  EXPECT_NE(r.out.find("1 cases in"), std::string::npos) << r.out;

  const nlohmann::json j = nlohmann::json::parse(read_file(dir / "out.json"));
  for (const char* key : {"device", "driver", "build_type", "commit", "host_cpu", "host_cpu_family",
                          "host_cpu_model", "host_threads", "ceilings", "cases"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(j["device"].is_string());
  // The processor, as the header line names it: a CPU driver's speed depends on it.
  EXPECT_GE(j["host_threads"].get<int>(), 1);
  EXPECT_NE(j["host_cpu"].get<std::string>(), "");
  EXPECT_NE(r.out.find("\nhost: " + j["host_cpu"].get<std::string>()), std::string::npos) << r.out;
  for (const char* key : {"memcpy_gbps", "memcpy_all_cores_gbps", "copy_buffer_gbps",
                          "copy_shader_gbps", "copy_shader_vec4_gbps", "expand_shader_1to2_gbps",
                          "copy_shader_4_u64x2_strided_gbps", "copy_shader_4_dvec4_strided_gbps"}) {
    ASSERT_TRUE(j["ceilings"].contains(key)) << key;
    EXPECT_GT(j["ceilings"][key].get<double>(), 0.0) << key;
  }
  // The bar is the best of every access width; the vec4 one is a part of it.
  EXPECT_GE(j["ceilings"]["copy_shader_gbps"].get<double>(),
            j["ceilings"]["copy_shader_vec4_gbps"].get<double>());
  ASSERT_EQ(j["cases"].size(), 1u);
  const nlohmann::json& c = j["cases"][0];
  for (const char* key : {"name",
                          "scheme",
                          "degree",
                          "closed",
                          "dim",
                          "levels",
                          "items",
                          "points",
                          "precision",
                          "wall_ms",
                          "wall_ms_min",
                          "wall_ms_max",
                          "gpu_ms",
                          "mpts_per_s",
                          "gbps",
                          "ratio_to_copy_shader",
                          "copy_shader_beside_gbps",
                          "ratio_to_copy_shader_sweep",
                          "ratio_to_memcpy",
                          "cpu_ms",
                          "speedup",
                          "verified"})
    EXPECT_TRUE(c.contains(key)) << key;
  EXPECT_EQ(c["name"], "bspline3-closed-d3-L4");
  EXPECT_EQ(c["scheme"], "bspline");
  EXPECT_EQ(c["degree"], 3);
  EXPECT_EQ(c["closed"], true);
  EXPECT_EQ(c["dim"], 3);
  EXPECT_EQ(c["levels"], 4);
  EXPECT_EQ(c["items"], 1);
  EXPECT_EQ(c["precision"], "f32");
  EXPECT_EQ(c["verified"], true);
  EXPECT_EQ(c["verification"], "full");
  EXPECT_EQ(c["kernel"], "mask_level_f32t");  // lavapipe: float32 read as texels
  EXPECT_EQ(c["runs"], 2);
  EXPECT_TRUE(c["family"].is_null());  // timed alone
  // A closed curve doubles every level: 65536 control points give 2^20 points at L = 4.
  EXPECT_EQ(c["points"], 1u << 20);
  for (const char* key :
       {"wall_ms", "wall_ms_min", "wall_ms_max", "mpts_per_s", "gbps", "ratio_to_copy_shader",
        "copy_shader_beside_gbps", "ratio_to_copy_shader_sweep", "ratio_to_vec4_copy_shader",
        "ratio_to_memcpy", "cpu_ms", "speedup"})
    EXPECT_GT(c[key].get<double>(), 0.0) << key;
  // The ratio is to the bar as it ran beside the case (lavapipe has timestamps: GPU time);
  // the sweep's ratio is to the same shader as the sweep measured it, before the cases.
  EXPECT_NEAR(c["ratio_to_copy_shader"].get<double>(),
              c["gbps"].get<double>() / c["copy_shader_beside_gbps"].get<double>(), 1e-9);
  EXPECT_NEAR(c["ratio_to_copy_shader_sweep"].get<double>(),
              c["gbps"].get<double>() / j["ceilings"]["copy_shader_gbps"].get<double>(), 1e-9);
  EXPECT_GE(c["ratio_to_vec4_copy_shader"].get<double>(),
            c["ratio_to_copy_shader_sweep"].get<double>());
  EXPECT_LE(c["wall_ms_min"].get<double>(), c["wall_ms"].get<double>());
  EXPECT_LE(c["wall_ms"].get<double>(), c["wall_ms_max"].get<double>());
  EXPECT_LE(c["max_error"].get<double>(), c["tolerance"].get<double>());
}

// The cases a target compares share a family and run one after another, so that their timed
// runs take turns; the float64 copies of cases are timed alone.
TEST(BenchCases, ComparedCasesShareAFamilyAndRunTogether) {
  using subdiv::host::BenchCase;
  const std::vector<BenchCase>& cases = subdiv::host::bench_cases();
  auto at = [&](const std::string& name) {
    for (std::size_t i = 0; i < cases.size(); ++i)
      if (cases[i].name == name) return i;
    ADD_FAILURE() << "no case " << name;
    return std::size_t{0};
  };
  const std::size_t batch = at("batch100k-bspline3-d2-L5"), matrix = at("fourthirds-matrix-L11");
  EXPECT_EQ(at("long-bspline3-d2-L5"), batch + 1);
  EXPECT_EQ(at("fourthirds-stacked-L11"), matrix + 1);
  EXPECT_EQ(at("fourthirds-indexed-L11"), matrix + 2);
  EXPECT_EQ(cases[batch].family, "batch-and-long-curve");
  EXPECT_EQ(cases[batch + 1].family, cases[batch].family);
  for (std::size_t i : {matrix, matrix + 1, matrix + 2})
    EXPECT_EQ(cases[i].family, "fourthirds-L11");
  std::size_t in_families = 0;
  for (const BenchCase& c : cases) in_families += !c.family.empty();
  EXPECT_EQ(in_families, 5u);
  EXPECT_EQ(cases[at("batch100k-bspline3-d2-L5-f64")].family, "");
  EXPECT_EQ(cases[at("fourthirds-stacked-L11-f64")].family, "");
}

TEST(CliBench, ListPrintsTheCaseNames) {
  const CliResult r = run_cli({"bench", "--list"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name :
       {"bspline1-open-d2-L1", "bspline5-closed-d3-L8", "batch100k-bspline3-d2-L5",
        "long-bspline3-d2-L5", "bspline3-open-d4-L1", "fourpoint-open-d2-L8", "sierpinski-L14",
        "fourthirds-matrix-L11", "fourthirds-stacked-L11", "bezier3-10k-L8", "peer-cubic",
        "bspline3-open-d2-L8-f64", "latency-100pts-L4", "cli-refine-small"})
    EXPECT_NE(r.out.find(std::string(name) + " "), std::string::npos) << name;
}

TEST(CliBench, UnknownCaseIsBadInput) {
  const CliResult r = run_cli({"bench", "--case", "no-such-case"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "subdiv: error: --case no-such-case: no such case (subdiv bench --list prints the "
            "names)\n");
}

TEST(CliBench, BadRunsIsBadInput) {
  const CliResult r = run_cli({"bench", "--runs", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--runs"), std::string::npos) << r.err;
}

TEST(BenchHost, ParsesTheFirstProcessorOfCpuinfo) {
  std::istringstream cpuinfo(
      "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 25\nmodel\t\t: 1\n"
      "model name\t: AMD EPYC\nflags\t\t: fpu avx2\n\n"
      "processor\t: 1\ncpu family\t: 6\nmodel\t\t: 85\nmodel name\t: Other\n");
  const subdiv::host::HostProcessor p = subdiv::host::parse_cpuinfo(cpuinfo, 2);
  EXPECT_EQ(p.name, "AMD EPYC");
  EXPECT_EQ(p.family, 25);
  EXPECT_EQ(p.model, 1);
  EXPECT_EQ(to_string(p), "AMD EPYC (family 25, model 1), 2 threads");
}

TEST(BenchHost, MissingOrOddFieldsKeepTheirDefaults) {
  std::istringstream cpuinfo("processor\t: 0\ncpu family\t: ?\nmodel name\t: \n");  // e.g. Arm
  const subdiv::host::HostProcessor p = subdiv::host::parse_cpuinfo(cpuinfo, 1);
  EXPECT_EQ(p.name, "unknown");
  EXPECT_EQ(p.family, -1);
  EXPECT_EQ(p.model, -1);
  EXPECT_EQ(to_string(p), "unknown, 1 thread");
  std::istringstream empty("");
  EXPECT_EQ(to_string(subdiv::host::parse_cpuinfo(empty, 4)), "unknown, 4 threads");
}

}  // namespace
