// NumPy .npy files written: the streaming writer behind `-o out.npy` (and the raw format's
// element encoder). Version 1.0 (2.0 only when the header exceeds 65,535 bytes), little-endian,
// C order, header padded to a multiple of 64 bytes as NumPy does. Values go out as they come,
// through a 64 KiB buffer; finish() checks that exactly the promised number was written.
#pragma once

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "inputs/npy_format.hpp"
#include "outputs/binary_sink.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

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
