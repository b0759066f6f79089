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

// The last level of an IFS job as an indexed mesh: for each piece of an earlier level (the
// "parents"), the distinct new points that make its descendants in the last level, once; the
// level's piece t*m' + j is parent t's points maps[j][0..r-1] (the same pattern for every
// parent). Point q of parent t has coords[(t*rows + q)*dim .. +dim-1]. The parents are the level
// before, with the scheme's own rows and maps (m' = m, rows = p); or, where the last two levels
// are fused (see IfsScheme::two_levels), the level two up, with the two-level scheme's (m' =
// m^2): fewer points still.
struct IndexedPieces {
  int dim = 2;
  int tuple_size = 3;                  // r
  int rows = 0;                        // p: points per parent
  std::vector<std::vector<int>> maps;  // m lists of r row indices
  std::vector<double> coords;

  std::size_t parent_count() const {
    return rows > 0 ? coords.size() / (static_cast<std::size_t>(rows) * dim) : 0;
  }
  std::size_t piece_count() const { return parent_count() * maps.size(); }
  // The point index of vertex v of piece `piece` of the level.
  std::size_t vertex(std::size_t piece, int v) const {
    const std::size_t m = maps.size();
    return piece / m * static_cast<std::size_t>(rows) +
           static_cast<std::size_t>(maps[piece % m][static_cast<std::size_t>(v)]);
  }
  // The level's pieces spelt out, each vertex looked up by its index (what refine() returns).
  PieceBatch pieces() const;
};

}  // namespace subdiv
