// subdiv refine streaming a job in chunks: the files are byte-identical to the unstreamed run's
// in every streaming format, the process's peak memory stays near the limit, and the progress
// line shows on a terminal only, with the totals from its first line to its last.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "progress.hpp"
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
  std::string limit;
};

void PrintTo(const StreamCase& c, std::ostream* out) { *out << c.name; }

class Streamed : public ::testing::TestWithParam<StreamCase> {};

TEST_P(Streamed, FilesAreIdenticalToTheWholeRun) {
  const StreamCase& c = GetParam();
  const fs::path dir = temp_dir();
  write_file(dir / "spec.json", c.spec);
  const CliResult plan =
      run_cli({"refine", "spec.json", "-o", "x.npy", "--dry-run", "--memory-limit", c.limit}, dir);
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_TRUE(HasSubstr(plan.out, "streamed: ")) << "the limit must force chunks";
  for (const std::string format : {"npy", "ply", "raw", "csv"}) {
    SCOPED_TRACE(format);
    const CliResult whole =
        run_cli({"refine", "spec.json", "-o", "whole." + format, "--chunk-points", kWhole}, dir);
    ASSERT_EQ(whole.exit_code, 0) << whole.err;
    const CliResult streamed =
        run_cli({"refine", "spec.json", "-o", "part." + format, "--memory-limit", c.limit}, dir);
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
        StreamCase{"cubic", curves_spec(R"({"type": "bspline", "degree": 3})", 300, 8), "3M"},
        StreamCase{"four_point", curves_spec(R"({"type": "four-point"})", 90, 10), "2M"},
        StreamCase{"sierpinski",
                   R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 9,
                       "pieces": [[[0,0],[1,0],[0.5,0.8]], [[2,0],[3,0],[2.5,-0.8]]]})",
                   "2M"},
        StreamCase{"bezier",
                   R"({"scheme": {"type": "bezier", "degree": 3}, "levels": 15,
                       "pieces": [[[0,0],[1,2],[2,-1],[3,0]]]})",
                   "1M"}),
    [](const auto& info) { return info.param.name; });

// The peak resident memory of a streamed job, less that of a tiny job (the Vulkan loader, the
// driver, the compiled pipeline, the validation layer), stays within the limit (the plan keeps
// 1/8 of it and 4 MiB for the working memory its accounting does not see), plus 4 MiB for
// page granularity and run-to-run noise.
TEST(StreamedMemory, PeakResidentMemoryStaysNearTheLimit) {
  const fs::path dir = temp_dir();
  // 16.4 M output points (131 MB of float32): twice the limit's worth of results in doubles.
  write_file(dir / "big.json", curves_spec(R"({"type": "bspline", "degree": 3})", 1000, 14));
  write_file(dir / "tiny.json", curves_spec(R"({"type": "bspline", "degree": 3})", 1000, 1));
  // Both compile the unrolled kernel, so that the baseline holds what it costs.
  const std::vector<std::string> env = {"SUBDIV_UNROLL_FROM=0"};
  const CliResult tiny = run_cli({"refine", "tiny.json", "-o", "tiny.npy"}, dir, env);
  ASSERT_EQ(tiny.exit_code, 0) << tiny.err;
  for (const long limit_mib : {24L, 64L}) {
    // Chunks as large as the limit allows, not the default 2^20 points.
    const CliResult big = run_cli({"refine", "big.json", "-o", "big.npy", "--memory-limit",
                                   std::to_string(limit_mib) + "M", "--chunk-points", kWhole},
                                  dir, env);
    ASSERT_EQ(big.exit_code, 0) << big.err;
    ASSERT_GT(fs::file_size(dir / "big.npy"), 130'000'000u);
    const long over = big.peak_rss_kib - tiny.peak_rss_kib;
    const long allowed = (limit_mib + 4) * 1024;
    std::printf(
        "[ memory   ] limit %ld MiB: peak RSS %ld KiB, tiny job %ld KiB, over it %ld KiB "
        "(allowed %ld)\n",
        limit_mib, big.peak_rss_kib, tiny.peak_rss_kib, over, allowed);
    EXPECT_LE(over, allowed);
  }
  // Unstreamed, the same job holds its whole result: far more than either limit.
  const CliResult whole =
      run_cli({"refine", "big.json", "-o", "whole.npy", "--chunk-points", kWhole}, dir, env);
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_GT(whole.peak_rss_kib - tiny.peak_rss_kib, 200 * 1024);
  EXPECT_EQ(read_file(dir / "whole.npy"), read_file(dir / "big.npy"));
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
                              " refine spec.json -o out.npy --memory-limit 8M";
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
  const CliResult piped = run_cli({"refine", "spec.json", "-o", "out.npy", "--memory-limit", "8M"},
                                  dir, {"SUBDIV_PROGRESS_AFTER=0"});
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
  ::setenv("SUBDIV_PROGRESS_AFTER", "0", 1);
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
    host::Progress progress(out, true);
    Discard target;
    host::ProgressSink sink(target, progress);
    report = refiner.stream(MaskScheme::bspline(3), curves, options, sink);
    progress.finish();
  }
  std::fclose(out);
  const std::string shown(text, size);
  std::free(text);
  ::unsetenv("SUBDIV_PROGRESS_AFTER");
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
