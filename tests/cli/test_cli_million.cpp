// A batch of a million curves (mixed lengths, open and closed) read from .npy data files,
// refined by the CLI on the GPU, written as .npy and checked against the CPU reference.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "inputs/npy_reader.hpp"
#include "outputs/npy_writer.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/tolerance.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

void write_npy(const std::filesystem::path& path, host::NpyType type,
               const std::vector<std::uint64_t>& shape, auto&& values) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  host::NpyWriter writer(file, type, shape, path.string());
  writer.write(std::span(values));
  writer.finish();
  ASSERT_EQ(std::fclose(file), 0);
}

TEST(CliMillion, AMillionCurvesFromNpyMatchTheReference) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  constexpr int kCurves = 1000000;
  const CurveBatch input = random_curves(rng, 2, kCurves, 4, 12, 0.4, 0.0, 10.0);

  const std::filesystem::path dir = temp_dir();
  write_npy(dir / "p.npy", host::NpyType::F8, {input.point_count(), 2}, input.coords);
  write_npy(dir / "o.npy", host::NpyType::I8, {input.offsets.size()}, input.offsets);
  write_npy(dir / "c.npy", host::NpyType::U1, {input.closed.size()}, input.closed);
  write_file(dir / "spec.json",
             R"({"scheme": {"type": "bspline", "degree": 3}, "levels": 2,
                 "batch": {"points": "p.npy", "offsets": "o.npy", "closed": "c.npy"}})");

  const CliResult r = run_cli({"refine", "spec.json", "-o", "out.npy"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const host::NpyPoints points = host::read_points(dir / "out.npy");
  const std::vector<std::size_t> offsets = host::read_offsets(dir / "out.offsets.npy");

  const CurveBatch expected = reference::refine_curves(MaskScheme::bspline(3), input, 2)[0];
  ASSERT_EQ(offsets, expected.offsets);
  ASSERT_EQ(points.cols, 2);
  EXPECT_LE(max_abs_diff(points.values, expected.coords),
            tolerance(Precision::F32, 2, 1.0, max_abs(input.coords)));
}

}  // namespace
}  // namespace subdiv::test
