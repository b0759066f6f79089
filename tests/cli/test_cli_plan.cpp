// subdiv refine --dry-run: the peak memory of the whole process for every job, the dispatches
// of a streamed job's chunks, the output's size in its format, and a warning when that size
// exceeds the free space where the output goes.
#include <gtest/gtest.h>
#include <sys/statvfs.h>

#include <cmath>
#include <map>
#include <sstream>

#include "test_support.hpp"

namespace subdiv::test {
namespace {

namespace fs = std::filesystem;

const std::string kSierpinski =
    R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": LEVELS,
        "pieces": [[[0,0],[1,0],[0.5,0.8]], [[2,0],[3,0],[2.5,-0.8]]]})";

std::string sierpinski(int levels) {
  std::string spec = kSierpinski;
  spec.replace(spec.find("LEVELS"), 6, std::to_string(levels));
  return spec;
}

// A closed circle of n points, refined `levels` times by a cubic B-spline.
std::string circle(int n, int levels) {
  std::ostringstream s;
  s.precision(17);
  s << R"({"scheme": {"type": "bspline", "degree": 3}, "levels": )" << levels
    << R"(, "curves": [{"closed": true, "points": [)";
  for (int i = 0; i < n; ++i)
    s << (i ? "," : "") << "[" << std::cos(0.1 * i) << "," << std::sin(0.13 * i) << "]";
  s << "]}]}";
  return s.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// "12.3 KiB" at `at` in `text`, in bytes.
double bytes_at(const std::string& text, std::size_t at) {
  static const std::map<std::string, double> units = {
      {"B", 1}, {"KiB", 1024}, {"MiB", 1 << 20}, {"GiB", 1 << 30}, {"TiB", 1099511627776.0}};
  std::istringstream in(text.substr(at));
  double value = 0;
  std::string unit;
  in >> value >> unit;
  while (!unit.empty() && (unit.back() == ',' || unit.back() == ')')) unit.pop_back();
  EXPECT_TRUE(units.count(unit)) << "no unit at: " << text.substr(at, 40);
  return units.count(unit) ? value * units.at(unit) : 0;
}

// The output size the plan states ("output: N points as F, about X (...)").
double planned_output(const std::string& plan) {
  std::size_t at = plan.find("output: ");
  EXPECT_NE(at, std::string::npos) << plan;
  at = plan.find(", ", at);
  EXPECT_NE(at, std::string::npos) << plan;
  at += 2;
  if (plan.compare(at, 6, "about ") == 0) at += 6;
  return bytes_at(plan, at);
}

TEST(DryRun, PeakMemoryOfTheProcessForFractalsAsForCurves) {
  const fs::path dir = temp_dir();
  write_file(dir / "fractal.json", sierpinski(6));
  write_file(dir / "curve.json", circle(100, 4));
  for (const std::string spec : {"fractal.json", "curve.json"}) {
    for (const std::string out : {"out.svg", "out.npy", "out.csv"}) {
      SCOPED_TRACE(spec + " to " + out);
      const CliResult r = run_cli({"refine", spec, "-o", out, "--dry-run"}, dir);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const std::size_t at = r.out.find("peak memory: ");
      ASSERT_NE(at, std::string::npos) << r.out;
      EXPECT_TRUE(HasSubstr(r.out, " for the whole process: the job's data ")) << r.out;
      EXPECT_TRUE(HasSubstr(r.out, "), the Vulkan driver ")) << r.out;
      // The driver alone holds tens of MiB; the job's data here a few KiB.
      const double peak = bytes_at(r.out, at + 13);
      EXPECT_GT(peak, 20.0 * (1 << 20)) << r.out;
      EXPECT_LT(peak, 2048.0 * (1 << 20)) << r.out;
    }
  }
  // On the CPU reference: the job's data alone, nothing to compile.
  const CliResult cpu =
      run_cli({"refine", "fractal.json", "-o", "out.svg", "--dry-run", "--backend", "cpu"}, dir);
  ASSERT_EQ(cpu.exit_code, 0) << cpu.err;
  EXPECT_TRUE(HasSubstr(cpu.out, "peak memory: ")) << cpu.out;
  EXPECT_TRUE(HasSubstr(cpu.out, ", the job's data, results and input included")) << cpu.out;
}

// A streamed job's levels past the split list the dispatches of one chunk: at least one each.
TEST(DryRun, StreamedLevelsShowTheirDispatchesPerChunk) {
  const fs::path dir = temp_dir();
  write_file(dir / "fractal.json", sierpinski(9));
  write_file(dir / "curve.json", circle(300, 8));
  for (const std::string spec : {"fractal.json", "curve.json"}) {
    SCOPED_TRACE(spec);
    const CliResult r =
        run_cli({"refine", spec, "-o", "out.npy", "--dry-run", "--chunk-points", "3000"}, dir);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(HasSubstr(r.out, "streamed: levels 0 to ")) << r.out;
    EXPECT_TRUE(HasSubstr(r.out, "their dispatches one chunk's")) << r.out;
    const std::vector<std::string> lines = lines_of(r.out);
    int streamed_levels = 0;
    for (std::size_t i = 3; i < lines.size() && lines[i].rfind("streamed:", 0) != 0; ++i) {
      std::istringstream row(lines[i]);
      std::vector<std::string> cells;
      for (std::string cell; row >> cell;) cells.push_back(cell);
      ASSERT_GE(cells.size(), 5u) << lines[i];
      const long chunks = std::stol(cells.back());
      const long dispatches = std::stol(cells[cells.size() - 2]);
      if (chunks > 1) {
        ++streamed_levels;
        EXPECT_GE(dispatches, 1) << lines[i];
      }
    }
    EXPECT_GE(streamed_levels, 2) << r.out;
  }
}

// The size the plan states is the written file's: the binary formats' to the rounding of the
// figure, the text ones' within a tenth for coordinates of all their digits (the curve), and
// over it, though not twice over, for the round coordinates of Sierpinski (they print shorter;
// OBJ also shares equal points).
TEST(DryRun, OutputSizeInTheChosenFormat) {
  const fs::path dir = temp_dir();
  write_file(dir / "fractal.json", sierpinski(7));
  write_file(dir / "curve.json", circle(200, 6));
  for (const std::string spec : {"fractal.json", "curve.json"}) {
    for (const std::string format : {"csv", "svg", "obj", "npy", "ply"}) {
      SCOPED_TRACE(spec + " as " + format);
      const std::string out = "out." + format;
      const CliResult plan = run_cli({"refine", spec, "-o", out, "--dry-run"}, dir);
      ASSERT_EQ(plan.exit_code, 0) << plan.err;
      const bool text = format == "csv" || format == "svg" || format == "obj";
      EXPECT_EQ(HasSubstr(plan.out, "significant digits"), text) << plan.out;
      const CliResult run = run_cli({"refine", spec, "-o", out}, dir);
      ASSERT_EQ(run.exit_code, 0) << run.err;
      double written = 0;
      for (const auto& entry : fs::directory_iterator(dir))
        if (entry.path().filename().string().rfind("out.", 0) == 0) {
          written += static_cast<double>(fs::file_size(entry.path()));
          fs::remove(entry.path());
        }
      const double planned = planned_output(plan.out);
      std::printf("[ estimate ] %s as %s: planned %.0f, written %.0f (%+.1f%%)\n", spec.c_str(),
                  format.c_str(), planned, written, 100 * (planned / written - 1));
      if (!text || spec == "curve.json") {
        EXPECT_NEAR(planned, written, (text ? 0.1 : 0.01) * written) << plan.out;
      } else {
        EXPECT_GE(planned, written) << plan.out;
        EXPECT_LE(planned, 2.2 * written) << plan.out;
      }
    }
  }
}

// A warning when the output would not fit in the free space of the folder it goes to; none
// when it fits, and none for a device such as /dev/null.
TEST(DryRun, WarnsWhenTheOutputExceedsTheFreeSpace) {
  const fs::path dir = temp_dir();
  struct statvfs fs_info {};
  ASSERT_EQ(::statvfs(dir.c_str(), &fs_info), 0);
  const double free = static_cast<double>(fs_info.f_bavail) * fs_info.f_frsize;
  // Sierpinski's CSV takes over 30 bytes a vertex: enough levels for twice the free space.
  int levels = 1;
  while (2 * std::pow(3.0, levels) * 3 * 30 < 2 * free) ++levels;
  write_file(dir / "huge.json", sierpinski(levels));
  write_file(dir / "small.json", sierpinski(3));
  const CliResult huge = run_cli({"refine", "huge.json", "-o", "out.csv", "--dry-run"}, dir);
  ASSERT_EQ(huge.exit_code, 0) << huge.err;
  const std::size_t at = huge.out.find("warning: the output (about ");
  ASSERT_NE(at, std::string::npos) << huge.out;
  EXPECT_TRUE(HasSubstr(huge.out, ") exceeds the free space for out.csv (")) << huge.out;
  EXPECT_GT(bytes_at(huge.out, at + 27), free) << huge.out;
  const CliResult small = run_cli({"refine", "small.json", "-o", "out.csv", "--dry-run"}, dir);
  ASSERT_EQ(small.exit_code, 0) << small.err;
  EXPECT_FALSE(HasSubstr(small.out, "warning:")) << small.out;
  const CliResult device =
      run_cli({"refine", "huge.json", "-o", "/dev/null", "--format", "csv", "--dry-run"}, dir);
  ASSERT_EQ(device.exit_code, 0) << device.err;
  EXPECT_FALSE(HasSubstr(device.out, "warning:")) << device.out;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

}  // namespace
}  // namespace subdiv::test
