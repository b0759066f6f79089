// subdiv refine streaming a job in chunks: the files are byte-identical to the unstreamed run's
// in every streaming format, the process's peak memory stays within the limit, and the progress
// line shows on a terminal only, with the totals from its first line to its last.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "cli/progress.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

namespace fs = std::filesystem;

// A chunk size no job here reaches: the job runs whole.
const std::string kWhole = "1099511627776";

// A closed circle of n points and an open zigzag, refined `levels` times by `scheme`.
std::string curves_spec(const std::string& scheme, int n, int levels) {
  std::ostringstream s;
  s.precision(17);
  s << R"({"scheme": )" << scheme << R"(, "levels": )" << levels
    << R"(, "curves": [{"closed": true, "points": [)";
  for (int i = 0; i < n; ++i)
    s << (i ? "," : "") << "[" << std::cos(0.1 * i) << "," << std::sin(0.13 * i) << "]";
  s << R"(]}, {"closed": false, "points": [)";
  for (int i = 0; i < n / 3; ++i) s << (i ? "," : "") << "[" << i << "," << (i % 2) << "]";
  s << "]}]}";
  return s.str();
}

std::vector<std::string> files_of(const fs::path& dir, const std::string& stem) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().rfind(stem, 0) == 0)
      names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

struct StreamCase {
  std::string name;
  std::string spec;
  std::string chunk_points;  // small enough to cut the job into chunks
};

void PrintTo(const StreamCase& c, std::ostream* out) { *out << c.name; }

class Streamed : public ::testing::TestWithParam<StreamCase> {};

TEST_P(Streamed, FilesAreIdenticalToTheWholeRun) {
  const StreamCase& c = GetParam();
  const fs::path dir = temp_dir();
  write_file(dir / "spec.json", c.spec);
  const CliResult plan = run_cli(
      {"refine", "spec.json", "-o", "x.npy", "--dry-run", "--chunk-points", c.chunk_points}, dir);
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_TRUE(HasSubstr(plan.out, "streamed: ")) << "the chunk size must force chunks";
  for (const std::string format : {"npy", "ply", "raw", "csv"}) {
    SCOPED_TRACE(format);
    const CliResult whole =
        run_cli({"refine", "spec.json", "-o", "whole." + format, "--chunk-points", kWhole}, dir);
    ASSERT_EQ(whole.exit_code, 0) << whole.err;
    const CliResult streamed = run_cli(
        {"refine", "spec.json", "-o", "part." + format, "--chunk-points", c.chunk_points}, dir);
    ASSERT_EQ(streamed.exit_code, 0) << streamed.err;
    EXPECT_EQ(streamed.err, "");  // no progress line in a pipe
    const std::vector<std::string> wholes = files_of(dir, "whole.");
    const std::vector<std::string> parts = files_of(dir, "part.");
    ASSERT_EQ(wholes.size(), parts.size());
    for (std::size_t i = 0; i < wholes.size(); ++i) {
      std::string a = read_file(dir / wholes[i]), b = read_file(dir / parts[i]);
      if (wholes[i].ends_with(".json")) {  // the raw sidecar names its own files
        for (std::string* text : {&a, &b})
          for (std::size_t at; (at = text->find("whole.")) != std::string::npos;)
            text->replace(at, 6, "part.");
      }
      EXPECT_GT(a.size(), wholes[i] == "whole." + format ? 1000u : 0u) << wholes[i];
      EXPECT_TRUE(a == b) << wholes[i] << " and " << parts[i] << " differ";
    }
    for (const auto& name : wholes) fs::remove(dir / name);
    for (const auto& name : parts) fs::remove(dir / name);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cli, Streamed,
    ::testing::Values(
        StreamCase{"cubic", curves_spec(R"({"type": "bspline", "degree": 3})", 300, 8), "20000"},
        StreamCase{"four_point", curves_spec(R"({"type": "four-point"})", 90, 10), "10000"},
        StreamCase{"sierpinski",
                   R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 9,
                       "pieces": [[[0,0],[1,0],[0.5,0.8]], [[2,0],[3,0],[2.5,-0.8]]]})",
                   "8000"},
        StreamCase{"bezier",
                   R"({"scheme": {"type": "bezier", "degree": 3}, "levels": 15,
                       "pieces": [[[0,0],[1,2],[2,-1],[3,0]]]})",
                   "8000"}),
    [](const auto& info) { return info.param.name; });

