// The Vulkan IFS kernel against the CPU reference: built-in and random schemes, batches,
// dimensions 1-4, every split, both precisions.
#include <gtest/gtest.h>

#include <cstdlib>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/tolerance.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

struct IfsCase {
  IfsScheme scheme;
  int levels;
};

// A random affine scheme: m maps of r x r with rows of random weights normalised to sum 1.
IfsScheme random_scheme(std::mt19937_64& rng, int r, int m) {
  std::uniform_real_distribution<double> weight(0.0, 1.0);
  std::vector<std::vector<double>> maps(static_cast<std::size_t>(m));
  for (auto& matrix : maps) {
    for (int i = 0; i < r; ++i) {
      std::vector<double> row(static_cast<std::size_t>(r));
      double sum = 0;
      for (double& w : row) sum += (w = weight(rng));
      for (double w : row) matrix.push_back(w / sum);
    }
  }
  return IfsScheme::from_matrices(r, maps, 1.0, "random");
}

std::vector<IfsCase> ifs_cases(std::mt19937_64& rng) {
  return {
      {IfsScheme::sierpinski(), 6},       {IfsScheme::four_thirds(true), 5},
      {IfsScheme::four_thirds(false), 5}, {IfsScheme::bezier(3), 7},
      {IfsScheme::bezier(2, 0.3), 6},     {IfsScheme::bezier(15), 4},
      {random_scheme(rng, 16, 2), 3},     {random_scheme(rng, 2, 5), 4},
      {IfsScheme::sierpinski(), 0},
  };
}

class GpuIfs : public GpuTest, public ::testing::WithParamInterface<Precision> {};

