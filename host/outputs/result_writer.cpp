#include "outputs/result_writer.hpp"

#include <filesystem>
#include <optional>
#include <stdexcept>

#include "outputs/csv_writer.hpp"
#include "outputs/npy_writer.hpp"
#include "outputs/ply_writer.hpp"
#include "outputs/raw_writer.hpp"

namespace subdiv::host {

namespace {

std::string file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

// Curves: points [P, dim] and, written up front from the layout, offsets [C + 1] int64.
void begin_npy(const CurveJob&, const OutputFiles& files, const ResultLayout& layout,
               Precision precision, std::optional<NpyWriter>& points) {
  NpyWriter offsets(files.stream(1), NpyType::I8, {layout.offsets.size()}, files.label(1));
  offsets.write(std::span<const std::size_t>(layout.offsets));
  offsets.finish();
  points.emplace(files.stream(0), npy_float_type(precision),
                 std::vector<std::uint64_t>{layout.points, static_cast<std::uint64_t>(layout.dim)},
                 files.label(0));
}

// Pieces: [pieces, r, dim].
void begin_npy(const PieceJob&, const OutputFiles& files, const ResultLayout& layout,
               Precision precision, std::optional<NpyWriter>& points) {
  points.emplace(
      files.stream(0), npy_float_type(precision),
      std::vector<std::uint64_t>{layout.pieces, static_cast<std::uint64_t>(layout.tuple_size),
                                 static_cast<std::uint64_t>(layout.dim)},
      files.label(0));
}

template <typename F>
class NpyResultWriter : public ResultWriter {
 public:
  NpyResultWriter(const OutputFiles& files, const F& family, Precision precision)
      : files_(files), family_(family), precision_(precision) {}

  void begin(const ResultLayout& layout) override {
    begin_npy(family_, files_, layout, precision_, points_);
  }
  void write(std::span<const double> coords) override { points_->write(coords); }
  void finish() override { points_->finish(); }

 private:
  const OutputFiles& files_;
  const F& family_;
  Precision precision_;
  std::optional<NpyWriter> points_;
};

// Curves: each curve's segments (closed ones back to the start); pieces: their PieceKind's.
PlyLayout ply_layout(const CurveJob& job, const ResultLayout& layout, Precision precision) {
  return ply_curves_layout(layout.points, layout.dim, layout.offsets, job.batch.closed, precision);
}
PlyLayout ply_layout(const PieceJob& job, const ResultLayout& layout, Precision precision) {
  return ply_pieces_layout(layout.pieces, layout.tuple_size, layout.dim, job.piece, precision);
}
void write_ply_elements(PlyWriter& writer, const CurveJob& job, const ResultLayout& layout) {
  write_ply_curve_edges(writer, layout.offsets, job.batch.closed);
}
void write_ply_elements(PlyWriter& writer, const PieceJob& job, const ResultLayout& layout) {
  write_ply_piece_elements(writer, layout.pieces, layout.tuple_size, job.piece);
}

// Vertices as they come; the faces (segments among them), which follow from the layout, at the end.
template <typename F>
class PlyResultWriter : public ResultWriter {
 public:
  PlyResultWriter(const OutputFiles& files, const F& family, Precision precision)
      : files_(files), family_(family), precision_(precision) {}

  void begin(const ResultLayout& layout) override {
    layout_ = layout;
    writer_.emplace(files_.stream(0), ply_layout(family_, layout, precision_), files_.label(0));
  }
  void write(std::span<const double> coords) override { writer_->write_vertices(coords); }
  void finish() override {
    write_ply_elements(*writer_, family_, layout_);
    writer_->finish();
  }

