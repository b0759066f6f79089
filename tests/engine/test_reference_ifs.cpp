// The CPU reference for tuple IFS, checked against docs/conventions.md: the order of the pieces
// (base-m digits = the maps applied, first level most significant), the area laws of the seed
// fractals, the stacked and matrix forms of the four-thirds maps, Bezier subdivision reproducing
// the curve, self-similarity, and the validation errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/scheme.hpp"
#include "test_support.hpp"

namespace subdiv {
namespace {

using test::HasSubstr;
using test::input_error;

using reference::ifs_level;
using reference::refine_pieces;

long long power(long long base, int e) {
  long long value = 1;
  for (int i = 0; i < e; ++i) value *= base;
  return value;
}

// M * T for an r x r matrix and a piece of r points in `dim` dimensions: written here, apart
// from the reference, from the definition "row v of M gives the combination that becomes v".
std::vector<double> apply(const std::vector<double>& M, const std::vector<double>& piece, int r,
                          int dim) {
  std::vector<double> out(static_cast<std::size_t>(r) * dim, 0.0);
  for (int v = 0; v < r; ++v)
    for (int i = 0; i < r; ++i)
      for (int c = 0; c < dim; ++c) out[v * dim + c] += M[v * r + i] * piece[i * dim + c];
  return out;
}

std::vector<double> piece_of(const PieceBatch& batch, std::size_t t) {
  const auto s = batch.piece(t);
  return {s.begin(), s.end()};
}

// --- The shared inputs -------------------------------------------------------------------------

struct IfsCase {
  std::string name;
  IfsScheme scheme;
  int dim;
};

void PrintTo(const IfsCase& c, std::ostream* os) { *os << c.name; }

std::vector<IfsCase> ifs_cases() {
  return {
      {"sierpinski_dim2", IfsScheme::sierpinski(), 2},
      {"four_thirds_stacked_dim2", IfsScheme::four_thirds(true), 2},
      {"four_thirds_matrices_dim3", IfsScheme::four_thirds(false), 3},
      {"bezier3_dim2", IfsScheme::bezier(3), 2},
      {"bezier5_split03_dim4", IfsScheme::bezier(5, 0.3), 4},
      // A stacked scheme whose maps reuse rows out of order and repeat one: r = 2, m = 3, dim 1.
      {"stacked_shuffled_dim1",
       IfsScheme::from_stacked(2, {4, 0, 1, 3, 2, 2, 0, 4}, {{3, 1}, {2, 2}, {0, 2}}, 4.0), 1},
  };
}

class IfsInvariants : public ::testing::TestWithParam<IfsCase> {
 protected:
  void SetUp() override {
    seed_ = test::fresh_seed();
    rng_.seed(seed_);
  }
  PieceBatch roots(int count) {
    return test::random_pieces(rng_, GetParam().dim, GetParam().scheme.tuple_size, count, 2.0, 3.0);
  }
  std::uint64_t seed_ = 0;
  std::mt19937_64 rng_;
};

// (1) m^L pieces per root, and leaf (j_1 ... j_L) = M_{j_L} ... M_{j_1} T_root.
TEST_P(IfsInvariants, CountsAndDigitOrder) {
  SCOPED_TRACE(test::seed_note(seed_));
  const IfsScheme& scheme = GetParam().scheme;
  const int r = scheme.tuple_size, dim = GetParam().dim, m = scheme.map_count();
  const int root_count = 3;
  const PieceBatch input = roots(root_count);
  const int max_level = 5;
  const std::vector<PieceBatch> levels = refine_pieces(scheme, input, max_level, true);
  ASSERT_EQ(levels.size(), static_cast<std::size_t>(max_level + 1));
  std::uniform_int_distribution<int> digit(0, m - 1), root(0, root_count - 1);
  for (int L = 0; L <= max_level; ++L) {
    SCOPED_TRACE("level " + std::to_string(L));
    EXPECT_EQ(levels[L].dim, dim);
    EXPECT_EQ(levels[L].tuple_size, r);
    ASSERT_EQ(levels[L].piece_count(), static_cast<std::size_t>(root_count * power(m, L)));
    for (int trial = 0; trial < 25; ++trial) {
      const int t = root(rng_);
      std::vector<double> expected = piece_of(input, t);
      long long index = t;
      std::string digits;
      for (int l = 0; l < L; ++l) {
        const int j = digit(rng_);
        expected = apply(scheme.matrix(j), expected, r, dim);  // the first digit acts first
        index = index * m + j;
        digits += std::to_string(j);
      }
      EXPECT_LE(test::max_abs_diff(piece_of(levels[L], index), expected), 1e-12 * 5.0)
          << "root " << t << " digits " << digits;
    }
  }
}

// (5) Self-similarity: level L+1 is level L of the level-1 pieces (in order), and level 1 of
// the level-L pieces. Same operations in the same order, so bit for bit.
TEST_P(IfsInvariants, SelfSimilarity) {
  SCOPED_TRACE(test::seed_note(seed_));
  const IfsScheme& scheme = GetParam().scheme;
  const PieceBatch input = roots(2);
  const std::vector<PieceBatch> levels = refine_pieces(scheme, input, 5, true);
  for (int L = 0; L < 5; ++L) {
    EXPECT_EQ(refine_pieces(scheme, levels[1], L).back().coords, levels[L + 1].coords) << L;
    EXPECT_EQ(ifs_level(scheme, levels[L].coords, GetParam().dim), levels[L + 1].coords) << L;
  }
  // And without all_levels only the last comes back.
  const std::vector<PieceBatch> last = refine_pieces(scheme, input, 5);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last[0].coords, levels[5].coords);
}

TEST_P(IfsInvariants, ZeroLevelsReturnsTheInput) {
  const PieceBatch input = roots(4);
  for (bool all : {false, true}) {
    const std::vector<PieceBatch> out = refine_pieces(GetParam().scheme, input, 0, all);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].coords, input.coords);
  }
}

