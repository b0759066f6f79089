// The JSON job spec: parsing and checking it into a Job, with errors that name the file and the
// field ("spec.json: curves[3].points[7]: expected 2 numbers, got 3").
//
//   {"version": 1, "description": "...", "scheme": {...}, "levels": 5,
//    "curves": [{"closed": false, "points": [[0,0],[1,2]] | "points_file": "poly.csv"}]}
//   {"scheme": {"type": "ifs", ...} | {"type": "bezier", ...}, "levels": 8,
//    "pieces": [[[0,0],[1,0],[0.5,0.866]]]}
// Big inputs come from NumPy .npy files (npy_reader.hpp), named relative to the spec's folder:
//   "batch": {"points": "p.npy", "offsets": "o.npy", "closed": "c.npy"} replaces "curves":
//     points [P, dim] float32/float64, offsets [C+1] int64 (curve c is rows offsets[c] ..
//     offsets[c+1]-1), closed [C] bool/uint8 (optional: without it every curve is open);
//   "pieces_file": "r.npy" replaces "pieces": [R, r, dim] float32/float64.
// A spec with both fields of a pair is an error naming both; errors in a data file name the
// spec field too ("spec.json: batch.offsets: o.npy: offsets[0] is 1; expected 0").
// Curve schemes: bspline (degree), chaikin, four-point, mask (mask, denominator).
// Piece schemes: ifs (maps + denominator | stacked {rows, maps} + denominator |
// preset "sierpinski"/"four-thirds" + form "matrix"/"stacked"), bezier (degree, split).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "inputs/job.hpp"

namespace subdiv::host {

// Limits a spec is held to.
inline constexpr int kMaxCurveLevels = CurveJob::kMaxLevels;
inline constexpr int kMaxPieceLevels = PieceJob::kMaxLevels;
inline constexpr int kMaxMaps = 1024;
inline constexpr int kMaxMaskSize = 1024;

struct SpecOptions {
  std::optional<int> levels;      // --levels: overrides the spec's "levels"
  bool allow_non_affine = false;  // --allow-non-affine
};

// Reads and checks a spec file; points files are found relative to the spec's folder.
Job parse_spec_file(const std::filesystem::path& path, const SpecOptions& options = {});

// The same from text; `label` names the spec in messages, `base_dir` resolves points files.
Job parse_spec_text(std::string_view text, const std::string& label,
                    const std::filesystem::path& base_dir, const SpecOptions& options = {});

}  // namespace subdiv::host
