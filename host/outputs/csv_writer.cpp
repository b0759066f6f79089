#include "outputs/csv_writer.hpp"

#include <stdexcept>
#include <string>

#include "outputs/number_format.hpp"
#include "outputs/result_writer.hpp"

namespace subdiv::host {

CsvWriter::CsvWriter(std::FILE* out, Family family, int dim, int digits, bool level_column)
    : out_(out), family_(family), dim_(dim), digits_(digits), level_column_(level_column) {}

void CsvWriter::header() {
  static const char* const axes[] = {"x", "y", "z", "w"};
  if (level_column_) std::fputs("level,", out_);
  std::fputs(family_ == Family::Curves ? "curve,index" : "root,piece,vertex", out_);
  for (int d = 0; d < dim_; ++d) {
    std::fputc(',', out_);
    std::fputs(axes[d], out_);
  }
  std::fputc('\n', out_);
}

void CsvWriter::begin_level(const ResultLayout& layout, int level) {
  layout_ = layout;
  level_ = level;
  point_ = 0;
  curve_ = 0;
}

void CsvWriter::write(std::span<const double> coords) {
  const auto dim = static_cast<std::size_t>(dim_);
  const auto r = static_cast<std::uint64_t>(layout_.tuple_size);
  const std::uint64_t per_root = layout_.roots > 0 ? layout_.pieces / layout_.roots : 0;
  if (point_ + coords.size() / dim > layout_.points)
    throw std::logic_error("CsvWriter: more points than the layout's " +
                           std::to_string(layout_.points));
  for (std::size_t at = 0; at + dim <= coords.size(); at += dim, ++point_) {
    if (level_column_) std::fprintf(out_, "%d,", level_);
    if (family_ == Family::Curves) {
      while (point_ >= layout_.offsets[curve_ + 1]) ++curve_;
      std::fprintf(out_, "%zu,%llu", curve_,
                   static_cast<unsigned long long>(point_ - layout_.offsets[curve_]));
    } else {
      const std::uint64_t piece = point_ / r;
      std::fprintf(out_, "%llu,%llu,%llu", static_cast<unsigned long long>(piece / per_root),
                   static_cast<unsigned long long>(piece % per_root),
                   static_cast<unsigned long long>(point_ % r));
    }
    for (std::size_t d = 0; d < dim; ++d) {
      std::fputc(',', out_);
      put_number(out_, coords[at + d], digits_);
    }
    std::fputc('\n', out_);
  }
}

void CsvWriter::finish() const {
  if (point_ != layout_.points)
    throw std::logic_error("CsvWriter: " + std::to_string(point_) +
                           " points written, the layout has " + std::to_string(layout_.points));
}

void write_csv(std::FILE* out, const Job& job, const JobResult& result, int digits,
               bool all_levels) {
  CsvWriter writer(out, job.family, job.dim(), digits, all_levels);
  writer.header();
  const std::size_t count = result.level_count();
  const std::uint64_t roots = job.pieces.piece_count();
  for (std::size_t b = all_levels ? 0 : count - 1; b < count; ++b) {
    const int level = all_levels ? static_cast<int>(b) : job.levels;
    if (job.family == Family::Curves) {
      writer.begin_level(layout_of(result.curves[b]), level);
      writer.write(result.curves[b].coords);
    } else {
      writer.begin_level(layout_of(result.pieces[b], roots), level);
      writer.write(result.pieces[b].coords);
    }
    writer.finish();
  }
}

}  // namespace subdiv::host
