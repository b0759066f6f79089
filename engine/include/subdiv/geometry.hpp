// The data a job refines: batches of curves or of IFS pieces, coordinates stored flat.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace subdiv {

// Many curves of any lengths, open or closed, all of one dimension (1..4).
// Curve c is points offsets[c] .. offsets[c+1]-1; point i has coords[i*dim .. i*dim+dim-1].
struct CurveBatch {
  int dim = 2;
  std::vector<double> coords;
  std::vector<std::size_t> offsets{0};
  std::vector<std::uint8_t> closed;  // one flag per curve

  std::size_t curve_count() const { return closed.size(); }
  std::size_t point_count() const { return offsets.back(); }
  std::size_t curve_size(std::size_t c) const { return offsets[c + 1] - offsets[c]; }
  // Appends one curve; coordinates are dim per point.
  void add_curve(std::span<const double> curve_coords, bool is_closed);
  // The coordinates of curve c (curve_size(c) * dim values).
  std::span<const double> curve(std::size_t c) const;
};

// Many root pieces, each a tuple of `tuple_size` points of dimension `dim`.
// Piece t's vertex v has coords[(t*tuple_size + v)*dim .. +dim-1].
struct PieceBatch {
  int dim = 2;
  int tuple_size = 3;
  std::vector<double> coords;

  std::size_t piece_count() const {
    return coords.size() / (static_cast<std::size_t>(tuple_size) * dim);
  }
  std::span<const double> piece(std::size_t t) const;
};

}  // namespace subdiv
