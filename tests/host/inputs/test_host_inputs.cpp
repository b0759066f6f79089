// Inputs a fuzzing probe found mishandled: size estimates beyond 2^64, endless text inputs, and
// numbers too small for a double. Each test fails on the code before its fix.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>

#include "inputs/job.hpp"
#include "inputs/points_file.hpp"
#include "inputs/read_text.hpp"
#include "inputs/sizes.hpp"
#include "inputs/spec.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"
#include "test_support.hpp"

namespace subdiv::host {
namespace {

using subdiv::test::HasSubstr;
using subdiv::test::input_error;
using subdiv::test::temp_dir;
using subdiv::test::write_file;

constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();

TEST(SaturatingU64, RoundsDownAndSaturatesWithoutUndefinedBehaviour) {
  EXPECT_EQ(saturating_u64(0.0), 0u);
  EXPECT_EQ(saturating_u64(-0.0), 0u);
  EXPECT_EQ(saturating_u64(-5.0), 0u);
  EXPECT_EQ(saturating_u64(std::nan("")), 0u);
  EXPECT_EQ(saturating_u64(-HUGE_VAL), 0u);
  EXPECT_EQ(saturating_u64(2.9), 2u);
  EXPECT_EQ(saturating_u64(0x1p63), std::uint64_t{1} << 63);
  // The largest double below 2^64 converts exactly; 2^64 (the literal 18446744073709551615.0)
  // and beyond saturate.
  EXPECT_EQ(saturating_u64(0x1.fffffffffffffp63), kMax - 2047);
  EXPECT_EQ(saturating_u64(18446744073709551615.0), kMax);
  EXPECT_EQ(saturating_u64(1e30), kMax);
  EXPECT_EQ(saturating_u64(HUGE_VAL), kMax);
  EXPECT_EQ(saturating_u64(1e30, 1000), 1000u);
  EXPECT_EQ(saturating_u64(999.5, 1000), 999u);
  static_assert(saturating_u64(3.5) == 3);
}

// The issue's job: the stacked Sierpinski triangle at level 39 needs about 2^68 bytes, so the
// estimate turned into needed_bytes() was a cast of 2^64 (undefined; 2^63 on x86).
TEST(SaturatingU64, CheckSizeOfAJobBeyond2To64Bytes) {
  const Job job = parse_spec_text(
      R"({"scheme": {"type": "ifs", "preset": "sierpinski", "form": "stacked"}, "levels": 39,
          "pieces": [[[0,0],[1,0],[0.5,0.866]]]})",
      "s.json", temp_dir());
  ASSERT_GT(estimate_size(job, Precision::F32, Backend::Vulkan, false).bytes, 0x1p64);
  try {
    check_size(job, Precision::F32, Backend::Vulkan, false, 1u << 30, "--memory-limit 1G");
    FAIL() << "no error";
  } catch (const CapacityError& e) {
    EXPECT_EQ(e.needed_bytes(), kMax);
    EXPECT_TRUE(HasSubstr(e.what(),
                          "s.json: levels: the job needs about 281.2 EiB (level 39 has "
                          "12157665459056928768 points of 2 coordinates)"));
  }
}

// 16777216T is 2^64 bytes, the first size a uint64 cannot hold.
TEST(SaturatingU64, ParseSizeRefusesSizesFrom2To64) {
  EXPECT_EQ(parse_size("16777215T"), kMax - (std::uint64_t{1} << 40) + 1);
  EXPECT_EQ(input_error([] { parse_size("16777216T"); }),
            "--memory-limit: expected a size such as 1048576, 512K, 64M or 2G (powers of 1024), "
            "got '16777216T'");
}

// --- Text inputs are read with a bound -------------------------------------------------------

TEST(ReadText, RegularFileUpToTheBound) {
  const auto path = write_file(temp_dir() / "a.txt", std::string(1000, 'x'));
  EXPECT_EQ(read_text_file(path, "the spec", 1000).size(), 1000u);
  EXPECT_EQ(input_error([&] { read_text_file(path, "the spec", 999); }),
            path.string() +
                ": cannot read the spec: it holds more than 999 B, the most a text input may "
                "hold (give big data in .npy files)");
}

TEST(ReadText, EndlessDeviceIsRefusedAtTheBound) {
  EXPECT_EQ(input_error([] { read_text_file("/dev/zero", "the points file", 1 << 20); }),
            "/dev/zero: cannot read the points file: it holds more than 1.00 MiB, the most a text "
            "input may hold (give big data in .npy files)");
  EXPECT_EQ(kMaxTextBytes, std::uint64_t{256} << 20);
}