 private:
  const OutputFiles& files_;
  const F& family_;
  Precision precision_;
  ResultLayout layout_;
  std::optional<PlyWriter> writer_;
};

// Curves: the offsets to their own file, and the sidecar naming both.
nlohmann::json raw_description(const CurveJob&, const OutputFiles& files,
                               const ResultLayout& layout, Precision precision,
                               const nlohmann::json& extra) {
  ScalarWriter offsets(files.stream(1), NpyType::I8, layout.offsets.size(), files.label(1));
  offsets.write(std::span<const std::size_t>(layout.offsets));
  offsets.finish();
  return raw_curves_sidecar(layout.points, layout.dim, layout.offsets.size() - 1, precision,
                            file_name(files.path(0)), file_name(files.path(1)), extra);
}
nlohmann::json raw_description(const PieceJob&, const OutputFiles& files,
                               const ResultLayout& layout, Precision precision,
                               const nlohmann::json& extra) {
  return raw_pieces_sidecar(layout.pieces, layout.tuple_size, layout.dim, precision,
                            file_name(files.path(0)), extra);
}

// The data as it comes; the offsets (curves) and the sidecar, from the layout, up front.
template <typename F>
class RawResultWriter : public ResultWriter {
 public:
  RawResultWriter(const OutputFiles& files, const Job& job, const F& family, Precision precision)
      : files_(files), job_(job), family_(family), precision_(precision) {}

  void begin(const ResultLayout& layout) override {
    const nlohmann::json extra = {
        {"scheme", job_.scheme_name()}, {"level", job_.levels}, {"spec", job_.label}};
    const std::size_t sidecar = files_.size() - 1;
    write_raw_sidecar(files_.stream(sidecar),
                      raw_description(family_, files_, layout, precision_, extra),
                      files_.label(sidecar));
    data_.emplace(files_.stream(0), npy_float_type(precision_),
                  layout.points * static_cast<std::uint64_t>(layout.dim), files_.label(0));
  }
  void write(std::span<const double> coords) override { data_->write(coords); }
  void finish() override { data_->finish(); }

 private:
  const OutputFiles& files_;
  const Job& job_;
  const F& family_;
  Precision precision_;
  std::optional<ScalarWriter> data_;
};

class CsvResultWriter : public ResultWriter {
 public:
  CsvResultWriter(const OutputFiles& files, const Job& job, int digits)
      : job_(job), csv_(files.stream(0), job, digits, false) {}

  void begin(const ResultLayout& layout) override {
    csv_.header();
    csv_.begin_level(layout, job_.levels);
  }
  void write(std::span<const double> coords) override { csv_.write(coords); }
  void finish() override { csv_.finish(); }

 private:
  const Job& job_;
  CsvWriter csv_;
};

}  // namespace

bool streams(Format format) { return format != Format::Svg && format != Format::Obj; }

std::unique_ptr<ResultWriter> make_result_writer(const OutputFiles& files, Format format,
                                                 const Job& job, const NumberSettings& numbers) {
  return job.visit([&](const auto& family) -> std::unique_ptr<ResultWriter> {
    using F = std::decay_t<decltype(family)>;
    switch (format) {
      case Format::Npy:
        return std::make_unique<NpyResultWriter<F>>(files, family, numbers.precision);
      case Format::Ply:
        return std::make_unique<PlyResultWriter<F>>(files, family, numbers.precision);
      case Format::Raw:
        return std::make_unique<RawResultWriter<F>>(files, job, family, numbers.precision);
      case Format::Csv:
        return std::make_unique<CsvResultWriter>(files, job, numbers.digits);
      case Format::Svg:
      case Format::Obj:
        break;
    }
    throw std::logic_error(std::string("make_result_writer: ") + format_name(format) +
                           " needs the whole result");
  });
}

ResultLayout layout_of(const CurveJob&, const CurveBatch& level) {
  ResultLayout layout;
  layout.dim = level.dim;
  layout.points = level.point_count();
  layout.offsets.assign(level.offsets.begin(), level.offsets.end());
  return layout;
}

ResultLayout layout_of(const PieceJob& job, const PieceBatch& level) {
  ResultLayout layout;
  layout.dim = level.dim;
  layout.tuple_size = level.tuple_size;
  layout.pieces = level.piece_count();
  layout.points = layout.pieces * static_cast<std::uint64_t>(level.tuple_size);
  layout.roots = job.batch.piece_count();
  return layout;
}

}  // namespace subdiv::host
