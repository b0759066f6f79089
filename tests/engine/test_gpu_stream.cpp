// Streaming: a job cut into chunks delivers exactly what the whole job computes, bit for bit, on
// the GPU and on the CPU reference; jobs too large for a buffer or an allocation still run.
#include <gtest/gtest.h>

#include <cstring>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/tolerance.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

// Collects what a stream delivers, checking the sink contract on the way.
class Collect : public ResultSink {
 public:
  void begin(const ResultLayout& l) override {
    EXPECT_FALSE(begun);
    begun = true;
    layout = l;
  }
  void write(std::span<const double> part) override {
    EXPECT_TRUE(begun);
    EXPECT_EQ(part.size() % static_cast<std::size_t>(layout.dim), 0u);
    ++writes;
    coords.insert(coords.end(), part.begin(), part.end());
  }
  bool begun = false;
  int writes = 0;
  ResultLayout layout;
  std::vector<double> coords;
};

// Bit-for-bit equality of two coordinate arrays, naming the first difference.
::testing::AssertionResult Identical(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size())
    return ::testing::AssertionFailure() << a.size() << " values against " << b.size();
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0)
      return ::testing::AssertionFailure() << "value " << i << ": " << a[i] << " against " << b[i];
  return ::testing::AssertionSuccess();
}

struct CurveCase {
  MaskScheme scheme;
  int dim;
  int levels;
};

std::vector<CurveCase> curve_cases() {
  return {{MaskScheme::bspline(1), 1, 5},
          {MaskScheme::bspline(2), 2, 6},
          {MaskScheme::bspline(3), 2, 7},
          {MaskScheme::bspline(3), 3, 4},
          {MaskScheme::bspline(5), 4, 5},
          {MaskScheme::four_point(), 2, 6},
          {MaskScheme::from_coefficients({1, 2, 2, 2, 1}, 4, "custom"), 3, 5}};
}

// A mixed batch: long curves that need windows, short ones grouped, open and closed, and the
// edge sizes (the shortest open curve, one-point and two-point closed curves).
CurveBatch mixed_batch(std::mt19937_64& rng, const CurveCase& c) {
  CurveBatch batch = random_curves(rng, c.dim, 12, c.scheme.support() - 1, 60, 0.5, 3.0, 2.0);
  const CurveBatch long_ones = random_curves(rng, c.dim, 3, 700, 1500, 0.5, -1.0, 5.0);
  for (std::size_t i = 0; i < long_ones.curve_count(); ++i)
    batch.add_curve(long_ones.curve(i), long_ones.closed[i] != 0);
  batch.add_curve(std::vector<double>(static_cast<std::size_t>(c.dim), 0.25), true);
  batch.add_curve(std::vector<double>(2 * static_cast<std::size_t>(c.dim), 0.5), true);
  batch.add_curve(
      std::vector<double>(static_cast<std::size_t>((c.scheme.support() - 1) * c.dim), -0.5), false);
  return batch;
}

void expect_stream_equals_whole(Refiner& refiner, const char* backend) {
  for (const CurveCase& c : curve_cases())
    for (const std::uint64_t chunk : {std::uint64_t{700}, std::uint64_t{5000}}) {
      const std::uint64_t seed = fresh_seed();
      SCOPED_TRACE(seed_note(seed) + ", " + backend + ", " + c.scheme.name + ", dim " +
                   std::to_string(c.dim) + ", levels " + std::to_string(c.levels) + ", chunks of " +
                   std::to_string(chunk));
      std::mt19937_64 rng(seed);
      const CurveBatch input = mixed_batch(rng, c);
      RefineOptions options;
      options.levels = c.levels;
      CurveResult whole;
      Collect sink;
      StreamReport report;
      try {  // an exception fails the test with the seed in the trace
        whole = refiner.refine(c.scheme, input, options);
        options.max_chunk_points = chunk;
        report = refiner.stream(c.scheme, input, options, sink);
      } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
        continue;
      }
      EXPECT_GT(report.chunks, 3u);
      EXPECT_LE(report.peak_chunk_points, chunk);
      EXPECT_EQ(sink.layout.dim, c.dim);
      EXPECT_EQ(sink.layout.offsets, std::vector<std::uint64_t>(whole.last().offsets.begin(),
                                                                whole.last().offsets.end()));
      EXPECT_EQ(sink.layout.points, whole.last().point_count());
      EXPECT_TRUE(Identical(sink.coords, whole.last().coords));
    }
}

class GpuStream : public GpuTest {};

TEST_F(GpuStream, CurvesInChunksAreBitIdentical) {
  // Both kernels: the plain one (small jobs) and the unrolled one.
  for (const char* unroll_from : {"1000000000", "0"}) {
    ScopedEnv unroll("SUBDIV_UNROLL_FROM", unroll_from);
    expect_stream_equals_whole(gpu(), "vulkan");
  }
}

TEST(CpuStream, CurvesInChunksAreBitIdentical) {
  RefinerOptions cpu;
  cpu.backend = Backend::Cpu;
  Refiner refiner(cpu);
  expect_stream_equals_whole(refiner, "cpu");
}

