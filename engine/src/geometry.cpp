// The flat batch layouts: one coordinate array plus offsets, so a batch uploads in one copy.
#include "subdiv/geometry.hpp"

#include <string>

#include "subdiv/error.hpp"

namespace subdiv {

void CurveBatch::add_curve(std::span<const double> curve_coords, bool is_closed) {
  if (dim < 1) throw InputError("curve batch dimension " + std::to_string(dim) + " must be >= 1");
  const std::size_t d = static_cast<std::size_t>(dim);
  if (curve_coords.size() % d != 0)
    throw InputError("curves[" + std::to_string(curve_count()) +
                     "]: " + std::to_string(curve_coords.size()) +
                     " coordinates, not a multiple of dim " + std::to_string(dim));
  coords.insert(coords.end(), curve_coords.begin(), curve_coords.end());
  offsets.push_back(offsets.back() + curve_coords.size() / d);
  closed.push_back(is_closed ? 1 : 0);
}

std::span<const double> CurveBatch::curve(std::size_t c) const {
  const std::size_t d = static_cast<std::size_t>(dim);
  return std::span<const double>(coords).subspan(offsets[c] * d, curve_size(c) * d);
}

std::span<const double> PieceBatch::piece(std::size_t t) const {
  const std::size_t size = static_cast<std::size_t>(tuple_size) * static_cast<std::size_t>(dim);
  return std::span<const double>(coords).subspan(t * size, size);
}

PieceBatch IndexedPieces::pieces() const {
  PieceBatch batch;
  batch.dim = dim;
  batch.tuple_size = tuple_size;
  const auto d = static_cast<std::size_t>(dim);
  batch.coords.reserve(piece_count() * static_cast<std::size_t>(tuple_size) * d);
  for (std::size_t t = 0; t < piece_count(); ++t)
    for (int v = 0; v < tuple_size; ++v) {
      const double* point = coords.data() + vertex(t, v) * d;
      batch.coords.insert(batch.coords.end(), point, point + d);
    }
  return batch;
}

}  // namespace subdiv
