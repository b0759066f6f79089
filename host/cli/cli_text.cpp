#include "cli/cli_text.hpp"

#include <algorithm>

#include "inputs/spec.hpp"

namespace subdiv::host {

// The limits the text states, checked by spec.cpp.
static_assert(kMaxCurveLevels == 30 && kMaxPieceLevels == 64 && kMaxMaskSize == 1024 &&
                  kMaxMaps == 1024,
              "spec_help() states these limits");

std::string spec_help() {
  // Kept true to README.md ("Specs") and spec.cpp, which checks every field named here.
  return R"(A spec is a JSON object:
  "version"      optional: 1, the only version
  "description"  optional: any string
  "scheme"       the scheme, an object with a "type" (below)
  "levels"       how many times to refine: 0 to 30 for curves, 0 to 64 for pieces
                 (--levels overrides it)
  the input      "curves" or "batch" for a curve scheme, "pieces" or "pieces_file" for an
                 IFS or a Bezier one
Unknown fields are refused, with the list of the allowed ones.

Curve schemes (a mask; K = its length):
  {"type": "bspline", "degree": 3}    B-spline of degree 0 to 60
  {"type": "chaikin"}                 Chaikin's corner cutting (bspline degree 2)
  {"type": "four-point"}              the 4-point interpolating scheme
  {"type": "mask", "mask": [-1,0,9,16,9,0,-1], "denominator": 16}
                                      any mask of 1 to 1024 numbers; "denominator" is
                                      optional (1); the even- and the odd-indexed
                                      coefficients each sum to 1 (else --allow-non-affine)
Curves:
  "curves": [{"closed": false, "points": [[0,0],[1,2],[3,1],[4,4]]},
             {"closed": true, "points_file": "star.csv"}]
      points: 1 to 4 coordinates each, the same for every curve; "closed" defaults to false;
      an open curve needs more than K - 2 points. "points_file", relative to the spec: one
      point per line, coordinates separated by commas or white space, # comments and one
      optional header line.
  "batch": {"points": "p.npy", "offsets": "o.npy", "closed": "c.npy"}   instead of "curves":
      NumPy files relative to the spec: points [P, dim] float32 or float64; offsets [C+1] int64
      (curve c is rows offsets[c] .. offsets[c+1]-1, from 0 up to P); closed [C] bool or uint8,
      optional (every curve open without it).

Fractals and Bezier curves (an IFS on tuples of r points, r from 2 to 16):
  {"type": "ifs", "maps": [[[2,0,0],[1,1,0],[1,0,1]], ...], "denominator": 2}
                                      1 to 1024 matrices of r x r; each row sums to 1 (after
                                      the optional denominator; else --allow-non-affine)
  {"type": "ifs", "stacked": {"rows": [[1,0,0], ...], "maps": [[0,1,2], ...]}}
                                      p rows of r numbers, and per map the index of the row
                                      that makes each of its r new points
  {"type": "ifs", "preset": "sierpinski"}   or "four-thirds"; "form": "matrix" or "stacked"
                                      (default: sierpinski matrix, four-thirds stacked)
  {"type": "bezier", "degree": 3, "split": 0.3}
                                      de Casteljau, degree 1 to 15, split in (0, 1), default 0.5
Pieces:
  "pieces": [[[0,0],[1,0],[0.5,0.866]]]   each a tuple of r points (1 to 4 coordinates, the
                                      same for all); a Bezier curve's degree + 1 control points
                                      are one piece
  "pieces_file": "r.npy"              instead of "pieces", relative to the spec: [R, r, dim]
                                      float32 or float64

Examples: examples/ (installed in share/subdiv/examples). In full: README.md, "Specs".
)";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // d[i][j]: from the first i letters of a to the first j of b.
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

std::string nearest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = 3;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance && 2 * d < std::max(word.size(), c.size())) {
      best = c;
      best_distance = d;
    }
  }
  if (!best.empty() || word.size() < 2) return best;
  std::vector<std::string> starting;
  for (const std::string& c : candidates)
    if (c.starts_with(word)) starting.push_back(c);
  return starting.size() == 1 ? starting[0] : std::string();
}

}  // namespace subdiv::host
