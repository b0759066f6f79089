#include "outputs/obj_writer.hpp"

#include <array>
#include <bit>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "outputs/number_format.hpp"

namespace subdiv::host {

namespace {

// A vertex's coordinates as bit patterns: equal keys mean bit-identical points.
using VertexKey = std::array<std::uint64_t, 4>;

struct VertexKeyHash {
  std::size_t operator()(const VertexKey& key) const noexcept {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (std::uint64_t word : key) {
      h ^= word + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
      h *= 0xbf58476d1ce4e5b9ull;
    }
    return static_cast<std::size_t>(h ^ (h >> 31));
  }
};

// Assigns 1-based OBJ indices to welded vertices, writing each "v" line the first time.
class Welder {
 public:
  Welder(std::FILE* out, int dim, int digits) : out_(out), dim_(dim), digits_(digits) {}

  std::uint64_t index(const double* p) {
    VertexKey key{};
    for (int d = 0; d < dim_; ++d)
      key[static_cast<std::size_t>(d)] = std::bit_cast<std::uint64_t>(p[d] + 0.0);
    const auto [it, inserted] = indices_.try_emplace(key, indices_.size() + 1);
    if (inserted) {
      std::fputc('v', out_);
      for (int d = 0; d < 3; ++d) {
        std::fputc(' ', out_);
        put_number(out_, d < dim_ ? p[d] : 0.0, digits_);
      }
      std::fputc('\n', out_);
    }
    return it->second;
  }

 private:
  std::FILE* out_;
  int dim_;
  int digits_;
  std::unordered_map<VertexKey, std::uint64_t, VertexKeyHash> indices_;
};

void put_element(std::FILE* out, char kind, const std::vector<std::uint64_t>& indices) {
  std::fputc(kind, out);
  for (std::uint64_t i : indices) std::fprintf(out, " %llu", static_cast<unsigned long long>(i));
  std::fputc('\n', out);
}

// Curves as lines over the welded vertices (a closed curve returns to its first vertex).
void write_family(std::FILE* out, Welder& welder, const CurveJob&, const CurveBatch& batch) {
  const std::size_t dim = static_cast<std::size_t>(batch.dim);
  std::vector<std::uint64_t> ids;
  for (std::size_t i = 0; i < batch.point_count(); ++i)
    ids.push_back(welder.index(&batch.coords[i * dim]));
  for (std::size_t c = 0; c < batch.curve_count(); ++c) {
    std::vector<std::uint64_t> line(
        ids.begin() + static_cast<std::ptrdiff_t>(batch.offsets[c]),
        ids.begin() + static_cast<std::ptrdiff_t>(batch.offsets[c + 1]));
    if (batch.closed[c] && line.size() > 1) line.push_back(line.front());
    if (line.size() >= 2) put_element(out, 'l', line);
  }
}

// Each piece as its PieceKind's faces and lines over the welded vertices.
void write_family(std::FILE* out, Welder& welder, const PieceJob& job, const PieceBatch& batch) {
  const std::size_t dim = static_cast<std::size_t>(batch.dim);
  const std::size_t r = static_cast<std::size_t>(batch.tuple_size);
  const std::size_t points = batch.piece_count() * r;
  std::vector<std::uint64_t> ids;
  ids.reserve(points);
  for (std::size_t i = 0; i < points; ++i) ids.push_back(welder.index(&batch.coords[i * dim]));
  const std::vector<PieceElement> elements = piece_elements(job.piece, batch.tuple_size);
  std::vector<std::uint64_t> element;
  for (std::size_t t = 0; t < batch.piece_count(); ++t)
    for (const PieceElement& e : elements) {
      element.clear();
      for (const int v : e.vertices) element.push_back(ids[t * r + static_cast<std::size_t>(v)]);
      put_element(out, e.face ? 'f' : 'l', element);
    }
}

}  // namespace

void write_obj(std::FILE* out, const Job& job, const JobResult& result, int digits) {
  const int dim = job.dim();
  std::fprintf(out, "# subdiv: %s, %s, %d levels\n", job.label.c_str(), job.scheme_name().c_str(),
               job.levels);
  if (dim == 4) std::fputs("# 4-D points: the w coordinate is not written\n", out);
  Welder welder(out, dim, digits);
  // All vertices first (welded), then the elements over them.
  visit_result(job, result, [&](const auto& family, const auto& levels) {
    write_family(out, welder, family, levels.back());
  });
}

}  // namespace subdiv::host
