// Messages for what the program cannot do: a fractal with too many levels names them and the
// most that fit (library and CLI), and a cache folder that cannot be written is one warning
// instead of the driver's own lines.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/refine.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kMiB = std::uint64_t{1} << 20;

PieceBatch triangle() {
  PieceBatch pieces;
  pieces.dim = 2;
  pieces.tuple_size = 3;
  pieces.coords = {0, 0, 1, 0, 0.5, 0.8};
  return pieces;
}

CurveBatch square() {
  CurveBatch curves;
  curves.dim = 2;
  curves.add_curve(std::vector<double>{0, 0, 1, 0, 1, 1, 0, 1}, true);
  return curves;
}

RefineOptions with(int levels, std::optional<std::uint64_t> limit) {
  RefineOptions options;
  options.levels = levels;
  options.memory_limit = limit;
  return options;
}

template <typename Scheme, typename Batch>
std::string stream_error(Refiner& refiner, const Scheme& scheme, const Batch& batch,
                         const RefineOptions& options) {
  struct Discard : ResultSink {
    void begin(const ResultLayout&) override {}
    void write(std::span<const double>) override {}
  } sink;
  try {
    refiner.stream(scheme, batch, options, sink);
  } catch (const CapacityError& e) {
    return e.what();
  }
  return "no error";
}

// "at most K": K levels plan, K + 1 do not.
template <typename Scheme, typename Batch>
void expect_most(Refiner& refiner, const Scheme& scheme, const Batch& batch, int most,
                 std::optional<std::uint64_t> limit) {
  EXPECT_NO_THROW(refiner.summarize(scheme, batch, with(most, limit))) << most;
  EXPECT_THROW(refiner.summarize(scheme, batch, with(most + 1, limit)), CapacityError) << most;
}

Refiner cpu_refiner() {
  RefinerOptions options;
  options.backend = Backend::Cpu;
  return Refiner(options);
}

TEST(TooManyLevels, FractalNamesTheLevelsAndTheMostThatFit) {
  Refiner refiner = cpu_refiner();
  const IfsScheme sierpinski = IfsScheme::sierpinski();
  // 3^40 pieces: beyond what a plan counts, whatever the memory.
  EXPECT_EQ(stream_error(refiner, sierpinski, triangle(), with(40, kMiB << 10)),
            "levels: 40 levels make more than 2^62 pieces; at most 26 fit in 1.0 GiB");
  expect_most(refiner, sierpinski, triangle(), 26, kMiB << 10);
  // Without a limit, the stream's own bound: 3^27 pieces <= 2^44 < 3^28.
  EXPECT_EQ(stream_error(refiner, sierpinski, triangle(), with(40, std::nullopt)),
            "levels: 40 levels make more than 2^62 pieces; at most 27 fit in memory");
  EXPECT_EQ(stream_error(refiner, sierpinski, triangle(), with(30, std::nullopt)),
            "levels: 30 levels make 2.06e+14 pieces, more than the 2^44 a stream holds; at most "
            "27 fit in memory");
  expect_most(refiner, sierpinski, triangle(), 27, std::nullopt);
}

TEST(TooManyLevels, CurveOverTheMemoryNamesTheLevels) {
  Refiner refiner = cpu_refiner();
  const MaskScheme cubic = MaskScheme::bspline(3);
  EXPECT_EQ(stream_error(refiner, cubic, square(), with(20, kMiB)),
            "levels: 20 levels do not fit in 1.0 MiB even in the smallest chunks (the split "
            "level needs 32.0 MiB with the input); at most 17 do");
  expect_most(refiner, cubic, square(), 17, kMiB);
}

