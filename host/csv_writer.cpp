#include "csv_writer.hpp"

#include "number_format.hpp"

namespace subdiv::host {

namespace {

void put_header(std::FILE* out, bool all_levels, const char* index_columns, int dim) {
  static const char* const axes[] = {"x", "y", "z", "w"};
  if (all_levels) std::fputs("level,", out);
  std::fputs(index_columns, out);
  for (int d = 0; d < dim; ++d) {
    std::fputc(',', out);
    std::fputs(axes[d], out);
  }
  std::fputc('\n', out);
}

// Writes "a,b,c," style integer prefix then the coordinates and a newline.
void put_point(std::FILE* out, const double* p, int dim, int digits) {
  for (int d = 0; d < dim; ++d) {
    std::fputc(',', out);
    put_number(out, p[d], digits);
  }
  std::fputc('\n', out);
}

}  // namespace

void write_csv(std::FILE* out, const Job& job, const JobResult& result, int digits,
               bool all_levels) {
  const int dim = job.dim();
  const std::size_t count = result.level_count();
  const std::size_t first = all_levels ? 0 : count - 1;
  // The level number of result batch b (all_levels returns levels 0..L; otherwise only L).
  const auto level_of = [&](std::size_t b) {
    return all_levels ? static_cast<int>(b) : job.levels;
  };
  if (job.family == Family::Curves) {
    put_header(out, all_levels, "curve,index", dim);
    for (std::size_t b = first; b < count; ++b) {
      const CurveBatch& batch = result.curves[b];
      for (std::size_t c = 0; c < batch.curve_count(); ++c) {
        for (std::size_t i = batch.offsets[c]; i < batch.offsets[c + 1]; ++i) {
          if (all_levels) std::fprintf(out, "%d,", level_of(b));
          std::fprintf(out, "%zu,%zu", c, i - batch.offsets[c]);
          put_point(out, &batch.coords[i * static_cast<std::size_t>(dim)], dim, digits);
        }
      }
    }
    return;
  }
  put_header(out, all_levels, "root,piece,vertex", dim);
  const std::size_t roots = job.pieces.piece_count();
  const std::size_t r = static_cast<std::size_t>(job.pieces.tuple_size);
  for (std::size_t b = first; b < count; ++b) {
    const PieceBatch& batch = result.pieces[b];
    const std::size_t per_root = roots > 0 ? batch.piece_count() / roots : 0;
    for (std::size_t t = 0; t < batch.piece_count(); ++t) {
      for (std::size_t v = 0; v < r; ++v) {
        if (all_levels) std::fprintf(out, "%d,", level_of(b));
        std::fprintf(out, "%zu,%zu,%zu", t / per_root, t % per_root, v);
        put_point(out, &batch.coords[(t * r + v) * static_cast<std::size_t>(dim)], dim, digits);
      }
    }
  }
}

}  // namespace subdiv::host