// A streamed job's peak resident memory, the whole process's (getrusage of the child), stays
// within 1.25 times --memory-limit from 128 MiB on: the plan counts the driver and the
// kernels' compile, and picks kernels whose compile leaves room (docs/memory.md). Without the
// validation layer, which users do not run, and with an empty shader cache, the dearest case.
TEST(StreamedMemory, ProcessPeakStaysWithinTheLimit) {
  const fs::path dir = temp_dir();
  // 25.6 M output points of a cubic B-spline (195 MiB of float32: 75000 closed points and
  // 25000 open ones, 8 levels), and 14.3 M of Sierpinski.
  write_file(dir / "curve.json", curves_spec(R"({"type": "bspline", "degree": 3})", 75000, 8));
  write_file(dir / "sierpinski.json",
             R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 14,
                 "pieces": [[[0,0],[1,0],[0.5,0.8]]]})");
  struct Case {
    std::string spec;
    long limit_mib;
    std::uint64_t bytes;  // of the .npy
  };
  const std::uint64_t curve_points = 75000 * 256 + (25000 * 256 - 3 * 255);
  for (const Case& c : {Case{"curve.json", 128, curve_points * 8 + 128},
                        Case{"curve.json", 256, curve_points * 8 + 128},
                        Case{"sierpinski.json", 128, 14'348'907 * 8 + 128}}) {
    const std::string limit = std::to_string(c.limit_mib) + "M";
    const fs::path cache = temp_dir();
    const CliResult run = run_cli({"refine", c.spec, "-o", "out.npy", "--memory-limit", limit}, dir,
                                  {"SUBDIV_VALIDATION=0", "XDG_CACHE_HOME=" + cache.string()});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(fs::file_size(dir / "out.npy"), c.bytes) << c.spec;
    std::printf("[ memory   ] %s at %s: peak RSS %ld KiB (allowed %ld)\n", c.spec.c_str(),
                limit.c_str(), run.peak_rss_kib, c.limit_mib * 1024 * 5 / 4);
    EXPECT_LE(run.peak_rss_kib, c.limit_mib * 1024 * 5 / 4) << c.spec << " at " << limit;
    // The plan's own figure for the process is near what it held (within a quarter).
    const CliResult plan =
        run_cli({"refine", c.spec, "-o", "out.npy", "--memory-limit", limit, "--dry-run"}, dir,
                {"SUBDIV_VALIDATION=0"});
    ASSERT_EQ(plan.exit_code, 0) << plan.err;
    const std::size_t at = plan.out.find("peak memory: ");
    ASSERT_NE(at, std::string::npos) << plan.out;
    const double planned_mib = std::stod(plan.out.substr(at + 13));
    EXPECT_TRUE(HasSubstr(plan.out.substr(at), " MiB for the whole process")) << plan.out;
    EXPECT_LE(planned_mib, static_cast<double>(c.limit_mib)) << plan.out;
    EXPECT_NEAR(planned_mib * 1024, static_cast<double>(run.peak_rss_kib),
                0.25 * static_cast<double>(run.peak_rss_kib))
        << plan.out;
  }
}

// A limit below what the process needs before any data is refused up front, with the figure;
// under a tight limit the plan takes the plain kernel, under a loose one the unrolled one.
// Without the validation layer, whose own memory the plan would count too.
TEST(StreamedMemory, KernelsFitTheLimitOrTheJobIsRefused) {
  const fs::path dir = temp_dir();
  const std::vector<std::string> env = {"SUBDIV_VALIDATION=0"};
  write_file(dir / "curve.json", curves_spec(R"({"type": "bspline", "degree": 3})", 75000, 8));
  const CliResult small =
      run_cli({"refine", "curve.json", "-o", "out.npy", "--memory-limit", "48M"}, dir, env);
  EXPECT_EQ(small.exit_code, 2) << small.err;
  EXPECT_TRUE(HasSubstr(small.err,
                        "the memory limit of 48.0 MiB does not hold the process: "
                        "before any data it needs "))
      << small.err;
  EXPECT_TRUE(HasSubstr(small.err, "compiling the plain kernel")) << small.err;
  EXPECT_TRUE(HasSubstr(small.err, "; the limit must be ")) << small.err;
  EXPECT_FALSE(fs::exists(dir / "out.npy"));
  const CliResult tight = run_cli(
      {"refine", "curve.json", "-o", "out.npy", "--memory-limit", "128M", "--dry-run"}, dir, env);
  ASSERT_EQ(tight.exit_code, 0) << tight.err;
  EXPECT_TRUE(HasSubstr(tight.out, "and compiling the plain kernel ")) << tight.out;
  const CliResult loose =
      run_cli({"refine", "curve.json", "-o", "out.npy", "--memory-limit", "2G", "--dry-run"}, dir);
  ASSERT_EQ(loose.exit_code, 0) << loose.err;
  EXPECT_TRUE(HasSubstr(loose.out, "and compiling the unrolled mask kernel ")) << loose.out;
}

// The lines a progress stream drew, without the escapes that start each.
std::vector<std::string> drawn_lines(const std::string& text) {
  std::vector<std::string> lines;
  const std::string start = "\r\033[K";
  for (std::size_t at = text.find(start); at != std::string::npos;) {
    const std::size_t next = text.find(start, at + start.size());
    const std::string line = text.substr(at + start.size(), next - at - start.size());
    if (!line.empty()) lines.push_back(line);
    at = next;
  }
  return lines;
}

