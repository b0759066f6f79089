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
// Pieces: [pieces, r, dim].
class NpyResultWriter : public ResultWriter {
 public:
  NpyResultWriter(const OutputFiles& files, Precision precision)
      : files_(files), precision_(precision) {}

  void begin(const ResultLayout& layout) override {
    const auto dim = static_cast<std::uint64_t>(layout.dim);
    if (layout.tuple_size == 0) {
      NpyWriter offsets(files_.stream(1), NpyType::I8, {layout.offsets.size()}, files_.label(1));
      offsets.write(std::span<const std::size_t>(layout.offsets));
      offsets.finish();
      points_.emplace(files_.stream(0), npy_float_type(precision_),
                      std::vector<std::uint64_t>{layout.points, dim}, files_.label(0));
    } else {
      points_.emplace(files_.stream(0), npy_float_type(precision_),
                      std::vector<std::uint64_t>{
                          layout.pieces, static_cast<std::uint64_t>(layout.tuple_size), dim},
                      files_.label(0));
    }
  }
  void write(std::span<const double> coords) override { points_->write(coords); }
  void finish() override { points_->finish(); }

 private:
  const OutputFiles& files_;
  Precision precision_;
  std::optional<NpyWriter> points_;
};

// Vertices as they come; the faces (segments among them), which follow from the layout, at the end.
class PlyResultWriter : public ResultWriter {
 public:
  PlyResultWriter(const OutputFiles& files, const Job& job, Precision precision)
      : files_(files), job_(job), precision_(precision) {}

  void begin(const ResultLayout& layout) override {
    layout_ = layout;
    const PlyLayout ply = layout.tuple_size == 0
                              ? ply_curves_layout(layout.points, layout.dim, layout.offsets,
                                                  job_.curves.closed, precision_)
                              : ply_pieces_layout(layout.pieces, layout.tuple_size, layout.dim,
                                                  job_.piece, precision_);
    writer_.emplace(files_.stream(0), ply, files_.label(0));
  }
  void write(std::span<const double> coords) override { writer_->write_vertices(coords); }
  void finish() override {
    if (layout_.tuple_size == 0)
      write_ply_curve_edges(*writer_, layout_.offsets, job_.curves.closed);
    else
      write_ply_piece_elements(*writer_, layout_.pieces, layout_.tuple_size, job_.piece);
    writer_->finish();
  }

 private:
  const OutputFiles& files_;
  const Job& job_;
  Precision precision_;
  ResultLayout layout_;
  std::optional<PlyWriter> writer_;
};

// The data as it comes; the offsets (curves) and the sidecar, from the layout, up front.
class RawResultWriter : public ResultWriter {
 public:
  RawResultWriter(const OutputFiles& files, const Job& job, Precision precision)
      : files_(files), job_(job), precision_(precision) {}

  void begin(const ResultLayout& layout) override {
    const nlohmann::json extra = {
        {"scheme", job_.scheme_name()}, {"level", job_.levels}, {"spec", job_.label}};
    const std::string data_name = file_name(files_.path(0));
    const std::size_t sidecar = files_.size() - 1;
    nlohmann::json description;
    if (layout.tuple_size == 0) {
      ScalarWriter offsets(files_.stream(1), NpyType::I8, layout.offsets.size(), files_.label(1));
      offsets.write(std::span<const std::size_t>(layout.offsets));
      offsets.finish();
      description = raw_curves_sidecar(layout.points, layout.dim, layout.offsets.size() - 1,
                                       precision_, data_name, file_name(files_.path(1)), extra);
    } else {
      description = raw_pieces_sidecar(layout.pieces, layout.tuple_size, layout.dim, precision_,
                                       data_name, extra);
    }
    write_raw_sidecar(files_.stream(sidecar), description, files_.label(sidecar));
    data_.emplace(files_.stream(0), npy_float_type(precision_),
                  layout.points * static_cast<std::uint64_t>(layout.dim), files_.label(0));
  }
  void write(std::span<const double> coords) override { data_->write(coords); }
  void finish() override { data_->finish(); }

 private:
  const OutputFiles& files_;
  const Job& job_;
  Precision precision_;
  std::optional<ScalarWriter> data_;
};

class CsvResultWriter : public ResultWriter {
 public:
  CsvResultWriter(const OutputFiles& files, const Job& job, int digits)
      : job_(job), csv_(files.stream(0), job.family, job.dim(), digits, false) {}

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
  switch (format) {
    case Format::Npy:
      return std::make_unique<NpyResultWriter>(files, numbers.precision);
    case Format::Ply:
      return std::make_unique<PlyResultWriter>(files, job, numbers.precision);
    case Format::Raw:
      return std::make_unique<RawResultWriter>(files, job, numbers.precision);
    case Format::Csv:
      return std::make_unique<CsvResultWriter>(files, job, numbers.digits);
    case Format::Svg:
    case Format::Obj:
      break;
  }
  throw std::logic_error(std::string("make_result_writer: ") + format_name(format) +
                         " needs the whole result");
}

ResultLayout layout_of(const CurveBatch& batch) {
  ResultLayout layout;
  layout.dim = batch.dim;
  layout.points = batch.point_count();
  layout.offsets.assign(batch.offsets.begin(), batch.offsets.end());
  return layout;
}

ResultLayout layout_of(const PieceBatch& batch, std::uint64_t roots) {
  ResultLayout layout;
  layout.dim = batch.dim;
  layout.tuple_size = batch.tuple_size;
  layout.pieces = batch.piece_count();
  layout.points = layout.pieces * static_cast<std::uint64_t>(batch.tuple_size);
  layout.roots = roots;
  return layout;
}

}  // namespace subdiv::host