TEST(TooManyLevels, TheCliNamesTheSpecAndWritesNothing) {
  const fs::path dir = temp_dir();
  write_file(dir / "spec.json",
             R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 40,
                 "pieces": [[[0,0],[1,0],[0.5,0.8]]]})");
  // (The CLI caps chunks at 2^20 points on CPU devices, so both backends split alike here.)
  for (const std::vector<std::string>& extra :
       {std::vector<std::string>{}, std::vector<std::string>{"--backend", "cpu"}}) {
    std::vector<std::string> args{"refine", "spec.json", "-o", "out.npy", "--memory-limit", "1G"};
    args.insert(args.end(), extra.begin(), extra.end());
    const CliResult r = run_cli(args, dir);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err,
              "subdiv: error: spec.json: levels: 40 levels make more than 2^62 pieces; at most "
              "24 fit in 1.0 GiB\n");
    EXPECT_FALSE(fs::exists(dir / "out.npy"));
  }
  // And 24 levels do plan, 25 do not.
  const CliResult fits = run_cli({"refine", "spec.json", "-o", "out.npy", "--memory-limit", "1G",
                                  "--levels", "24", "--dry-run"},
                                 dir);
  EXPECT_EQ(fits.exit_code, 0) << fits.err;
  const CliResult over = run_cli({"refine", "spec.json", "-o", "out.npy", "--memory-limit", "1G",
                                  "--levels", "25", "--dry-run"},
                                 dir);
  EXPECT_EQ(over.exit_code, 2);
  // The dry run names the spec as the run does.
  EXPECT_EQ(over.err,
            "subdiv: error: spec.json: levels: 25 levels do not fit in 1.0 GiB even in the "
            "smallest chunks (chunks of 1 points would be over 2^24 of them); at most 24 do\n");
}

// A cache folder that cannot be made (its parent is a file: root, as tests may run, ignores
// permission bits): one warning of subdiv's, none of the driver's ("Failed to create ... for
// shader cache"), and the job runs.
TEST(CacheFolder, UnwritableIsOneWarningAndTheDriverSaysNothing) {
  const fs::path dir = temp_dir();
  write_file(dir / "spec.json", R"({"scheme": {"type": "chaikin"}, "levels": 2,
                                    "curves": [{"points": [[0,0],[1,1],[2,0]]}]})");
  const fs::path bad = write_file(dir / "file", "not a folder") / "sub";
  const std::string warning = "subdiv: warning: the shader cache folder " + bad.string() +
                              "/mesa_shader_cache cannot be written (" + bad.string() +
                              ": Not a directory); the driver's shader cache is off for this "
                              "run (MESA_SHADER_CACHE_DISABLE=true)\n";
  // "false" is Mesa's default, the cache on, whatever the environment the tests run in.
  std::vector<std::vector<std::string>> envs{
      {"MESA_SHADER_CACHE_DISABLE=false", "MESA_SHADER_CACHE_DIR=" + bad.string()}};
  if (!std::getenv("MESA_SHADER_CACHE_DIR") && !std::getenv("MESA_GLSL_CACHE_DIR"))
    envs.push_back({"MESA_SHADER_CACHE_DISABLE=false", "XDG_CACHE_HOME=" + bad.string()});
  for (const std::vector<std::string>& env : envs) {
    const CliResult refine = run_cli({"refine", "spec.json", "-o", "out.csv"}, dir, env);
    EXPECT_EQ(refine.exit_code, 0) << env.back();
    EXPECT_EQ(refine.err, warning) << env.back();
    EXPECT_TRUE(fs::exists(dir / "out.csv"));
    const CliResult devices = run_cli({"devices"}, dir, env);
    EXPECT_EQ(devices.exit_code, 0);
    EXPECT_EQ(devices.err, warning);
    // The CPU reference loads no driver: nothing to say.
    const CliResult cpu =
        run_cli({"refine", "spec.json", "-o", "out.csv", "--backend", "cpu"}, dir, env);
    EXPECT_EQ(cpu.exit_code, 0);
    EXPECT_EQ(cpu.err, "");
  }
  // A folder that can be made: nothing either, and the cache is there.
  const CliResult fine = run_cli(
      {"refine", "spec.json", "-o", "out.csv"}, dir,
      {"MESA_SHADER_CACHE_DISABLE=false", "MESA_SHADER_CACHE_DIR=" + (dir / "cache").string()});
  EXPECT_EQ(fine.exit_code, 0);
  EXPECT_EQ(fine.err, "");
  EXPECT_TRUE(fs::is_directory(dir / "cache" / "mesa_shader_cache"));
  // Turned off by the user: not checked.
  const CliResult off = run_cli({"refine", "spec.json", "-o", "out.csv"}, dir,
                                {"MESA_SHADER_CACHE_DISABLE=true", "XDG_CACHE_HOME=" + bad.string(),
                                 "MESA_SHADER_CACHE_DIR=" + bad.string()});
  EXPECT_EQ(off.exit_code, 0);
  EXPECT_EQ(off.err, "");
}

}  // namespace
}  // namespace subdiv::test