// A FIFO says no size: it is read as a stream to its end, as a process substitution is.
TEST(ReadText, FifoIsReadAsAStream) {
  const auto path = temp_dir() / "fifo";
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  const std::string text(200000, 'y');  // more than a pipe's buffer and the read buffer
  std::thread writer([&] {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
  });
  const std::string read = read_text_file(path, "the spec");
  writer.join();
  EXPECT_EQ(read, text);
}

TEST(ReadText, FifoLongerThanTheBoundIsRefused) {
  const auto path = temp_dir() / "fifo";
  ASSERT_EQ(::mkfifo(path.c_str(), 0600), 0);
  // The reader stops at the bound and closes its end: the writer then fails with EPIPE and
  // stops (SIGPIPE ignored meanwhile, so that it does not end the test).
  const auto previous = std::signal(SIGPIPE, SIG_IGN);
  std::thread writer([&] {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    const std::string block(4096, 'z');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
    }
    std::fclose(f);
  });
  const std::string message = input_error([&] { read_text_file(path, "the spec", 100000); });
  writer.join();
  std::signal(SIGPIPE, previous);
  EXPECT_EQ(message, path.string() +
                         ": cannot read the spec: it holds more than 97.7 KiB, the most a text "
                         "input may hold (give big data in .npy files)");
}

// --- Numbers too small for a double read as zero, in JSON and in points files alike ----------

TEST(Underflow, PointsFileReadsTinyNumbersAsSignedZero) {
  const PointsFile p = parse_points(
      "1e-400,1\n-1e-400 2\n0.001e-400,3\n1000e-330,4\n1e-99999999999999999999,5\n"
      "4.9e-324,6\n1e-310,7\n",
      "p.csv");
  ASSERT_EQ(p.dim, 2);
  ASSERT_EQ(p.coords.size(), 14u);
  EXPECT_EQ(p.coords[0], 0.0);
  EXPECT_FALSE(std::signbit(p.coords[0]));
  EXPECT_EQ(p.coords[2], 0.0);
  EXPECT_TRUE(std::signbit(p.coords[2]));
  EXPECT_EQ(p.coords[4], 0.0);
  EXPECT_EQ(p.coords[6], 0.0);
  EXPECT_EQ(p.coords[8], 0.0);
  EXPECT_EQ(p.coords[10], std::numeric_limits<double>::denorm_min());  // subnormals stay
  EXPECT_EQ(p.coords[12], 1e-310);
  EXPECT_EQ(p.coords[13], 7.0);
}

TEST(Underflow, PointsFileStillRefusesNumbersTooLarge) {
  for (const char* big : {"1e999", "-1e400", "0.01e311", "1e99999999999999999999"})
    EXPECT_EQ(input_error([&] { parse_points(std::string("1,") + big + "\n", "p.csv"); }),
              std::string("p.csv:1: coordinate 2: expected a finite number, got \"") + big + "\"")
        << big;
  // Text after an out-of-range number makes it no number at all (the first line: a header).
  EXPECT_EQ(input_error([] { parse_points("1,2\n1,1e999x\n", "p.csv"); }),
            "p.csv:2: coordinate 2: expected a number, got \"1e999x\"");
}

TEST(Underflow, InlineAndPointsFileGiveTheSameNumbers) {
  const auto dir = temp_dir();
  write_file(dir / "p.csv", "1e-400,-1e-400\n1e-310,2\n3,4\n5,6\n");
  const char* const scheme = R"({"scheme": {"type": "bspline", "degree": 1}, "levels": 1, )";
  const Job from_file = parse_spec_text(
      std::string(scheme) + R"("curves": [{"points_file": "p.csv"}]})", "s.json", dir);
  const Job inline_points = parse_spec_text(
      std::string(scheme) + R"("curves": [{"points": [[1e-400,-1e-400],[1e-310,2],[3,4],[5,6]]}]})",
      "s.json", dir);
  ASSERT_EQ(from_file.as<CurveJob>().batch.coords.size(), 8u);
  EXPECT_EQ(from_file.as<CurveJob>().batch.coords, inline_points.as<CurveJob>().batch.coords);
  for (std::size_t i = 0; i < 8; ++i)
    EXPECT_EQ(std::signbit(from_file.as<CurveJob>().batch.coords[i]),
              std::signbit(inline_points.as<CurveJob>().batch.coords[i]))
        << i;
  EXPECT_TRUE(std::signbit(from_file.as<CurveJob>().batch.coords[1]));
  EXPECT_EQ(from_file.as<CurveJob>().batch.coords[2], 1e-310);
}

}  // namespace
}  // namespace subdiv::host
