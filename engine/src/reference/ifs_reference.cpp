// The CPU reference for tuple IFS: every piece T becomes the m pieces M_j T (docs/conventions.md),
// in plain double-precision loops.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "reference/levels.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"

namespace subdiv::reference {

std::vector<double> ifs_level(const IfsScheme& scheme, std::span<const double> coords, int dim) {
  scheme.validate();
  if (dim < 1) throw InputError("dimension " + std::to_string(dim) + " must be >= 1");
  const std::size_t r = static_cast<std::size_t>(scheme.tuple_size);
  const std::size_t d = static_cast<std::size_t>(dim);
  const std::size_t m = static_cast<std::size_t>(scheme.map_count());
  if (coords.size() % (r * d) != 0)
    throw InputError(std::to_string(coords.size()) +
                     " coordinates, not a whole number of pieces of " + std::to_string(r) +
                     " points in dimension " + std::to_string(dim));
  const std::size_t pieces = coords.size() / (r * d);

  std::vector<double> out(pieces * m * r * d, 0.0);
  for (std::size_t t = 0; t < pieces; ++t) {
    const double* parent = coords.data() + t * r * d;
    for (std::size_t j = 0; j < m; ++j) {
      // Child j of piece t goes to index t*m + j: base-m digits of a leaf index, most
      // significant first, are the maps applied from the first level down.
      double* child = out.data() + (t * m + j) * r * d;
      for (std::size_t v = 0; v < r; ++v) {
        // Vertex v of child j is the new point rows[maps[j][v]] = sum_i rows[q][i] * parent_i.
        const std::size_t q = static_cast<std::size_t>(scheme.maps[j][v]);
        for (std::size_t c = 0; c < d; ++c) {
          double sum = 0.0;
          for (std::size_t i = 0; i < r; ++i) sum += scheme.rows[q * r + i] * parent[i * d + c];
          child[v * d + c] = sum;
        }
      }
    }
  }
  return out;
}

std::vector<double> ifs_rows(const IfsScheme& scheme, std::span<const double> coords, int dim) {
  scheme.validate();
  const std::size_t r = static_cast<std::size_t>(scheme.tuple_size);
  const std::size_t d = static_cast<std::size_t>(dim);
  const std::size_t p = static_cast<std::size_t>(scheme.row_count());
  if (dim < 1 || coords.size() % (r * d) != 0)
    throw InputError(std::to_string(coords.size()) +
                     " coordinates, not a whole number of pieces of " + std::to_string(r) +
                     " points in dimension " + std::to_string(dim));
  const std::size_t pieces = coords.size() / (r * d);
  std::vector<double> out(pieces * p * d, 0.0);
  for (std::size_t t = 0; t < pieces; ++t) {
    const double* parent = coords.data() + t * r * d;
    for (std::size_t q = 0; q < p; ++q)
      for (std::size_t c = 0; c < d; ++c) {
        double sum = 0.0;
        for (std::size_t i = 0; i < r; ++i) sum += scheme.rows[q * r + i] * parent[i * d + c];
        out[(t * p + q) * d + c] = sum;
      }
  }
  return out;
}

IndexedPieces refine_indexed(const IfsScheme& scheme, const PieceBatch& input, int levels) {
  if (levels < 1) throw InputError("an indexed mesh needs levels >= 1");
  const PieceBatch parents = refine_pieces(scheme, input, levels - 1).back();
  IndexedPieces mesh;
  mesh.dim = input.dim;
  mesh.tuple_size = scheme.tuple_size;
  mesh.rows = scheme.row_count();
  mesh.maps = scheme.maps;
  mesh.coords = ifs_rows(scheme, parents.coords, input.dim);
  return mesh;
}

std::vector<PieceBatch> refine_pieces(const IfsScheme& scheme, const PieceBatch& input, int levels,
                                      bool all_levels) {
  if (levels < 0) throw InputError("levels " + std::to_string(levels) + " must be >= 0");
  scheme.validate();
  if (input.tuple_size != scheme.tuple_size)
    throw InputError("pieces have " + std::to_string(input.tuple_size) + " points but '" +
                     scheme.name + "' needs tuples of " + std::to_string(scheme.tuple_size));

  return refine_levels(input, levels, all_levels, [&](const PieceBatch& previous) {
    PieceBatch next;
    next.dim = input.dim;
    next.tuple_size = input.tuple_size;
    next.coords = ifs_level(scheme, previous.coords, input.dim);
    return next;
  });
}

}  // namespace subdiv::reference