INSTANTIATE_TEST_SUITE_P(Table, IfsInvariants, ::testing::ValuesIn(ifs_cases()),
                         [](const ::testing::TestParamInfo<IfsCase>& info) {
                           return info.param.name;
                         });

// --- (2) Areas ---------------------------------------------------------------------------------

double triangle_area(const std::vector<double>& p, std::size_t offset) {
  const double ax = p[offset + 0], ay = p[offset + 1];
  const double bx = p[offset + 2], by = p[offset + 3];
  const double cx = p[offset + 4], cy = p[offset + 5];
  return std::abs((bx - ax) * (cy - ay) - (cx - ax) * (by - ay)) / 2;
}

double total_area(const PieceBatch& batch) {
  double area = 0;
  for (std::size_t t = 0; t < batch.piece_count(); ++t) area += triangle_area(batch.coords, t * 6);
  return area;
}

double det3(const std::vector<double>& M) {
  return M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) +
         M[2] * (M[3] * M[7] - M[4] * M[6]);
}

TEST(IfsAreas, SierpinskiAndFourThirdsShrinkByTheirRatio) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  struct Case {
    IfsScheme scheme;
    double ratio;
  };
  for (const Case& c :
       {Case{IfsScheme::sierpinski(), 0.75}, Case{IfsScheme::four_thirds(true), 4.0 / 9},
        Case{IfsScheme::four_thirds(false), 4.0 / 9}}) {
    SCOPED_TRACE(c.scheme.name);
    // Each map's |det| is the area ratio of its piece: 1/4 for Sierpinski, 1/9 for the thirds.
    double det_sum = 0;
    for (int j = 0; j < c.scheme.map_count(); ++j) det_sum += std::abs(det3(c.scheme.matrix(j)));
    EXPECT_NEAR(det_sum, c.ratio, 1e-15);
    const PieceBatch input = test::random_pieces(rng, 2, 3, 3, 0.0, 10.0);
    const std::vector<PieceBatch> levels = refine_pieces(c.scheme, input, 6, true);
    for (std::size_t root = 0; root < input.piece_count(); ++root) {
      // Root by root: leaves of root t are t*m^L .. (t+1)*m^L - 1.
      const double root_area = triangle_area(input.coords, root * 6);
      for (int L = 1; L <= 6; ++L) {
        const std::size_t per_root = static_cast<std::size_t>(power(c.scheme.map_count(), L));
        double area = 0;
        for (std::size_t t = root * per_root; t < (root + 1) * per_root; ++t)
          area += triangle_area(levels[L].coords, t * 6);
        EXPECT_NEAR(area, std::pow(c.ratio, L) * root_area, 1e-12 * root_area + 1e-13)
            << "root " << root << " level " << L;
      }
    }
    EXPECT_NEAR(total_area(levels[6]), std::pow(c.ratio, 6) * total_area(input),
                1e-11 * total_area(input));
  }
}

