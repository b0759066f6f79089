// Binary little-endian PLY output, streamed:
//   element vertex N: float (F32) or double (F64) x, y, z; 1-D and 2-D points get z = 0 (and
//                     y = 0 for 1-D); 4-D points add a fourth property w.
//   element face:     list uchar int vertex_indices. Lines are faces of 2 vertices, one per
//                     segment: meshio and assimp read those as lines and refuse a file whose
//                     lines are an "element edge" with no face element.
//   curves:           every output point is a vertex, in order; a segment joins consecutive
//                     points of each curve, and a closed curve of 3 or more points gets the
//                     segment from its last point back to its first.
//   IFS pieces:       every piece's points are vertices of their own (not welded: piece t,
//                     point v is vertex t*r + v, so the vertex list is the batch in
//                     docs/conventions.md order); each piece as its PieceKind's elements
//                     (piece_kind.hpp): a polygon one face of r (a segment for r = 2), a
//                     tetrahedron four triangles, a polyline r - 1 segments.
// Indices are int (uint above 2^31 - 1 vertices); over 2^32 - 1 vertices is an InputError.
#pragma once

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

#include "inputs/piece_kind.hpp"
#include "outputs/binary_sink.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

// What a PLY file will hold; the header is written from it before any data.
struct PlyLayout {
  std::uint64_t vertices = 0;
  int dim = 3;                     // of the input points, 1..4
  std::uint64_t faces = 0;         // polygons and segments (faces of 2 vertices)
  std::uint64_t face_indices = 0;  // their vertex indices, all together
  Precision precision = Precision::F32;
  std::string comment;  // one line, optional

  // The bytes after the header.
  std::uint64_t body_bytes() const;
};

// Writes the header on construction, then the elements in header order: all vertices, then all
// faces. Writing out of order, too many, an index out of range, or finishing with fewer than
// promised throws std::logic_error.
class PlyWriter {
 public:
  PlyWriter(std::FILE* out, const PlyLayout& layout, std::string label);
  // Vertices, `dim` coordinates each (a multiple of dim values).
  void write_vertices(std::span<const double> coords);
  // A face of 2 (a segment) to 255 vertices.
  void write_face(std::span<const std::uint64_t> indices);
  void write_segment(std::uint64_t a, std::uint64_t b);
  void finish();

 private:
  void check_index(std::uint64_t index) const;
  void put_index(std::uint64_t index);

  PlyLayout layout_;
  BinarySink sink_;
  bool wide_index_ = false;  // uint rather than int indices
  std::uint64_t vertices_ = 0, faces_ = 0, face_indices_ = 0;
};

// What a PLY file of curves holds: every point a vertex, consecutive points of a curve joined
// (offsets: C + 1 entries; closed: C flags). The segments come after the vertices, from
// write_ply_curve_edges.
PlyLayout ply_curves_layout(std::uint64_t points, int dim, std::span<const std::size_t> offsets,
                            std::span<const std::uint8_t> closed, Precision precision);
void write_ply_curve_edges(PlyWriter& writer, std::span<const std::size_t> offsets,
                           std::span<const std::uint8_t> closed);
// The same for pieces of r points, drawn as `piece`: from write_ply_piece_elements.
PlyLayout ply_pieces_layout(std::uint64_t pieces, int tuple_size, int dim, PieceKind piece,
                            Precision precision);
void write_ply_piece_elements(PlyWriter& writer, std::uint64_t pieces, int tuple_size,
                              PieceKind piece);

// The segments write_ply_curves writes for a batch.
std::uint64_t ply_curve_edge_count(const CurveBatch& batch);

void write_ply_curves(std::FILE* out, const CurveBatch& batch, Precision precision,
                      const std::string& label = "output");
void write_ply_pieces(std::FILE* out, const PieceBatch& batch, Precision precision,
                      const std::string& label = "output", PieceKind piece = PieceKind::Polygon);
// An indexed mesh: each parent's distinct points as vertices, once; the pieces' faces or
// segments index them (so shared points are shared vertices).
void write_ply_indexed(std::FILE* out, const IndexedPieces& mesh, Precision precision,
                       const std::string& label = "output", PieceKind piece = PieceKind::Polygon);

}  // namespace subdiv::host
