// What a piece (a tuple of r points) is, for the formats that draw it (OBJ, PLY, SVG): the
// scheme cannot always tell, so the spec may say ("piece"), with defaults by scheme and shape.
#pragma once

#include <string>
#include <vector>

namespace subdiv::host {

class Field;

enum class PieceKind {
  Polyline,     // an open chain through the points: Bezier control polygons
  Polygon,      // a closed polygon (a face for r >= 3; one segment for r = 2)
  Tetrahedron,  // r = 4: four triangular faces and six edges
};

const char* piece_kind_name(PieceKind kind);

// Without "piece" in the spec: Bezier pieces are polylines, IFS pieces of 4 points in 3-D or 4-D
// tetrahedra, other IFS pieces polygons.
PieceKind default_piece_kind(bool bezier, int tuple_size, int dim);

// "piece": "polyline" | "polygon" | "tetrahedron"; a tetrahedron needs r = 4 (fails naming the
// field otherwise).
PieceKind parse_piece_kind(const Field& field, int tuple_size);

// One element a piece is drawn as: a face (a closed polygon of its vertices, in order) or an open
// line through them. Vertex numbers are within the piece (0 .. r-1).
struct PieceElement {
  bool face = false;
  std::vector<int> vertices;
};

// The elements of a piece of r points. A tetrahedron's faces are wound outwards when its points
// are in positive order (det(p1 - p0, p2 - p0, p3 - p0) > 0): (0 2 1), (0 1 3), (0 3 2), (1 2 3).
std::vector<PieceElement> piece_elements(PieceKind kind, int tuple_size);

}  // namespace subdiv::host