// --- (3) The stacked and the matrix form of the four-thirds maps: identical bits -------------

TEST(FourThirds, StackedAndMatrixFormsAgreeBitwise) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  for (int dim = 1; dim <= 4; ++dim) {
    const PieceBatch input = test::random_pieces(rng, dim, 3, 5, 1.0, 100.0);
    const std::vector<PieceBatch> a = refine_pieces(IfsScheme::four_thirds(true), input, 5, true);
    const std::vector<PieceBatch> b = refine_pieces(IfsScheme::four_thirds(false), input, 5, true);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t L = 0; L < a.size(); ++L) {
      ASSERT_EQ(a[L].coords.size(), b[L].coords.size());
      EXPECT_EQ(
          std::memcmp(a[L].coords.data(), b[L].coords.data(), a[L].coords.size() * sizeof(double)),
          0)
          << "dim " << dim << " level " << L;
    }
  }
}

// --- (4) Bezier subdivision reproduces the curve on each piece's sub-interval ----------------

// The Bezier curve of control points P (degree n = count - 1) at u, in Bernstein form.
std::vector<double> bernstein(const std::vector<double>& P, int dim, double u) {
  const int n = static_cast<int>(P.size()) / dim - 1;
  std::vector<double> point(dim, 0.0);
  double choose = 1;  // C(n, i)
  for (int i = 0; i <= n; ++i) {
    const double w = choose * std::pow(u, i) * std::pow(1 - u, n - i);
    for (int c = 0; c < dim; ++c) point[c] += w * P[i * dim + c];
    choose = choose * (n - i) / (i + 1);
  }
  return point;
}

TEST(BezierPieces, EveryPieceIsTheCurveOnItsSubInterval) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n = 1; n <= 8; ++n) {
    for (double split : {0.5, 0.3, 0.7}) {
      SCOPED_TRACE("degree " + std::to_string(n) + " split " + std::to_string(split));
      const int dim = 2 + n % 2;
      const IfsScheme scheme = IfsScheme::bezier(n, split);
      const PieceBatch root = test::random_pieces(rng, dim, n + 1, 1, 0.0, 1.0);
      const std::vector<double> original = root.coords;
      const std::vector<PieceBatch> levels = refine_pieces(scheme, root, 4, true);
      for (int L = 1; L <= 4; ++L) {
        ASSERT_EQ(levels[L].piece_count(), static_cast<std::size_t>(1 << L));
        for (std::size_t p = 0; p < levels[L].piece_count(); ++p) {
          // The interval: digits of p, most significant first; 0 keeps [a, a + split (b - a)].
          double a = 0, b = 1;
          for (int l = L - 1; l >= 0; --l) {
            const double cut = a + split * (b - a);
            if ((p >> l) & 1)
              a = cut;
            else
              b = cut;
          }
          if (split == 0.5) {
            EXPECT_EQ(a, static_cast<double>(p) / (1 << L));  // the dyadic intervals
            EXPECT_EQ(b, static_cast<double>(p + 1) / (1 << L));
          }
          const std::vector<double> piece = piece_of(levels[L], p);
          double worst = 0;
          for (int s = 0; s <= 16; ++s) {
            const double u = s < 11 ? s / 10.0 : unit(rng);
            const std::vector<double> here = bernstein(piece, dim, u);
            const std::vector<double> there = bernstein(original, dim, a + u * (b - a));
            for (int c = 0; c < dim; ++c) worst = std::max(worst, std::abs(here[c] - there[c]));
          }
          EXPECT_LE(worst, 1e-13) << "level " << L << " piece " << p;
        }
      }
    }
  }
}