// The progress line: on a terminal (util-linux `script` gives the program one) and only there,
// never with --quiet.
TEST(Progress, OnATerminalOnly) {
  const fs::path dir = temp_dir();
  write_file(dir / "spec.json", curves_spec(R"({"type": "bspline", "degree": 3})", 300, 12));
  const std::string command = std::string("SUBDIV_PROGRESS_AFTER=0 ") + SUBDIV_CLI +
                              " refine spec.json -o out.npy --chunk-points 50000";
  const fs::path log = dir / "terminal.txt";
  for (const bool quiet : {false, true}) {
    const std::string line = "cd '" + dir.string() + "' && script -qec '" + command +
                             (quiet ? " --quiet" : "") + "' /dev/null > '" + log.string() + "'";
    ASSERT_EQ(std::system(line.c_str()), 0) << line;
    const std::string shown = read_file(log);
    if (quiet) {
      EXPECT_EQ(shown, "");
    } else {
      EXPECT_TRUE(HasSubstr(shown, "subdiv: "));
      EXPECT_TRUE(HasSubstr(shown, " points/s"));
      EXPECT_TRUE(HasSubstr(shown, " left"));
      EXPECT_TRUE(HasSubstr(shown, "chunk "));
      EXPECT_TRUE(HasSubstr(shown, "\r\033[K"));  // erased at the end
      // The totals from the first line, and the last chunk on the last.
      const std::vector<std::string> lines = drawn_lines(shown);
      ASSERT_GE(lines.size(), 2u) << shown;
      EXPECT_TRUE(lines.front().starts_with("subdiv:   0%  chunk 0/")) << lines.front();
      EXPECT_FALSE(lines.front().starts_with("subdiv:   0%  chunk 0/0 ")) << lines.front();
      const std::string& last = lines.back();
      const std::size_t slash = last.find('/');
      ASSERT_NE(slash, std::string::npos) << last;
      const std::string done = last.substr(20, slash - 20);  // after "subdiv: 100%  chunk "
      EXPECT_TRUE(last.starts_with("subdiv: 100%  chunk " + done + "/" + done + "  ")) << last;
    }
  }
  // In a pipe, nothing.
  const CliResult piped =
      run_cli({"refine", "spec.json", "-o", "out.npy", "--chunk-points", "50000"}, dir,
              {"SUBDIV_PROGRESS_AFTER=0"});
  EXPECT_EQ(piped.exit_code, 0);
  EXPECT_EQ(piped.err, "");
}

// Takes a stream and keeps nothing.
class Discard : public ResultSink {
 public:
  void begin(const ResultLayout&) override {}
  void write(std::span<const double>) override {}
};

// A job streamed in 3 chunks: the first line knows there are 3 (it read "chunk 0/0" before the
// first chunk was done) and the last reads 3/3 (it read "100%  chunk 2/3": the last chunk's
// report came within 0.1 s of the previous line and was skipped).
TEST(Progress, FirstLineHasTheTotalsAndTheLastOneIsComplete) {
  std::vector<double> circle;
  for (int i = 0; i < 32; ++i) {
    circle.push_back(std::cos(0.2 * i));
    circle.push_back(std::sin(0.2 * i));
  }
  CurveBatch curves;
  curves.dim = 2;
  curves.add_curve(circle, true);
  RefinerOptions cpu;
  cpu.backend = Backend::Cpu;
  Refiner refiner(cpu);
  RefineOptions options;
  options.levels = 5;  // 1024 points
  options.max_chunk_points = 400;
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* out = ::open_memstream(&text, &size);
  ASSERT_NE(out, nullptr);
  StreamReport report;
  {
    host::Progress progress(out, true, 0.0);  // the first line at once
    Discard target;
    host::ProgressSink sink(target, progress);
    report = refiner.stream(MaskScheme::bspline(3), curves, options, sink);
    progress.finish();
  }
  std::fclose(out);
  const std::string shown(text, size);
  std::free(text);
  ASSERT_EQ(report.chunks, 3u);
  const std::vector<std::string> lines = drawn_lines(shown);
  ASSERT_GE(lines.size(), 2u) << shown;
  EXPECT_EQ(lines.front(), "subdiv:   0%  chunk 0/3  0 of 1.0 k points  0 points/s  ? left")
      << shown;
  EXPECT_TRUE(lines.back().starts_with("subdiv: 100%  chunk 3/3  1.0 k of 1.0 k points  "))
      << lines.back();
  EXPECT_EQ(shown.substr(shown.size() - 4), "\r\033[K");  // erased at the end
}

}  // namespace
}  // namespace subdiv::test
