#include "outputs/npy_writer.hpp"

#include <cctype>
#include <limits>
#include <stdexcept>

#include "outputs/output_file.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

std::string npy_header(NpyType type, const std::vector<std::uint64_t>& shape) {
  const std::string dict = std::string("{'descr': '") + npy_descr(type) +
                           "', 'fortran_order': False, 'shape': " + shape_text(shape) + ", }";
  // Version 1.0 has a 2-byte length after 8 bytes of magic and version; 2.0 a 4-byte one. The
  // whole header, newline included, is padded with spaces to a multiple of 64 bytes.
  const auto padded = [&](std::size_t prefix) {
    const std::size_t unpadded = prefix + dict.size() + 1;
    return dict.size() + (64 - unpadded % 64) % 64;  // dict plus spaces, before the newline
  };
  std::size_t prefix = kNpyMagicSize + 4;
  int major = 1;
  if (padded(prefix) + 1 > 0xFFFF) {
    prefix = kNpyMagicSize + 6;
    major = 2;
  }
  const std::size_t body = padded(prefix) + 1;
  std::string header(kNpyMagic, kNpyMagicSize);
  header += static_cast<char>(major);
  header += '\0';
  for (std::size_t b = 0; b < prefix - kNpyMagicSize - 2; ++b)
    header += static_cast<char>((body >> (8 * b)) & 0xFF);
  header += dict;
  header.append(body - 1 - dict.size(), ' ');
  header += '\n';
  return header;
}

ScalarWriter::ScalarWriter(std::FILE* out, NpyType type, std::uint64_t count, std::string label)
    : sink_(out, std::move(label)), type_(type), count_(count) {}

void ScalarWriter::reserve(std::size_t n, const char* what) {
  if (n > count_ - written_)
    throw std::logic_error(sink_.label() + ": " + std::to_string(written_ + n) + " values " + what +
                           ", over the " + std::to_string(count_) + " promised");
  written_ += n;
}

void ScalarWriter::write(std::span<const double> values) {
  if (!npy_is_float(type_))
    throw std::logic_error(sink_.label() + ": floats written to an integer array");
  reserve(values.size(), "written");
  if (type_ == NpyType::F4) {
    for (double v : values) sink_.put(static_cast<float>(v));
  } else {
    for (double v : values) sink_.put(v);
  }
}

void ScalarWriter::write(std::span<const std::size_t> values) {
  if (npy_is_float(type_) || npy_is_byte(type_))
    throw std::logic_error(sink_.label() + ": integers written to a float or flag array");
  reserve(values.size(), "written");
  const auto check = [&](std::size_t v, std::uint64_t max) {
    if (v > max)
      throw std::logic_error(sink_.label() + ": value " + std::to_string(v) + " out of range for " +
                             npy_descr(type_));
  };
  for (std::size_t v : values) {
    switch (type_) {
      case NpyType::I4:
        check(v, std::numeric_limits<std::int32_t>::max());
        sink_.put(static_cast<std::int32_t>(v));
        break;
      case NpyType::U4:
        check(v, std::numeric_limits<std::uint32_t>::max());
        sink_.put(static_cast<std::uint32_t>(v));
        break;
      case NpyType::I8:
        check(v, std::numeric_limits<std::int64_t>::max());
        sink_.put(static_cast<std::int64_t>(v));
        break;
      default:
        sink_.put(static_cast<std::uint64_t>(v));
        break;
    }
  }
}

void ScalarWriter::write(std::span<const std::uint8_t> values) {
  if (!npy_is_byte(type_))
    throw std::logic_error(sink_.label() + ": bytes written to a wider array");
  reserve(values.size(), "written");
  for (std::uint8_t v : values)
    sink_.put(static_cast<std::uint8_t>(type_ == NpyType::B1 ? (v != 0 ? 1 : 0) : v));
}

void ScalarWriter::finish() {
  if (written_ != count_)
    throw std::logic_error(sink_.label() + ": finished after " + std::to_string(written_) +
                           " values; " + std::to_string(count_) + " were promised");
  sink_.flush();
}

NpyWriter::NpyWriter(std::FILE* out, NpyType type, const std::vector<std::uint64_t>& shape,
                     std::string label)
    : ScalarWriter(out, type, npy_element_count(shape), std::move(label)) {
  const std::string header = npy_header(type, shape);
  sink_.bytes(header.data(), header.size());
}

CurveNpyWriter::CurveNpyWriter(std::FILE* points, std::FILE* offsets, std::uint64_t point_count,
                               int dim, std::uint64_t curve_count, Precision precision,
                               std::string points_label, std::string offsets_label)
    : dim_(dim),
      points_(points, npy_float_type(precision), {point_count, static_cast<std::uint64_t>(dim)},
              std::move(points_label)),
      offsets_(offsets, NpyType::I8, {curve_count + 1}, std::move(offsets_label)) {
  const std::size_t zero = 0;
  offsets_.write(std::span<const std::size_t>(&zero, 1));
}

void CurveNpyWriter::add(const CurveBatch& part) {
  if (part.dim != dim_)
    throw std::logic_error("CurveNpyWriter: a part of dim " + std::to_string(part.dim) +
                           " added to an output of dim " + std::to_string(dim_));
  points_.write(std::span<const double>(part.coords.data(),
                                        part.point_count() * static_cast<std::size_t>(dim_)));
  for (std::size_t c = 0; c < part.curve_count(); ++c) {
    total_ += part.curve_size(c);
    offsets_.write(std::span<const std::size_t>(&total_, 1));
  }
}

void CurveNpyWriter::finish() {
  points_.finish();
  offsets_.finish();
}

void write_curves_npy(std::FILE* points, std::FILE* offsets, const CurveBatch& batch,
                      Precision precision, const std::string& points_label,
                      const std::string& offsets_label) {
  CurveNpyWriter writer(points, offsets, batch.point_count(), batch.dim, batch.curve_count(),
                        precision, points_label, offsets_label);
  writer.add(batch);
  writer.finish();
}

void write_pieces_npy(std::FILE* out, const PieceBatch& batch, Precision precision,
                      const std::string& label) {
  NpyWriter writer(out, npy_float_type(precision),
                   {batch.piece_count(), static_cast<std::uint64_t>(batch.tuple_size),
                    static_cast<std::uint64_t>(batch.dim)},
                   label);
  writer.write(std::span<const double>(
      batch.coords.data(),
      batch.piece_count() * static_cast<std::size_t>(batch.tuple_size) * batch.dim));
  writer.finish();
}

std::string npy_offsets_path(const std::string& path) {
  const std::string tail = path.size() >= 4 ? path.substr(path.size() - 4) : std::string();
  std::string lower = tail;
  for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (lower == ".npy") return path.substr(0, path.size() - 4) + ".offsets" + tail;
  return path + ".offsets.npy";
}

void save_curves_npy(const std::string& path, const CurveBatch& batch, Precision precision) {
  if (path == "-")
    throw InputError("-o -: .npy curves need a file name (the offsets go to a second file)");
  const std::string offsets_path = npy_offsets_path(path);
  OutputFile points(path);
  OutputFile offsets(offsets_path);
  write_curves_npy(points.stream(), offsets.stream(), batch, precision, path, offsets_path);
  OutputFile::commit_all({&offsets, &points});
}

void save_pieces_npy(const std::string& path, const PieceBatch& batch, Precision precision) {
  OutputFile out(path);
  write_pieces_npy(out.stream(), batch, precision, path == "-" ? "stdout" : path);
  out.commit();
}

}  // namespace subdiv::host