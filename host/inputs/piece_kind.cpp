#include "inputs/piece_kind.hpp"

#include "inputs/json_field.hpp"

namespace subdiv::host {

const char* piece_kind_name(PieceKind kind) {
  switch (kind) {
    case PieceKind::Polyline:
      return "polyline";
    case PieceKind::Polygon:
      return "polygon";
    case PieceKind::Tetrahedron:
      return "tetrahedron";
  }
  return "polygon";
}

PieceKind default_piece_kind(bool bezier, int tuple_size, int dim) {
  if (bezier) return PieceKind::Polyline;
  return tuple_size == 4 && dim >= 3 ? PieceKind::Tetrahedron : PieceKind::Polygon;
}

PieceKind parse_piece_kind(const Field& field, int tuple_size) {
  const std::string text = field.string();
  const char* const expected = "\"polyline\", \"polygon\" or \"tetrahedron\"";
  if (text == "polyline") return PieceKind::Polyline;
  if (text == "polygon") return PieceKind::Polygon;
  if (text != "tetrahedron") field.fail_expected(expected);
  if (tuple_size != 4)
    field.fail("a tetrahedron is a piece of 4 points; the scheme's pieces have " +
               std::to_string(tuple_size) + " (use \"polygon\" or \"polyline\")");
  return PieceKind::Tetrahedron;
}

std::vector<PieceElement> piece_elements(PieceKind kind, int tuple_size) {
  std::vector<int> all;
  for (int v = 0; v < tuple_size; ++v) all.push_back(v);
  if (tuple_size < 2) return {};
  switch (kind) {
    case PieceKind::Polyline:
      return {{false, all}};
    case PieceKind::Polygon:
      return {{tuple_size >= 3, all}};
    case PieceKind::Tetrahedron:
      return {{true, {0, 2, 1}}, {true, {0, 1, 3}}, {true, {0, 3, 2}}, {true, {1, 2, 3}}};
  }
  return {};
}

}  // namespace subdiv::host