TEST_F(GpuStream, DeepLevelsOfATinyClosedCurveSplitFirst) {
  // A closed curve of 3 points at 16 levels in chunks of 4096 outputs: refined whole up to a
  // split level, then windows that wrap around the curve (3 * 2^16 outputs in all).
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  CurveBatch input = random_curves(rng, 2, 1, 3, 3, 1.0);
  for (const MaskScheme& scheme : {MaskScheme::bspline(3), MaskScheme::four_point()}) {
    RefineOptions options;
    options.levels = 16;
    const CurveResult whole = gpu().refine(scheme, input, options);
    options.max_chunk_points = 4096;
    Collect sink;
    const StreamReport report = gpu().stream(scheme, input, options, sink);
    EXPECT_GT(report.split_level, 0);
    EXPECT_GE(report.chunks, 48u);
    EXPECT_TRUE(Identical(sink.coords, whole.last().coords)) << scheme.name;
  }
}

TEST_F(GpuStream, PiecesInChunksAreBitIdentical) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  struct Case {
    IfsScheme scheme;
    int dim;
    int levels;
  };
  const std::vector<Case> cases = {{IfsScheme::sierpinski(), 2, 7},
                                   {IfsScheme::four_thirds(true), 3, 5},
                                   {IfsScheme::four_thirds(false), 2, 5},
                                   {IfsScheme::bezier(3), 2, 9},
                                   {IfsScheme::bezier(6), 4, 9}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.scheme.name);
    const PieceBatch input = random_pieces(rng, c.dim, c.scheme.tuple_size, 5, 1.0, 3.0);
    RefineOptions options;
    options.levels = c.levels;
    const PieceResult whole = gpu().refine(c.scheme, input, options);
    options.max_chunk_points = 3000;
    Collect sink;
    const StreamReport report = gpu().stream(c.scheme, input, options, sink);
    EXPECT_GT(report.chunks, 3u);
    EXPECT_EQ(sink.layout.pieces, whole.last().piece_count());
    EXPECT_EQ(sink.layout.roots, 5u);
    EXPECT_TRUE(Identical(sink.coords, whole.last().coords));
  }
}

TEST_F(GpuStream, ALevelBeyondOneAllocationIsStreamed) {
  // A level of 3.1 MiB where one allocation may hold 1 MiB: refine() cannot hold it in one
  // buffer, so it refines in chunks; the result matches the unsplit run bit for bit and the
  // reference within the float32 tolerance.
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const CurveBatch input = random_curves(rng, 2, 3, 2000, 3000, 0.5, 0.0, 1.0);
  const MaskScheme scheme = MaskScheme::bspline(3);
  RefineOptions options;
  options.levels = 7;
  const CurveResult unsplit = gpu().refine(scheme, input, options);
  ASSERT_GT(unsplit.last().coords.size() * 4, 3u << 20);
  CurveResult split;
  {
    ScopedEnv allocation("SUBDIV_MAX_ALLOCATION", "1M");
    RefinerOptions validated;
    validated.validation = true;
    Refiner limited(validated);
    EXPECT_THROW(limited.prepare(scheme, input, options), CapacityError);
    split = limited.refine(scheme, input, options);
    EXPECT_EQ(limited.validation_report().errors, 0);
  }
  EXPECT_TRUE(Identical(split.last().coords, unsplit.last().coords));
  EXPECT_EQ(split.last().offsets, unsplit.last().offsets);
  EXPECT_EQ(split.last().closed, input.closed);
  const CurveBatch reference = reference::refine_curves(scheme, input, options.levels).back();
  EXPECT_LE(max_abs_diff(split.last().coords, reference.coords),
            tolerance(Precision::F32, options.levels, scheme.growth(), max_abs(input.coords)));
}

TEST_F(GpuStream, AMemoryLimitTooSmallFailsUpFront) {
  const MaskScheme scheme = MaskScheme::bspline(3);
  CurveBatch input;
  input.dim = 2;
  input.add_curve(std::vector<double>(20000, 1.0), false);
  RefineOptions options;
  options.levels = 3;
  options.memory_limit = 100000;  // less than the input itself
  Collect sink;
  try {
    gpu().stream(scheme, input, options, sink);
    ADD_FAILURE() << "no CapacityError";
  } catch (const CapacityError& e) {
    EXPECT_TRUE(HasSubstr(e.what(), "does not fit in"));
  }
  EXPECT_FALSE(sink.begun);
}

TEST_F(GpuStream, ASinkErrorStopsTheJob) {
  class Failing : public ResultSink {
   public:
    void begin(const ResultLayout&) override {}
    void write(std::span<const double>) override {
      if (++writes == 2) throw std::runtime_error("disk full");
    }
    int writes = 0;
  } sink;
  CurveBatch input;
  input.dim = 1;
  input.add_curve(std::vector<double>(5000, 1.0), true);
  RefineOptions options;
  options.levels = 4;
  options.max_chunk_points = 2000;
  EXPECT_THROW(gpu().stream(MaskScheme::bspline(2), input, options, sink), std::runtime_error);
  EXPECT_EQ(sink.writes, 2);
}

}  // namespace
}  // namespace subdiv::test
