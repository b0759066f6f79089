// The scheme factories and the checks on them. Every factory divides by its denominator once, so
// that the CPU reference and the GPU read the same coefficients.
#include "subdiv/scheme.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "subdiv/error.hpp"

namespace subdiv {

std::uint64_t refined_size(std::uint64_t n, bool closed, int support, int levels) {
  for (int l = 0; l < levels && n > 0; ++l) {
    if (n >= kMaxRefinedSize / 2) return kMaxRefinedSize;
    const auto shrink = static_cast<std::uint64_t>(support - 2);
    n = closed ? 2 * n : (2 * n > shrink ? 2 * n - shrink : 0);
  }
  return n;
}

namespace {

// C(n, k) as a double. Exact for the small n used here (every intermediate value is an integer
// below 2^53, because C(n, i) * (n - i) is divisible by i + 1).
double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double value = 1.0;
  for (int i = 0; i < k; ++i) value = value * (n - i) / (i + 1);
  return value;
}

// x^e by repeated multiplication: exact for x = 1/2, which keeps the t = 1/2 Bezier split equal
// to the de Casteljau halves C(i,j)/2^i bit for bit.
double power(double x, int e) {
  double value = 1.0;
  for (int i = 0; i < e; ++i) value *= x;
  return value;
}

// Shortest round-trip text of a double, for messages (std::to_string prints only 6 decimals).
std::string number_text(double x) {
  char buffer[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buffer, sizeof buffer, "%.*g", digits, x);
    if (std::strtod(buffer, nullptr) == x) break;  // NaN never compares equal: ends at 17
  }
  return buffer;
}

