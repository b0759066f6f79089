#include "outputs/csv_writer.hpp"

#include <stdexcept>
#include <string>

#include "outputs/number_format.hpp"
#include "outputs/result_writer.hpp"

namespace subdiv::host {

void CurveColumns::put(std::FILE* out, const ResultLayout& layout, std::uint64_t point) {
  while (point >= layout.offsets[curve + 1]) ++curve;
  std::fprintf(out, "%zu,%llu", curve,
               static_cast<unsigned long long>(point - layout.offsets[curve]));
}

void PieceColumns::begin(const ResultLayout& layout) {
  r = static_cast<std::uint64_t>(layout.tuple_size);
  per_root = layout.roots > 0 ? layout.pieces / layout.roots : 0;
}

void PieceColumns::put(std::FILE* out, const ResultLayout&, std::uint64_t point) const {
  const std::uint64_t piece = point / r;
  std::fprintf(out, "%llu,%llu,%llu", static_cast<unsigned long long>(piece / per_root),
               static_cast<unsigned long long>(piece % per_root),
               static_cast<unsigned long long>(point % r));
}

CurveColumns csv_columns(const CurveJob&) { return {}; }
PieceColumns csv_columns(const PieceJob&) { return {}; }

CsvWriter::CsvWriter(std::FILE* out, const Job& job, int digits, bool level_column)
    : out_(out),
      columns_(job.visit([](const auto& family) {
        return std::variant<CurveColumns, PieceColumns>(csv_columns(family));
      })),
      dim_(job.dim()),
      digits_(digits),
      level_column_(level_column) {}

void CsvWriter::header() {
  static const char* const axes[] = {"x", "y", "z", "w"};
  if (level_column_) std::fputs("level,", out_);
  std::fputs(std::visit([](const auto& columns) { return columns.kHeader; }, columns_), out_);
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
  std::visit([&](auto& columns) { columns.begin(layout_); }, columns_);
}

void CsvWriter::write(std::span<const double> coords) {
  const auto dim = static_cast<std::size_t>(dim_);
  if (point_ + coords.size() / dim > layout_.points)
    throw std::logic_error("CsvWriter: more points than the layout's " +
                           std::to_string(layout_.points));
  std::visit(
      [&](auto& columns) {
        for (std::size_t at = 0; at + dim <= coords.size(); at += dim, ++point_) {
          if (level_column_) std::fprintf(out_, "%d,", level_);
          columns.put(out_, layout_, point_);
          for (std::size_t d = 0; d < dim; ++d) {
            std::fputc(',', out_);
            put_number(out_, coords[at + d], digits_);
          }
          std::fputc('\n', out_);
        }
      },
      columns_);
}

void CsvWriter::finish() const {
  if (point_ != layout_.points)
    throw std::logic_error("CsvWriter: " + std::to_string(point_) +
                           " points written, the layout has " + std::to_string(layout_.points));
}

void write_csv(std::FILE* out, const Job& job, const JobResult& result, int digits,
               bool all_levels) {
  CsvWriter writer(out, job, digits, all_levels);
  writer.header();
  visit_result(job, result, [&](const auto& family, const auto& levels) {
    const std::size_t count = levels.size();
    for (std::size_t b = all_levels ? 0 : count - 1; b < count; ++b) {
      writer.begin_level(layout_of(family, levels[b]),
                         all_levels ? static_cast<int>(b) : job.levels);
      writer.write(levels[b].coords);
      writer.finish();
    }
  });
}

}  // namespace subdiv::host
