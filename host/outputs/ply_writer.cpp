#include "outputs/ply_writer.hpp"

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

void PlyWriter::write_face(std::span<const std::uint64_t> indices) {
  if (vertices_ != layout_.vertices || faces_ == layout_.faces ||
      indices.size() > layout_.face_indices - face_indices_)
    throw std::logic_error(sink_.label() + ": face written out of order or over the count");
  if (indices.size() < 2 || indices.size() > 255)
    throw std::logic_error(sink_.label() + ": a face of " + std::to_string(indices.size()) +
                           " vertices");
  for (const std::uint64_t index : indices) check_index(index);
  sink_.put(static_cast<std::uint8_t>(indices.size()));
  for (const std::uint64_t index : indices) put_index(index);
  ++faces_;
  face_indices_ += indices.size();
}

void PlyWriter::write_segment(std::uint64_t a, std::uint64_t b) {
  const std::uint64_t pair[2] = {a, b};
  write_face(pair);
}

void PlyWriter::finish() {
  if (vertices_ != layout_.vertices || faces_ != layout_.faces ||
      face_indices_ != layout_.face_indices)
    throw std::logic_error(sink_.label() + ": finished with " + std::to_string(vertices_) +
                           " vertices, " + std::to_string(faces_) + " faces of " +
                           std::to_string(face_indices_) + " indices; the header promised " +
                           std::to_string(layout_.vertices) + ", " + std::to_string(layout_.faces) +
                           ", " + std::to_string(layout_.face_indices));
  sink_.flush();
}

std::uint64_t PlyLayout::body_bytes() const {
  const std::uint64_t scalar = precision == Precision::F64 ? 8 : 4;
  const std::uint64_t index = 4;  // int or uint
  return vertices * (dim == 4 ? 4 : 3) * scalar + faces + face_indices * index;
}

PlyLayout ply_curves_layout(std::uint64_t points, int dim, std::span<const std::size_t> offsets,
                            std::span<const std::uint8_t> closed, Precision precision) {
  PlyLayout layout;
  layout.vertices = points;
  layout.dim = dim;
  layout.precision = precision;
  for (std::size_t c = 0; c < closed.size(); ++c) {
    const std::size_t n = offsets[c + 1] - offsets[c];
    if (n >= 2) layout.faces += n - 1;
    if (closed[c] && n >= 3) ++layout.faces;
  }
  layout.face_indices = 2 * layout.faces;
  layout.comment =
      "subdiv curves: " + std::to_string(closed.size()) + " curves, dim " + std::to_string(dim);
  return layout;
}

void write_ply_curve_edges(PlyWriter& writer, std::span<const std::size_t> offsets,
                           std::span<const std::uint8_t> closed) {
  for (std::size_t c = 0; c < closed.size(); ++c) {
    const std::size_t first = offsets[c], end = offsets[c + 1];
    for (std::size_t i = first; i + 1 < end; ++i) writer.write_segment(i, i + 1);
    if (closed[c] && end - first >= 3) writer.write_segment(end - 1, first);
  }
}

PlyLayout ply_pieces_layout(std::uint64_t pieces, int tuple_size, int dim, PieceKind piece,
                            Precision precision) {
  const auto r = static_cast<std::uint64_t>(tuple_size);
  PlyLayout layout;
  layout.vertices = pieces * r;
  layout.dim = dim;
  layout.precision = precision;
  // A line of k vertices is k - 1 segments, a face one face of k.
  std::uint64_t faces = 0, indices = 0;
  for (const PieceElement& element : piece_elements(piece, tuple_size)) {
    const std::uint64_t k = element.vertices.size();
    faces += element.face ? 1 : k - 1;
    indices += element.face ? k : 2 * (k - 1);
  }
  layout.faces = pieces * faces;
  layout.face_indices = pieces * indices;
  layout.comment = "subdiv pieces: " + std::to_string(pieces) + " pieces of " + std::to_string(r) +
                   " points (" + piece_kind_name(piece) + "), dim " + std::to_string(dim);
  return layout;
}

namespace {

// The faces and segments of every piece, vertex v of piece t being vertex(t, v).
template <typename Vertex>
void write_elements(PlyWriter& writer, std::uint64_t pieces, int tuple_size, PieceKind piece,
                    Vertex vertex) {
  const std::vector<PieceElement> elements = piece_elements(piece, tuple_size);
  std::vector<std::uint64_t> face;
  for (std::uint64_t t = 0; t < pieces; ++t)
    for (const PieceElement& element : elements) {
      if (element.face) {
        face.clear();
        for (const int v : element.vertices) face.push_back(vertex(t, v));
        writer.write_face(face);
      } else {
        for (std::size_t i = 0; i + 1 < element.vertices.size(); ++i)
          writer.write_segment(vertex(t, element.vertices[i]), vertex(t, element.vertices[i + 1]));
      }
    }
}

}  // namespace

void write_ply_piece_elements(PlyWriter& writer, std::uint64_t pieces, int tuple_size,
                              PieceKind piece) {
  const auto r = static_cast<std::uint64_t>(tuple_size);
  write_elements(writer, pieces, tuple_size, piece,
                 [r](std::uint64_t t, int v) { return t * r + static_cast<std::uint64_t>(v); });
}

void write_ply_indexed(std::FILE* out, const IndexedPieces& mesh, Precision precision,
                       const std::string& label, PieceKind piece) {
  PlyLayout layout =
      ply_pieces_layout(mesh.piece_count(), mesh.tuple_size, mesh.dim, piece, precision);
  layout.vertices = mesh.parent_count() * static_cast<std::uint64_t>(mesh.rows);
  layout.comment = "subdiv indexed mesh: " + std::to_string(mesh.piece_count()) + " pieces of " +
                   std::to_string(mesh.tuple_size) + " points (" + piece_kind_name(piece) +
                   ") over " + std::to_string(mesh.rows) + " points per parent, dim " +
                   std::to_string(mesh.dim);
  PlyWriter writer(out, layout, label);
  writer.write_vertices(mesh.coords);
  write_elements(
      writer, mesh.piece_count(), mesh.tuple_size, piece,
      [&mesh](std::uint64_t t, int v) { return static_cast<std::uint64_t>(mesh.vertex(t, v)); });
  writer.finish();
}

std::uint64_t ply_curve_edge_count(const CurveBatch& batch) {
  return ply_curves_layout(batch.point_count(), batch.dim, batch.offsets, batch.closed,
                           Precision::F32)
      .faces;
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

void write_ply_pieces(std::FILE* out, const PieceBatch& batch, Precision precision,
                      const std::string& label, PieceKind piece) {
  const std::uint64_t pieces = batch.piece_count();
  const PlyLayout layout = ply_pieces_layout(pieces, batch.tuple_size, batch.dim, piece, precision);
  PlyWriter writer(out, layout, label);
  writer.write_vertices(std::span<const double>(batch.coords.data(), layout.vertices * layout.dim));
  write_ply_piece_elements(writer, pieces, batch.tuple_size, piece);
  writer.finish();
}

}  // namespace subdiv::host
