#include "ply_writer.hpp"

#include <limits>
#include <stdexcept>

#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

constexpr std::uint64_t kMaxVertices = std::numeric_limits<std::uint32_t>::max();

}  // namespace

PlyWriter::PlyWriter(std::FILE* out, const PlyLayout& layout, std::string label)
    : layout_(layout), sink_(out, std::move(label)) {
  if (layout.dim < 1 || layout.dim > 4)
    throw std::logic_error("PlyWriter: dim " + std::to_string(layout.dim) + "; expected 1 to 4");
  if (layout.vertices > kMaxVertices)
    throw InputError(sink_.label() + ": " + std::to_string(layout.vertices) +
                     " vertices; a PLY file indexes at most " + std::to_string(kMaxVertices) +
                     " (write .npy or raw instead)");
  wide_index_ =
      layout.vertices > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max());
  const char* scalar = layout.precision == Precision::F64 ? "double" : "float";
  const char* index = wide_index_ ? "uint" : "int";
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  if (!layout.comment.empty()) header += "comment " + layout.comment + "\n";
  header += "element vertex " + std::to_string(layout.vertices) + "\n";
  for (const char* axis : {"x", "y", "z"})
    header += std::string("property ") + scalar + " " + axis + "\n";
  if (layout.dim == 4) header += std::string("property ") + scalar + " w\n";
  if (layout.edges > 0) {
    header += "element edge " + std::to_string(layout.edges) + "\n";
    header += std::string("property ") + index + " vertex1\n";
    header += std::string("property ") + index + " vertex2\n";
  }
  if (layout.faces > 0) {
    header += "element face " + std::to_string(layout.faces) + "\n";
    header += std::string("property list uchar ") + index + " vertex_indices\n";
  }
  header += "end_header\n";
  sink_.bytes(header.data(), header.size());
}

void PlyWriter::write_vertices(std::span<const double> coords) {
  const auto dim = static_cast<std::size_t>(layout_.dim);
  if (coords.size() % dim != 0)
    throw std::logic_error(sink_.label() + ": vertex coordinates not a multiple of dim");
  const std::uint64_t n = coords.size() / dim;
  if (n > layout_.vertices - vertices_)
    throw std::logic_error(sink_.label() + ": more vertices than the header promised");
  const int stored = layout_.dim == 4 ? 4 : 3;
  for (std::size_t i = 0; i < coords.size(); i += dim) {
    for (int d = 0; d < stored; ++d) {
      const double v = static_cast<std::size_t>(d) < dim ? coords[i + d] : 0.0;
      if (layout_.precision == Precision::F64)
        sink_.put(v);
      else
        sink_.put(static_cast<float>(v));
    }
  }
  vertices_ += n;
}

void PlyWriter::check_index(std::uint64_t index) const {
  if (index >= layout_.vertices)
    throw std::logic_error(sink_.label() + ": vertex index " + std::to_string(index) +
                           " out of range");
}

void PlyWriter::put_index(std::uint64_t index) {
  if (wide_index_)
    sink_.put(static_cast<std::uint32_t>(index));
  else
    sink_.put(static_cast<std::int32_t>(index));
}

void PlyWriter::write_edge(std::uint64_t a, std::uint64_t b) {
  if (vertices_ != layout_.vertices || edges_ == layout_.edges)
    throw std::logic_error(sink_.label() + ": edge written out of order or over the count");
  check_index(a);
  check_index(b);
  put_index(a);
  put_index(b);
  ++edges_;
}

void PlyWriter::write_face(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  if (vertices_ != layout_.vertices || edges_ != layout_.edges || faces_ == layout_.faces)
    throw std::logic_error(sink_.label() + ": face written out of order or over the count");
  check_index(a);
  check_index(b);
  check_index(c);
  sink_.put(std::uint8_t{3});
  put_index(a);
  put_index(b);
  put_index(c);
  ++faces_;
}

void PlyWriter::finish() {
  if (vertices_ != layout_.vertices || edges_ != layout_.edges || faces_ != layout_.faces)
    throw std::logic_error(sink_.label() + ": finished with " + std::to_string(vertices_) +
                           " vertices, " + std::to_string(edges_) + " edges, " +
                           std::to_string(faces_) + " faces; the header promised " +
                           std::to_string(layout_.vertices) + ", " + std::to_string(layout_.edges) +
                           ", " + std::to_string(layout_.faces));
  sink_.flush();
}

PlyLayout ply_curves_layout(std::uint64_t points, int dim, std::span<const std::size_t> offsets,
                            std::span<const std::uint8_t> closed, Precision precision) {
  PlyLayout layout;
  layout.vertices = points;
  layout.dim = dim;
  layout.precision = precision;
  for (std::size_t c = 0; c < closed.size(); ++c) {
    const std::size_t n = offsets[c + 1] - offsets[c];
    if (n >= 2) layout.edges += n - 1;
    if (closed[c] && n >= 3) ++layout.edges;
  }
  layout.comment =
      "subdiv curves: " + std::to_string(closed.size()) + " curves, dim " + std::to_string(dim);
  return layout;
}