TEST_P(GpuIfs, RandomPiecesMatchReference) {
  const Precision precision = GetParam();
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  int dim = 1;
  for (const IfsCase& c : ifs_cases(rng)) {
    for (double centre : {0.0, -2.0e3}) {
      dim = dim % 4 + 1;
      SCOPED_TRACE(c.scheme.name + ", dim " + std::to_string(dim) + ", centre " +
                   std::to_string(centre));
      const PieceBatch input = random_pieces(rng, dim, c.scheme.tuple_size, 3 + dim, centre, 1.0);
      RefineOptions options;
      options.levels = c.levels;
      options.precision = precision;
      options.all_levels = true;
      const PieceResult result = gpu().refine(c.scheme, input, options);
      const auto cpu = reference::refine_pieces(c.scheme, input, c.levels, true);
      ASSERT_EQ(result.levels.size(), cpu.size());
      for (std::size_t l = 0; l < cpu.size(); ++l) {
        ASSERT_EQ(result.levels[l].piece_count(), cpu[l].piece_count()) << "level " << l;
        const double tol =
            tolerance(precision, static_cast<int>(l), c.scheme.growth(), max_abs(input.coords));
        EXPECT_LE(max_abs_diff(result.levels[l].coords, cpu[l].coords), tol) << "level " << l;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Precisions, GpuIfs, ::testing::Values(Precision::F32, Precision::F64),
                         [](const auto& info) {
                           return info.param == Precision::F32 ? "f32" : "f64";
                         });

TEST_F(GpuTest, IfsStackedAndMatrixFormsAgreeExactly) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const PieceBatch input = random_pieces(rng, 2, 3, 10);
  RefineOptions options;
  options.levels = 5;
  const PieceResult stacked = gpu().refine(IfsScheme::four_thirds(true), input, options);
  const PieceResult matrix = gpu().refine(IfsScheme::four_thirds(false), input, options);
  EXPECT_EQ(stacked.last().coords, matrix.last().coords);
}

TEST_F(GpuTest, IfsSplitLevelsAreIdenticalToUnsplit) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const PieceBatch input = random_pieces(rng, 3, 3, 7);
  RefineOptions options;
  options.levels = 6;
  options.all_levels = true;
  const PieceResult whole = gpu().refine(IfsScheme::sierpinski(), input, options);
  for (const auto& [range, groups] : {std::pair{"2000", "65535"}, std::pair{"1G", "2"}}) {
    SCOPED_TRACE(std::string("storage range ") + range + ", workgroups " + groups);
    ScopedEnv r("SUBDIV_MAX_STORAGE_RANGE", range);
    ScopedEnv g("SUBDIV_MAX_WORKGROUP_COUNT", groups);
    const PieceResult split = gpu().refine(IfsScheme::sierpinski(), input, options);
    for (std::size_t l = 0; l < whole.levels.size(); ++l)
      EXPECT_EQ(split.levels[l].coords, whole.levels[l].coords) << "level " << l;
  }
}

TEST_F(GpuTest, IfsOutputTooLargeIsRefusedWithTheSizeItNeeds) {
  PieceBatch input;
  input.coords = {0, 0, 1, 0, 0.5, 0.8};
  RefineOptions options;
  options.levels = 30;  // 3^30 triangles
  try {
    gpu().refine(IfsScheme::sierpinski(), input, options);
    FAIL() << "expected a CapacityError";
  } catch (const CapacityError& e) {
    EXPECT_GT(e.needed_bytes(), std::uint64_t{1} << 40);
  }
}

// The indexed mesh holds each parent's distinct new points once (the matrix form's identical
// rows are one point); indexing it gives back the pieces refine() returns, bit for bit (the
// same sums), and the reference's within tolerance.
TEST_F(GpuTest, IfsIndexedMeshIndexesThePieces) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  RefinerOptions cpu_options;
  cpu_options.backend = Backend::Cpu;
  // Distinct rows: the triangle's 3 corners and 3 midpoints; the four maps' 9 in either form;
  // the cubic halves share the curve's point at 1/2.
  for (const auto& [scheme, distinct] :
       {std::pair{IfsScheme::four_thirds(true), 9}, std::pair{IfsScheme::sierpinski(), 6},
        std::pair{IfsScheme::four_thirds(false), 9}, std::pair{IfsScheme::bezier(3), 7}})
    for (const int dim : {1, 2, 3}) {
      SCOPED_TRACE(scheme.name + ", dim " + std::to_string(dim));
      const PieceBatch input = random_pieces(rng, dim, scheme.tuple_size, 3, 0.5, 2.0);
      RefineOptions options;
      options.levels = 1 + static_cast<int>(rng() % 5);
      // Level by level, as the mesh is made (fused pairs of levels round differently).
      ScopedEnv unfused("SUBDIV_FUSE_IFS", "0");
      Refiner cpu(cpu_options);  // a Refiner reads the settings when it is made
      const PieceBatch pieces = gpu().refine(scheme, input, options).last();
      const IndexedPieces mesh = gpu().refine_indexed(scheme, input, options);
      ASSERT_EQ(mesh.rows, distinct);
      ASSERT_EQ(mesh.piece_count(), pieces.piece_count());
      const auto r = static_cast<std::size_t>(scheme.tuple_size);
      const auto d = static_cast<std::size_t>(dim);
      std::size_t differing = 0;
      for (std::size_t t = 0; t < pieces.piece_count(); ++t)
        for (int v = 0; v < scheme.tuple_size; ++v)
          for (std::size_t c = 0; c < d; ++c)
            differing += pieces.coords[(t * r + static_cast<std::size_t>(v)) * d + c] !=
                         mesh.coords[mesh.vertex(t, v) * d + c];
      EXPECT_EQ(differing, 0u);
      EXPECT_EQ(mesh.pieces().coords, pieces.coords);  // the same look-up, spelt out
      const PieceBatch reference = reference::refine_pieces(scheme, input, options.levels).back();
      EXPECT_LE(max_abs_diff(mesh.pieces().coords, reference.coords),
                tolerance(Precision::F32, options.levels, scheme.growth(), max_abs(input.coords)));
      const IndexedPieces on_cpu = cpu.refine_indexed(scheme, input, options);
      EXPECT_EQ(on_cpu.rows, distinct);
      EXPECT_EQ(on_cpu.maps, mesh.maps);
      EXPECT_EQ(on_cpu.pieces().coords, reference.coords);
    }
  // Fused: the last level from two levels up, with the two-level scheme, on both backends.
  {
    ScopedEnv fused("SUBDIV_FUSE_IFS", "1");
    Refiner fused_cpu(cpu_options);  // a Refiner reads the settings when it is made
    const PieceBatch input = random_pieces(rng, 2, 3, 2, 0.0, 1.0);
    RefineOptions options;
    options.levels = 4;
    const IfsScheme scheme = IfsScheme::four_thirds(true);
    const IndexedPieces mesh = gpu().refine_indexed(scheme, input, options);
    const IndexedPieces on_cpu = fused_cpu.refine_indexed(scheme, input, options);
    EXPECT_EQ(mesh.maps.size(), 16u);  // m^2
    EXPECT_EQ(mesh.rows, scheme.two_levels().row_count());
    EXPECT_LT(mesh.rows, 4 * 9);  // fewer points than the children's 9 each
    EXPECT_EQ(mesh.maps, on_cpu.maps);
    EXPECT_LE(max_abs_diff(mesh.coords, on_cpu.coords),
              tolerance(Precision::F32, options.levels, scheme.growth(), max_abs(input.coords)));
    const PieceBatch pieces = reference::refine_pieces(scheme, input, options.levels).back();
    ASSERT_EQ(mesh.piece_count(), pieces.piece_count());
    double worst = 0;
    for (std::size_t t = 0; t < pieces.piece_count(); ++t)
      for (int v = 0; v < 3; ++v)
        for (std::size_t c = 0; c < 2; ++c)
          worst = std::max(worst,
                           std::abs(pieces.coords[(t * 3 + static_cast<std::size_t>(v)) * 2 + c] -
                                    mesh.coords[mesh.vertex(t, v) * 2 + c]));
    EXPECT_LE(worst,
              tolerance(Precision::F32, options.levels, scheme.growth(), max_abs(input.coords)));
  }
  // Split bindings and dispatches give the same mesh.
  {
    const PieceBatch input = random_pieces(rng, 2, 3, 5, 0.0, 1.0);
    RefineOptions options;
    options.levels = 5;
    const IndexedPieces whole = gpu().refine_indexed(IfsScheme::four_thirds(true), input, options);
    ScopedEnv range("SUBDIV_MAX_STORAGE_RANGE", "2000");
    ScopedEnv groups("SUBDIV_MAX_WORKGROUP_COUNT", "2");
    EXPECT_EQ(gpu().refine_indexed(IfsScheme::four_thirds(true), input, options).coords,
              whole.coords);
  }
  // The four maps with thirds: 9 points per parent instead of 12.
  PieceBatch tri;
  tri.coords = {0, 0, 1, 0, 0.5, 0.8};
  RefineOptions options;
  options.levels = 3;
  {
    ScopedEnv unfused("SUBDIV_FUSE_IFS", "0");
    EXPECT_EQ(gpu().refine_indexed(IfsScheme::four_thirds(true), tri, options).coords.size(),
              16u * 9 * 2);
    // The matrix form's 12 rows hold 9 distinct points too; Sierpinski's 9 rows hold 6.
    EXPECT_EQ(gpu().refine_indexed(IfsScheme::four_thirds(false), tri, options).coords.size(),
              16u * 9 * 2);
    EXPECT_EQ(gpu().refine_indexed(IfsScheme::sierpinski(), tri, options).coords.size(),
              9u * 6 * 2);
  }
  // Fused, the last level's points per piece of level 1: fewer still than 9 per parent.
  ScopedEnv fused("SUBDIV_FUSE_IFS", "1");
  const auto two_rows =
      static_cast<std::size_t>(IfsScheme::four_thirds(true).two_levels().row_count());
  EXPECT_EQ(gpu().refine_indexed(IfsScheme::four_thirds(true), tri, options).coords.size(),
            4u * two_rows * 2);
  EXPECT_LT(4u * two_rows, 16u * 9);
}