void check_denominator(double denominator, const std::string& what) {
  if (!std::isfinite(denominator) || denominator == 0.0)
    throw InputError(what + ": denominator " + number_text(denominator) +
                     " must be a finite nonzero number");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// MaskScheme

MaskScheme MaskScheme::bspline(int degree) {
  // Beyond degree 60 the binomials stop being exact doubles; nobody needs such a mask.
  if (degree < 0 || degree > 60)
    throw InputError("bspline degree " + std::to_string(degree) + " out of range 0..60");
  MaskScheme scheme;
  scheme.name = "bspline degree " + std::to_string(degree);
  const double scale = std::ldexp(1.0, -degree);  // 1 / 2^k, exact
  for (int i = 0; i <= degree + 1; ++i)
    scheme.coefficients.push_back(binomial(degree + 1, i) * scale);
  return scheme;
}

MaskScheme MaskScheme::four_point() {
  return from_coefficients({-1, 0, 9, 16, 9, 0, -1}, 16.0, "four-point");
}

MaskScheme MaskScheme::from_coefficients(std::vector<double> numerators, double denominator,
                                         std::string name) {
  check_denominator(denominator, "mask '" + name + "'");
  if (numerators.empty()) throw InputError("mask '" + name + "': no coefficients");
  for (std::size_t i = 0; i < numerators.size(); ++i)
    if (!std::isfinite(numerators[i]))
      throw InputError("mask '" + name + "': coefficient " + std::to_string(i) +
                       " is not a finite number");
  MaskScheme scheme;
  scheme.name = std::move(name);
  scheme.coefficients.reserve(numerators.size());
  for (double s : numerators) scheme.coefficients.push_back(s / denominator);
  return scheme;
}

bool MaskScheme::is_affine() const {
  // Each output b_m takes either the even-indexed or the odd-indexed coefficients (m - 2n has
  // the parity of m), so each phase must reproduce constants on its own.
  double even = 0, odd = 0, total = 0;
  for (std::size_t i = 0; i < coefficients.size(); ++i) {
    (i % 2 == 0 ? even : odd) += coefficients[i];
    total += std::abs(coefficients[i]);
  }
  const double slack = 1e-12 * total;
  return std::abs(even - 1.0) <= slack && std::abs(odd - 1.0) <= slack;
}

double MaskScheme::growth() const {
  double total = 0;
  for (double s : coefficients) total += std::abs(s);
  return total / 2.0;
}

std::vector<double> MaskScheme::multi_level_mask(int levels) const {
  if (levels < 1) throw std::invalid_argument("multi_level_mask: levels must be >= 1");
  // With c the mask of g levels (b_m = sum_n c_{m - 2^g n} a_n), one level more gives
  // d_l = sum_m s_{l-2m} b_m; with i = m - 2^g n and j = l - 2^(g+1) n, the coefficient of a_n
  // is sum_i c_i s_{j-2i}.
  std::vector<double> c = coefficients;
  for (int g = 1; g < levels && !c.empty(); ++g) {
    std::vector<double> next(2 * (c.size() - 1) + coefficients.size(), 0.0);
    for (std::size_t i = 0; i < c.size(); ++i)
      for (std::size_t e = 0; e < coefficients.size(); ++e)
        next[2 * i + e] += c[i] * coefficients[e];
    c = std::move(next);
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// IfsScheme

IfsScheme IfsScheme::from_matrices(int tuple_size, const std::vector<std::vector<double>>& matrices,
                                   double denominator, std::string name) {
  check_denominator(denominator, "ifs '" + name + "'");
  if (tuple_size < 2 || tuple_size > 16)
    throw InputError("ifs '" + name + "': tuple_size " + std::to_string(tuple_size) +
                     " out of range 2..16");
  const std::size_t r = static_cast<std::size_t>(tuple_size);
  IfsScheme scheme;
  scheme.tuple_size = tuple_size;
  scheme.name = std::move(name);
  for (std::size_t j = 0; j < matrices.size(); ++j) {
    if (matrices[j].size() != r * r)
      throw InputError("matrices[" + std::to_string(j) +
                       "]: " + std::to_string(matrices[j].size()) + " entries, expected " +
                       std::to_string(r * r) + " (" + std::to_string(r) + "x" + std::to_string(r) +
                       ")");
    // Matrix j becomes rows j*r .. j*r+r-1 of the stacked form, used in order.
    std::vector<int> map;
    for (std::size_t v = 0; v < r; ++v) map.push_back(static_cast<int>(j * r + v));
    scheme.maps.push_back(std::move(map));
    for (double entry : matrices[j]) scheme.rows.push_back(entry / denominator);
  }
  scheme.validate();
  return scheme;
}

IfsScheme IfsScheme::from_stacked(int tuple_size, std::vector<double> rows,
                                  std::vector<std::vector<int>> maps, double denominator,
                                  std::string name) {
  check_denominator(denominator, "ifs '" + name + "'");
  IfsScheme scheme;
  scheme.tuple_size = tuple_size;
  scheme.rows = std::move(rows);
  for (double& entry : scheme.rows) entry /= denominator;
  scheme.maps = std::move(maps);
  scheme.name = std::move(name);
  scheme.validate();
  return scheme;
}

IfsScheme IfsScheme::sierpinski() {
  // Map j keeps vertex j and moves the other two to the midpoints of their edges with vertex j.
  return from_matrices(3,
                       {
                           {2, 0, 0, 1, 1, 0, 1, 0, 1},
                           {1, 1, 0, 0, 2, 0, 0, 1, 1},
                           {1, 0, 1, 0, 1, 1, 0, 0, 2},
                       },
                       2.0, "sierpinski");
}

IfsScheme IfsScheme::four_thirds(bool stacked) {
  if (stacked) {
    // The 9 distinct new points; neighbouring maps share a corner (rows 2, 4 and 6).
    return from_stacked(3,
                        {
                            3, 0, 0,  //
                            2, 1, 0,  //
                            2, 0, 1,  //
                            1, 2, 0,  //
                            0, 3, 0,  //
                            0, 2, 1,  //
                            1, 0, 2,  //
                            0, 1, 2,  //
                            0, 0, 3,  //
                        },
                        {{0, 1, 2}, {2, 3, 4}, {4, 5, 6}, {6, 7, 8}}, 3.0, "four thirds stacked");
  }
  return from_matrices(3,
                       {
                           {3, 0, 0, 2, 1, 0, 2, 0, 1},
                           {2, 0, 1, 1, 2, 0, 0, 3, 0},
                           {0, 3, 0, 0, 2, 1, 1, 0, 2},
                           {1, 0, 2, 0, 1, 2, 0, 0, 3},
                       },
                       3.0, "four thirds");
}

IfsScheme IfsScheme::bezier(int degree, double t) {
  if (degree < 1 || degree > 15)
    throw InputError("bezier degree " + std::to_string(degree) + " out of range 1..15");
  if (!(t > 0.0 && t < 1.0))  // also refuses NaN
    throw InputError("bezier split " + number_text(t) + " must lie strictly between 0 and 1");
  const int n = degree;
  const int r = n + 1;
  const double u = 1.0 - t;
  std::vector<double> left(static_cast<std::size_t>(r * r), 0.0);
  std::vector<double> right(static_cast<std::size_t>(r * r), 0.0);
  for (int i = 0; i <= n; ++i) {
    // Left(t)[i][j] = C(i,j) t^j (1-t)^(i-j), j <= i: the control points of the curve on [0,t].
    for (int j = 0; j <= i; ++j)
      left[static_cast<std::size_t>(i * r + j)] = binomial(i, j) * power(t, j) * power(u, i - j);
    // Right(t)[i][j] = C(n-i, j-i) t^(j-i) (1-t)^(n-j), j >= i: the curve on [t,1].
    for (int j = i; j <= n; ++j)
      right[static_cast<std::size_t>(i * r + j)] =
          binomial(n - i, j - i) * power(t, j - i) * power(u, n - j);
  }
  IfsScheme scheme = from_matrices(r, {left, right}, 1.0, "bezier degree " + std::to_string(n));
  if (t != 0.5) scheme.name += " split " + number_text(t);
  return scheme;
}

int IfsScheme::row_count() const {
  return tuple_size > 0 ? static_cast<int>(rows.size() / static_cast<std::size_t>(tuple_size)) : 0;
}

bool IfsScheme::is_affine() const {
  const std::size_t r = static_cast<std::size_t>(tuple_size);
  for (std::size_t q = 0; q * r + r <= rows.size(); ++q) {
    double sum = 0, total = 0;
    for (std::size_t i = 0; i < r; ++i) {
      sum += rows[q * r + i];
      total += std::abs(rows[q * r + i]);
    }
    if (std::abs(sum - 1.0) > 1e-12 * total) return false;
  }
  return true;
}

double IfsScheme::growth() const {
  const std::size_t r = static_cast<std::size_t>(tuple_size);
  double worst = 0;
  for (std::size_t q = 0; q * r + r <= rows.size(); ++q) {
    double total = 0;
    for (std::size_t i = 0; i < r; ++i) total += std::abs(rows[q * r + i]);
    worst = std::max(worst, total);
  }
  return worst;
}

void IfsScheme::validate() const {
  const std::string where = name.empty() ? std::string("ifs") : "ifs '" + name + "'";
  if (tuple_size < 2 || tuple_size > 16)
    throw InputError(where + ": tuple_size " + std::to_string(tuple_size) + " out of range 2..16");
  const std::size_t r = static_cast<std::size_t>(tuple_size);
  if (maps.empty()) throw InputError(where + ": maps is empty (need at least 1 map)");
  if (rows.empty() || rows.size() % r != 0)
    throw InputError(where + ": rows has " + std::to_string(rows.size()) +
                     " entries, not a positive multiple of tuple_size " + std::to_string(r));
  const int p = row_count();
  for (std::size_t q = 0; q < static_cast<std::size_t>(p); ++q)
    for (std::size_t i = 0; i < r; ++i)
      if (!std::isfinite(rows[q * r + i]))
        throw InputError(where + ": rows[" + std::to_string(q) + "][" + std::to_string(i) +
                         "] is not a finite number");
  for (std::size_t j = 0; j < maps.size(); ++j) {
    if (maps[j].size() != r)
      throw InputError(where + ": maps[" + std::to_string(j) + "] has " +
                       std::to_string(maps[j].size()) + " indices, expected tuple_size " +
                       std::to_string(r));
    for (std::size_t v = 0; v < r; ++v)
      if (maps[j][v] < 0 || maps[j][v] >= p)
        throw InputError(where + ": maps[" + std::to_string(j) + "][" + std::to_string(v) +
                         "]: row index " + std::to_string(maps[j][v]) + " out of range 0.." +
                         std::to_string(p - 1));
  }
}

std::vector<double> IfsScheme::matrix(int map) const {
  if (map < 0 || map >= map_count())
    throw InputError("ifs '" + name + "': map " + std::to_string(map) + " out of range 0.." +
                     std::to_string(map_count() - 1));
  const std::size_t r = static_cast<std::size_t>(tuple_size);
  std::vector<double> result;
  result.reserve(r * r);
  for (std::size_t v = 0; v < r; ++v) {
    const std::size_t q = static_cast<std::size_t>(maps[static_cast<std::size_t>(map)].at(v));
    for (std::size_t i = 0; i < r; ++i) result.push_back(rows.at(q * r + i));
  }
  return result;
}

IfsScheme IfsScheme::two_levels() const {
  const int r = tuple_size, m = map_count();
  IfsScheme twice;
  twice.tuple_size = r;
  twice.name = name + " (two levels)";
  // Row v of M_b M_a is sum_k M_b[v][k] * M_a[k][.]: grandchild b of child a of a piece.
  std::vector<std::vector<double>> matrices;
  for (int a = 0; a < m; ++a) matrices.push_back(matrix(a));
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b) {
      std::vector<int> map;
      for (int v = 0; v < r; ++v) {
        std::vector<double> row(static_cast<std::size_t>(r), 0.0);
        for (int k = 0; k < r; ++k)
          for (int i = 0; i < r; ++i)
            row[static_cast<std::size_t>(i)] +=
                matrices[static_cast<std::size_t>(b)][static_cast<std::size_t>(v * r + k)] *
                matrices[static_cast<std::size_t>(a)][static_cast<std::size_t>(k * r + i)];
        // The same row (bit for bit) is one distinct point, computed once.
        int found = -1;
        for (int q = 0; q * r < static_cast<int>(twice.rows.size()) && found < 0; ++q)
          if (std::equal(row.begin(), row.end(), twice.rows.begin() + q * r)) found = q;
        if (found < 0) {
          found = static_cast<int>(twice.rows.size()) / r;
          twice.rows.insert(twice.rows.end(), row.begin(), row.end());
        }
        map.push_back(found);
      }
      twice.maps.push_back(std::move(map));
    }
  return twice;
}

}  // namespace subdiv