void write_ply_curve_edges(PlyWriter& writer, std::span<const std::size_t> offsets,
                           std::span<const std::uint8_t> closed) {
  for (std::size_t c = 0; c < closed.size(); ++c) {
    const std::size_t first = offsets[c], end = offsets[c + 1];
    for (std::size_t i = first; i + 1 < end; ++i) writer.write_edge(i, i + 1);
    if (closed[c] && end - first >= 3) writer.write_edge(end - 1, first);
  }
}

PlyLayout ply_pieces_layout(std::uint64_t pieces, int tuple_size, int dim, bool bezier,
                            Precision precision) {
  const auto r = static_cast<std::uint64_t>(tuple_size);
  PlyLayout layout;
  layout.vertices = pieces * r;
  layout.dim = dim;
  layout.precision = precision;
  const bool triangles = r == 3 && !bezier;
  if (triangles) layout.faces = pieces;
  if (r >= 2 && !triangles) layout.edges = pieces * (bezier || r == 2 ? r - 1 : r);
  layout.comment = "subdiv pieces: " + std::to_string(pieces) + " pieces of " + std::to_string(r) +
                   " points, dim " + std::to_string(dim);
  return layout;
}

namespace {

// The faces or edges of every piece, vertex v of piece t being vertex(t, v).
template <typename Vertex>
void write_elements(PlyWriter& writer, std::uint64_t pieces, int tuple_size, bool bezier,
                    Vertex vertex) {
  const auto r = static_cast<std::uint64_t>(tuple_size);
  const bool triangles = r == 3 && !bezier;
  for (std::uint64_t t = 0; t < pieces; ++t) {
    if (triangles) {
      writer.write_face(vertex(t, 0), vertex(t, 1), vertex(t, 2));
    } else if (r >= 2) {
      for (std::uint64_t v = 0; v + 1 < r; ++v) writer.write_edge(vertex(t, v), vertex(t, v + 1));
      if (!bezier && r >= 3) writer.write_edge(vertex(t, r - 1), vertex(t, 0));
    }
  }
}

}  // namespace

void write_ply_piece_elements(PlyWriter& writer, std::uint64_t pieces, int tuple_size,
                              bool bezier) {
  const auto r = static_cast<std::uint64_t>(tuple_size);
  write_elements(writer, pieces, tuple_size, bezier,
                 [r](std::uint64_t t, std::uint64_t v) { return t * r + v; });
}

void write_ply_indexed(std::FILE* out, const IndexedPieces& mesh, Precision precision,
                       const std::string& label, bool bezier) {
  PlyLayout layout =
      ply_pieces_layout(mesh.piece_count(), mesh.tuple_size, mesh.dim, bezier, precision);
  layout.vertices = mesh.parent_count() * static_cast<std::uint64_t>(mesh.rows);
  layout.comment = "subdiv indexed mesh: " + std::to_string(mesh.piece_count()) + " pieces of " +
                   std::to_string(mesh.tuple_size) + " points over " + std::to_string(mesh.rows) +
                   " points per parent, dim " + std::to_string(mesh.dim);
  PlyWriter writer(out, layout, label);
  writer.write_vertices(mesh.coords);
  write_elements(writer, mesh.piece_count(), mesh.tuple_size, bezier,
                 [&mesh](std::uint64_t t, std::uint64_t v) {
                   return static_cast<std::uint64_t>(mesh.vertex(t, static_cast<int>(v)));
                 });
  writer.finish();
}

std::uint64_t ply_curve_edge_count(const CurveBatch& batch) {
  return ply_curves_layout(batch.point_count(), batch.dim, batch.offsets, batch.closed,
                           Precision::F32)
      .edges;
}

void write_ply_curves(std::FILE* out, const CurveBatch& batch, Precision precision,
                      const std::string& label) {
  PlyWriter writer(
      out,
      ply_curves_layout(batch.point_count(), batch.dim, batch.offsets, batch.closed, precision),
      label);
  writer.write_vertices(batch.coords);
  write_ply_curve_edges(writer, batch.offsets, batch.closed);
  writer.finish();
}

std::uint64_t ply_piece_edge_count(const PieceBatch& batch, bool bezier) {
  return ply_pieces_layout(batch.piece_count(), batch.tuple_size, batch.dim, bezier, Precision::F32)
      .edges;
}

void write_ply_pieces(std::FILE* out, const PieceBatch& batch, Precision precision,
                      const std::string& label, bool bezier) {
  const std::uint64_t pieces = batch.piece_count();
  const PlyLayout layout =
      ply_pieces_layout(pieces, batch.tuple_size, batch.dim, bezier, precision);
  PlyWriter writer(out, layout, label);
  writer.write_vertices(std::span<const double>(batch.coords.data(), layout.vertices * layout.dim));
  write_ply_piece_elements(writer, pieces, batch.tuple_size, bezier);
  writer.finish();
}

}  // namespace subdiv::host