TEST_F(GpuTest, IfsIndexedMeshRefusesWhatItCannotDo) {
  PieceBatch input;
  input.tuple_size = 16;
  input.coords = std::vector<double>(32, 1.0);
  RefineOptions options;
  options.levels = 2;
  EXPECT_TRUE(
      HasSubstr(input_error([&] { gpu().refine_indexed(IfsScheme::bezier(15), input, options); }),
                "too large for the unrolled kernel"));
  options.levels = 0;
  PieceBatch tri;
  tri.coords = {0, 0, 1, 0, 0.5, 0.8};
  EXPECT_TRUE(
      HasSubstr(input_error([&] { gpu().refine_indexed(IfsScheme::sierpinski(), tri, options); }),
                "levels >= 1"));
  options.levels = 2;
  options.indexed = true;
  EXPECT_TRUE(HasSubstr(input_error([&] { gpu().refine(IfsScheme::sierpinski(), tri, options); }),
                        "refine_indexed"));
}

TEST_F(GpuTest, IfsTupleSizeMismatchIsRefused) {
  PieceBatch input;
  input.tuple_size = 4;
  input.coords = std::vector<double>(8, 0.0);
  EXPECT_THROW(gpu().refine(IfsScheme::sierpinski(), input, {}), InputError);
}

}  // namespace
}  // namespace subdiv::test
