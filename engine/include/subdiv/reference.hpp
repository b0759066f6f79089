// The CPU reference: double precision, plain loops that follow the mathematics literally.
// It is the oracle every GPU result is checked against, and the `--backend cpu` path.
#pragma once

#include <span>
#include <vector>

#include "subdiv/geometry.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv::reference {

// Points in one level of an open curve of n points under a mask of support K: 2n - K + 2
// (0 when that is not positive). A closed curve gives 2n.
long long open_level_size(long long n, int support);

// One mask level of one curve: b_m = sum_n s_{m-2n} a_n. Closed: m = 0..2N-1 with a periodic
// (true modulo). Open: m = K-2 .. 2N-1. `coords` holds n*dim values; returns the new coords.
std::vector<double> mask_level(std::span<const double> mask, std::span<const double> coords,
                               int dim, bool closed);

// One level in the Lane-Riesenfeld form S_k = A^k o D: double every point, then k passes that
// replace each point by the average of it and its successor. Closed: output i equals b_{i+k}
// of mask_level (shifted by k). Open: each pass drops the last point; equals mask_level.
std::vector<double> lane_riesenfeld_level(int degree, std::span<const double> coords, int dim,
                                          bool closed);

// The degree-k B-spline eta^k(t) in closed form (Irwin-Hall): supported on [0, k+1].
double eta(int degree, double t);

// One IFS level: every piece T becomes the m pieces M_j T, child j of piece t at t*m + j.
std::vector<double> ifs_level(const IfsScheme& scheme, std::span<const double> coords, int dim);

// The distinct new points of one IFS level: for each piece T, row q of the stacked matrix
// applied to T, for q = 0..p-1 (what an indexed mesh holds per parent).
std::vector<double> ifs_rows(const IfsScheme& scheme, std::span<const double> coords, int dim);
// `levels` IFS levels as an indexed mesh (levels >= 1): levels - 1 levels, then ifs_rows.
IndexedPieces refine_indexed(const IfsScheme& scheme, const PieceBatch& input, int levels);
// The clamped knot vector of a degree-k curve of n >= k + 1 points: 0^(k+1), 1, 2, ..., n-k-1,
// (n-k)^(k+1), on the domain [0, n-k] (scipy's BSpline with these knots).
std::vector<double> clamped_knots(long long n, int degree);
// One level of a clamped degree-k B-spline curve: the midpoint of every knot interval inserted
// (by blossoming), n points become 2n - k defining the same curve, whose knots, times 2, are the
// clamped vector of 2n - k points; the first and last points are the curve's ends exactly.
std::vector<double> clamped_level(int degree, std::span<const double> coords, int dim);
// The point at t of the degree-k B-spline curve with these knots (n + k + 1 of them for n
// points), or its `derivative`-th derivative (0 beyond the degree), by de Boor's algorithm; t
// at the domain's end takes the last span (scipy's BSpline with the same knots).
std::vector<double> evaluate_bspline(std::span<const double> knots, int degree,
                                     std::span<const double> coords, int dim, double t,
                                     int derivative = 0);

// The limit stencils of the degree-k uniform B-spline: the weights of points i - reach .. i +
// reach (reach = floor(k/2)) that give point i's limit on the curve (the curve at the centre of
// its basis function's support) and the curve's derivative there along the level's parameter
// (degree 2 and more: C^1).
struct LimitStencil {
  int reach = 0;
  std::vector<double> position, derivative;
  bool has_derivative = false;
};
LimitStencil bspline_limit_stencil(int degree);
// The limit position, or with `derivative` d(gamma)/dt of the original parameter (the level's
// derivative times 2^levels), of every point of a curve `levels` levels below its input: every
// point of a closed curve; an open curve's all but the first and last `reach`, whose stencils
// run past it.
std::vector<double> limit_points(const LimitStencil& stencil, std::span<const double> coords,
                                 int dim, bool closed, int levels, bool derivative = false);

// `levels` mask levels of every curve of the batch (levels = 0 returns the input).
// With all_levels, returns levels+1 batches (the input first), else only the last.
std::vector<CurveBatch> refine_curves(const MaskScheme& scheme, const CurveBatch& input, int levels,
                                      bool all_levels = false);

// `levels` IFS levels of every root piece; the same convention for all_levels.
std::vector<PieceBatch> refine_pieces(const IfsScheme& scheme, const PieceBatch& input, int levels,
                                      bool all_levels = false);

}  // namespace subdiv::reference
