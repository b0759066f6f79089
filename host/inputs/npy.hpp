// NumPy .npy files: the strict reader behind batch data files ("batch": {"points", "offsets",
// "closed"} and "pieces_file" in a spec) and the streaming writer behind `-o out.npy`.
//
// Reading: format versions 1.0, 2.0 and 3.0 (3.0 differs from 2.0 only in the header's text
// encoding). The header dict must hold exactly 'descr', 'fortran_order' and 'shape'; the data must
// be little-endian, C order, and exactly as long as the shape says (no truncation, no trailing
// bytes). The dtypes each role accepts:
//   points, pieces: '<f4', '<f8'            (values must be finite)
//   offsets:        '<i8'; also '<i4', '<u4', '<u8' (values must be >= 0)
//   closed flags:   '|b1', '|u1'            (values must be 0 or 1)
// Every error is an InputError with a one-line message naming the file (its label), the field
// and what was expected, e.g. "p.npy: dtype '<i4' not supported; expected '<f4' or '<f8'".
//
// Writing: version 1.0 (2.0 only when the header exceeds 65,535 bytes), little-endian, C order,
// header padded to a multiple of 64 bytes as NumPy does. Values go out as they come, through a
// 64 KiB buffer; finish() checks that exactly the promised number was written.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "outputs/binary_sink.hpp"
#include "subdiv/error.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

// The element types this module reads or writes.
enum class NpyType { F4, F8, I4, I8, U4, U8, B1, U1 };

const char* npy_descr(NpyType type);      // "<f4", "<f8", "<i4", "<i8", "<u4", "<u8", "|b1", "|u1"
std::size_t npy_item_size(NpyType type);  // 4, 8, 4, 8, 4, 8, 1, 1
NpyType npy_float_type(Precision precision);  // F32 -> F4, F64 -> F8

// The header of a .npy file, as read.
struct NpyHeader {
  int major = 1;
  int minor = 0;
  std::string descr;            // as written, e.g. "<f8"
  std::optional<NpyType> type;  // empty for a descr this module does not know (e.g. "<i2")
  std::vector<std::uint64_t> shape;
  std::uint64_t data_offset = 0;  // bytes before the data
  std::uint64_t count() const;    // elements: the product of the shape (1 for shape ())
};

// "(3, 2)", "(5,)", "()": a shape as Python writes it, for messages.
std::string shape_text(const std::vector<std::uint64_t>& shape);

// Opens `path`, parses and checks its header (magic, version, dict, byte order, fortran_order)
// and checks that the file holds exactly count() elements after it. `label` names the file in
// messages; empty: the path as given.
NpyHeader read_npy_header(const std::filesystem::path& path, const std::string& label = {});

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

// The bytes of a .npy header (magic through the newline) for an array of `type` and `shape`.
std::string npy_header(NpyType type, const std::vector<std::uint64_t>& shape);

// Writes a stream of exactly `count` little-endian scalars of `type`, without a header: the
// element encoder of NpyWriter and of the raw format. Each write() appends values in order;
// writing more than `count`, or finishing with fewer, throws std::logic_error (a caller's bug).
class ScalarWriter {
 public:
  ScalarWriter(std::FILE* out, NpyType type, std::uint64_t count, std::string label);
  virtual ~ScalarWriter() = default;
  ScalarWriter(const ScalarWriter&) = delete;
  ScalarWriter& operator=(const ScalarWriter&) = delete;

  void write(std::span<const double> values);        // float types: F4 rounds to float
  void write(std::span<const std::size_t> values);   // integer types (checked for range)
  void write(std::span<const std::uint8_t> values);  // B1 / U1 (B1 writes nonzero as 1)
  // Flushes the buffered values to the stream; throws std::logic_error unless written() ==
  // count() and RunTimeError when the stream fails.
  void finish();

  NpyType type() const { return type_; }
  std::uint64_t count() const { return count_; }
  std::uint64_t written() const { return written_; }

 protected:
  BinarySink sink_;

 private:
  void reserve(std::size_t n, const char* what);

  NpyType type_;
  std::uint64_t count_;
  std::uint64_t written_ = 0;
};

// A .npy file streamed to `out`: the header for `shape` goes out on construction, then the
// count() = product(shape) values through write(), then finish().
class NpyWriter : public ScalarWriter {
 public:
  NpyWriter(std::FILE* out, NpyType type, const std::vector<std::uint64_t>& shape,
            std::string label);
};

// Curves streamed as two .npy files: points [point_count, dim] in the precision's float type and
// offsets [curve_count + 1] '<i8' (curve c is rows offsets[c] .. offsets[c+1]-1). Curves come
// in order through add(), in any number of parts; finish() checks both totals.
class CurveNpyWriter {
 public:
  CurveNpyWriter(std::FILE* points, std::FILE* offsets, std::uint64_t point_count, int dim,
                 std::uint64_t curve_count, Precision precision, std::string points_label,
                 std::string offsets_label);
  // Appends every curve of `part` (its dim must match).
  void add(const CurveBatch& part);
  void finish();

 private:
  int dim_;
  NpyWriter points_;
  NpyWriter offsets_;
  std::size_t total_ = 0;
};

// Whole batches through the writers above.
void write_curves_npy(std::FILE* points, std::FILE* offsets, const CurveBatch& batch,
                      Precision precision, const std::string& points_label = "points",
                      const std::string& offsets_label = "offsets");
// Pieces as [pieces, r, dim], in the batch's order (the order of docs/conventions.md for refined
// pieces).
void write_pieces_npy(std::FILE* out, const PieceBatch& batch, Precision precision,
                      const std::string& label = "output");

// The offsets file beside a curves .npy output: "out.npy" -> "out.offsets.npy" (any case of
// ".npy"); a name without the extension gets ".offsets.npy" appended.
std::string npy_offsets_path(const std::string& path);

// Writes the files atomically through OutputFile (each appears only when complete; the points
// file is renamed into place last). Curves need a file name ("-" is an InputError: the offsets
// need a second file); pieces may go to "-" (stdout).
void save_curves_npy(const std::string& path, const CurveBatch& batch, Precision precision);
void save_pieces_npy(const std::string& path, const PieceBatch& batch, Precision precision);

}  // namespace subdiv::host
