// Scheme descriptions: what one refinement level does. They know nothing of backends.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace subdiv {

// Points of a curve of `n` points after `levels` levels of a mask of `support` taps: 2n closed,
// 2n - support + 2 open (0 once an open curve has shrunk away); saturates at kMaxRefinedSize.
inline constexpr std::uint64_t kMaxRefinedSize = std::uint64_t{1} << 62;
std::uint64_t refined_size(std::uint64_t n, bool closed, int support, int levels);

// A subdivision mask s_0 .. s_{K-1}: one level maps a_n to b_m = sum_n s_{m-2n} a_n.
struct MaskScheme {
  std::vector<double> coefficients;  // s_i, already divided by any denominator
  std::string name;                  // for messages and reports, e.g. "bspline degree 3"

  // The degree-k B-spline mask s_i = C(k+1, i) / 2^k, i = 0..k+1 (k >= 0).
  static MaskScheme bspline(int degree);
  // The 4-point interpolating mask (-1, 0, 9, 16, 9, 0, -1) / 16.
  static MaskScheme four_point();
  // A user mask given as integers (or decimals) over a common denominator (finite, nonzero).
  static MaskScheme from_coefficients(std::vector<double> numerators, double denominator = 1.0,
                                      std::string name = "mask");

  int support() const { return static_cast<int>(coefficients.size()); }  // K
  // Rows of the two phases (even i, odd i) each sum to 1 within 1e-12 * sum|s|.
  bool is_affine() const;
  // sum |s_i| / 2: the factor by which rounding errors may grow per level (1 for B-splines).
  double growth() const;
  // `levels` (>= 1) levels as one: the mask c of length (2^levels - 1)(K - 1) + 1 that maps a
  // level to the one `levels` further by d_l = sum_n c_{l - 2^levels n} a_n (equal to the
  // levels one by one up to rounding). Two levels: c_j = sum_i s_i s_{j-2i} (length 3K - 2).
  std::vector<double> multi_level_mask(int levels) const;
};

// A tuple IFS in stacked form: every map's piece is made of rows of one p x r matrix.
// The matrix form (m matrices r x r) is the stacked form with p = m*r and map j = rows
// j*r..j*r+r-1.
struct IfsScheme {
  int tuple_size = 3;        // r: points per piece (2..16)
  std::vector<double> rows;  // p x r, row-major: new point q = sum_j rows[q][j] * parent_j
  std::vector<std::vector<int>> maps;  // m lists of r row indices: map j's piece, in vertex order
  std::string name;

  // m matrices of r x r (each row-major, flattened), all over `denominator`.
  static IfsScheme from_matrices(int tuple_size, const std::vector<std::vector<double>>& matrices,
                                 double denominator = 1.0, std::string name = "ifs");
  // The stacked form: p rows of r entries (over `denominator`) and m index lists of r entries.
  static IfsScheme from_stacked(int tuple_size, std::vector<double> rows,
                                std::vector<std::vector<int>> maps, double denominator = 1.0,
                                std::string name = "ifs stacked");
  static IfsScheme sierpinski();                      // r = 3, m = 3
  static IfsScheme four_thirds(bool stacked = true);  // the seed's four maps with thirds
  // The de Casteljau split of a degree-n Bezier curve (1 <= n <= 15) at t in (0,1):
  // map 0 gives the curve on [0,t], map 1 on [t,1].
  static IfsScheme bezier(int degree, double t = 0.5);

  int map_count() const { return static_cast<int>(maps.size()); }  // m
  int row_count() const;                                           // p
  bool is_affine() const;  // every row sums to 1 within 1e-12 * sum|row|
  double growth() const;   // max over rows of sum |entry|: rounding growth per level
  // Throws InputError if r, m, the row count or an index is out of range, or a number non-finite.
  void validate() const;
  // The r x r matrix of map j, row-major (rows[maps[j][v]] for v = 0..r-1).
  std::vector<double> matrix(int map) const;
  // Two levels as one: the m^2 maps M_b M_a in the order of the grandchildren (child a*m + b),
  // each distinct row once (bit-equal rows in double are merged). One level of it equals two
  // of this scheme up to rounding.
  IfsScheme two_levels() const;
};

}  // namespace subdiv