// The first and last control points of neighbouring pieces meet: the curve stays joined.
TEST(BezierPieces, NeighboursShareEndpoints) {
  const std::uint64_t seed = test::fresh_seed();
  SCOPED_TRACE(test::seed_note(seed));
  std::mt19937_64 rng(seed);
  for (int n : {2, 3, 7}) {
    const PieceBatch root = test::random_pieces(rng, 2, n + 1, 1);
    const PieceBatch out = refine_pieces(IfsScheme::bezier(n, 0.3), root, 3).back();
    for (std::size_t p = 0; p + 1 < out.piece_count(); ++p) {
      const std::vector<double> a = piece_of(out, p), b = piece_of(out, p + 1);
      EXPECT_NEAR(a[2 * n], b[0], 1e-15);
      EXPECT_NEAR(a[2 * n + 1], b[1], 1e-15);
    }
  }
}

// --- (6) validate() and is_affine --------------------------------------------------------------

TEST(IfsValidate, ErrorsNameWhatIsWrong) {
  IfsScheme s = IfsScheme::four_thirds(true);
  EXPECT_NO_THROW(s.validate());

  IfsScheme bad = s;
  bad.maps[2][1] = 11;
  EXPECT_TRUE(HasSubstr(input_error([&] { bad.validate(); }),
                        "maps[2][1]: row index 11 out of range 0..8"));
  bad = s;
  bad.maps[0][0] = -1;
  EXPECT_TRUE(HasSubstr(input_error([&] { bad.validate(); }), "maps[0][0]: row index -1"));

  bad = s;
  bad.maps[1] = {2, 3};  // ragged
  EXPECT_TRUE(HasSubstr(input_error([&] { bad.validate(); }),
                        "maps[1] has 2 indices, expected tuple_size 3"));

  bad = s;
  bad.tuple_size = 1;
  EXPECT_TRUE(HasSubstr(input_error([&] { bad.validate(); }), "tuple_size 1 out of range 2..16"));
  bad.tuple_size = 17;
  EXPECT_TRUE(HasSubstr(input_error([&] { bad.validate(); }), "tuple_size 17 out of range 2..16"));

  bad = s;
  bad.rows.push_back(0.5);  // 28 entries
  EXPECT_TRUE(HasSubstr(input_error([&] { bad.validate(); }),
                        "rows has 28 entries, not a positive multiple of tuple_size 3"));

  bad = s;
  bad.maps.clear();
  EXPECT_TRUE(HasSubstr(input_error([&] { bad.validate(); }), "maps is empty"));

  bad = s;
  bad.rows[4 * 3 + 2] = std::nan("");
  EXPECT_TRUE(HasSubstr(input_error([&] { bad.validate(); }), "rows[4][2] is not a finite number"));

  // The reference validates before it computes.
  bad = s;
  bad.maps[3][2] = 9;
  EXPECT_THROW(ifs_level(bad, std::vector<double>(6, 0.0), 2), InputError);
  PieceBatch pieces;
  pieces.tuple_size = 3;
  pieces.coords.assign(6, 0.0);
  EXPECT_THROW(refine_pieces(bad, pieces, 1), InputError);
  // Pieces of the wrong tuple size are refused too.
  pieces.tuple_size = 2;
  pieces.coords.assign(4, 0.0);
  EXPECT_TRUE(HasSubstr(input_error([&] { refine_pieces(s, pieces, 1); }), "pieces have 2 points"));
}

TEST(IfsValidate, AffinityAndGrowth) {
  EXPECT_TRUE(IfsScheme::sierpinski().is_affine());
  // Row 1 sums to 1.1: not affine, though valid.
  const IfsScheme scaled = IfsScheme::from_matrices(2, {{1, 0, 0.6, 0.5}});
  EXPECT_NO_THROW(scaled.validate());
  EXPECT_FALSE(scaled.is_affine());
  EXPECT_DOUBLE_EQ(scaled.growth(), 1.1);
  // Affine with a negative entry: rows (2, -1) extrapolate; growth is the largest sum |row|.
  const IfsScheme extrapolating = IfsScheme::from_matrices(2, {{1, 0, 2, -1}});
  EXPECT_TRUE(extrapolating.is_affine());
  EXPECT_DOUBLE_EQ(extrapolating.growth(), 3.0);
  // Decimal rows that miss 1 by a rounding error are still affine.
  EXPECT_TRUE(IfsScheme::from_matrices(2, {{0.1, 0.9, 0.7, 0.3}}).is_affine());
  EXPECT_FALSE(IfsScheme::from_matrices(2, {{0.1, 0.9, 0.7, 0.3 + 1e-9}}).is_affine());
}

}  // namespace
}  // namespace subdiv
