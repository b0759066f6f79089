// NumPy .npy files read: the strict reader behind batch data files ("batch": {"points",
// "offsets", "closed"} and "pieces_file" in a spec). Each file is read by role, its dtype, shape
// and values checked for that role, and a curve batch's three files are checked together.
//
// The format's rules (versions, the header dict, byte order, C order, the exact data length) are
// npy_file.hpp's, included here (NpyHeader, read_npy_header). The dtypes each role accepts:
//   points, pieces: '<f4', '<f8'            (values must be finite)
//   offsets:        '<i8'; also '<i4', '<u4', '<u8' (values must be >= 0)
//   closed flags:   '|b1', '|u1'            (values must be 0 or 1)
// Every error is an InputError with a one-line message naming the file (its label), the field
// and what was expected, e.g. "p.npy: dtype '<i4' not supported; expected '<f4' or '<f8'".
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "inputs/npy_file.hpp"
#include "subdiv/error.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

// Points: a 2-D array [rows, cols] of '<f4' or '<f8', cols 1..4, rows >= 1, finite values.
struct NpyPoints {
  std::size_t rows = 0;
  int cols = 0;
  std::vector<double> values;  // rows * cols, row-major
};
NpyPoints read_points(const std::filesystem::path& path, const std::string& label = {});

// Offsets: a 1-D array of '<i8' ('<i4', '<u4', '<u8' also accepted), values >= 0. Only the
// element type and shape are checked here; load_curve_batch checks them against the points.
std::vector<std::size_t> read_offsets(const std::filesystem::path& path,
                                      const std::string& label = {});

// Flags: a 1-D array of '|b1' or '|u1' holding 0 or 1.
std::vector<std::uint8_t> read_flags(const std::filesystem::path& path,
                                     const std::string& label = {});

// IFS root pieces: a 3-D array [R, r, dim] of '<f4' or '<f8', R >= 1, r >= 1, dim 1..4, finite.
PieceBatch read_pieces(const std::filesystem::path& path, const std::string& label = {});

// The three files of a curve batch. `closed` may be empty: every curve is open. Labels name the
// files in messages; an empty label is the path as given.
struct NpyCurveFiles {
  std::filesystem::path points;
  std::filesystem::path offsets;
  std::filesystem::path closed;
  std::string points_label;
  std::string offsets_label;
  std::string closed_label;
};

// The InputError load_curve_batch throws: also says which of the three files it concerns, so
// that a caller can put the field that named the file in front (the spec's "batch.offsets").
class CurveFileError : public InputError {
 public:
  enum class Role { Points, Offsets, Closed };
  CurveFileError(Role role, const std::string& message) : InputError(message), role_(role) {}
  Role role() const noexcept { return role_; }

 private:
  Role role_;
};

// Reads a curve batch with all cross-checks: offsets has C+1 >= 2 entries, starts at 0, each
// curve non-empty (offsets strictly increasing; the message names the curve), the last entry
// equals the points' row count; closed has C entries. Throws CurveFileError.
CurveBatch load_curve_batch(const NpyCurveFiles& files);

}  // namespace subdiv::host
