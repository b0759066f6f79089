#include "inputs/npy_reader.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string_view>

#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

constexpr std::uint64_t kMaxHeaderBytes = std::uint64_t{1} << 20;

std::string label_of(const std::filesystem::path& path, const std::string& label) {
  return label.empty() ? path.string() : label;
}

// A strict parser of the header dict NumPy writes, e.g.
//   {'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& label) : text_(text), label_(label) {}

  void parse(NpyHeader& header) {
    bool have_descr = false, have_order = false, have_shape = false;
    bool fortran = false;
    skip_space();
    expect('{', "'{'");
    skip_space();
    while (!peek('}')) {
      const std::string key = parse_string("a key in quotes");
      skip_space();
      expect(':', "':' after '" + key + "'");
      skip_space();
      bool* seen = nullptr;
      if (key == "descr") {
        if (peek('[') || peek('('))
          throw InputError(label_ + ": dtype is a structured (record) type; expected a plain " +
                           "scalar type such as '<f8'");
        header.descr = parse_string("the dtype in quotes");
        seen = &have_descr;
      } else if (key == "fortran_order") {
        fortran = parse_bool();
        seen = &have_order;
      } else if (key == "shape") {
        header.shape = parse_shape();
        seen = &have_shape;
      } else {
        throw InputError(label_ + ": header key '" + key +
                         "' not recognised; expected 'descr', 'fortran_order' and 'shape'");
      }
      if (*seen) throw InputError(label_ + ": header key '" + key + "' given twice");
      *seen = true;
      skip_space();
      if (peek(',')) {
        ++pos_;
        skip_space();
      } else if (!peek('}')) {
        fail("',' or '}'");
      }
    }
    ++pos_;
    skip_space();
    if (pos_ != text_.size()) fail("the end of the header after '}'");
    for (const auto& [seen, key] :
         {std::pair{have_descr, "descr"}, std::pair{have_order, "fortran_order"},
          std::pair{have_shape, "shape"}})
      if (!seen)
        throw InputError(label_ + ": header has no '" + key +
                         "'; expected 'descr', 'fortran_order' and 'shape'");
    if (fortran) throw InputError(label_ + ": fortran_order is True; expected False (C order)");
  }

 private:
  [[noreturn]] void fail(const std::string& expected) const {
    throw InputError(label_ + ": malformed header at character " + std::to_string(pos_) +
                     ": expected " + expected);
  }
  bool peek(char c) const { return pos_ < text_.size() && text_[pos_] == c; }
  void expect(char c, const std::string& what) {
    if (!peek(c)) fail(what);
    ++pos_;
  }
  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\n' ||
                                   text_[pos_] == '\t' || text_[pos_] == '\r'))
      ++pos_;
  }
  std::string parse_string(const std::string& what) {
    if (!peek('\'') && !peek('"')) fail(what);
    const char quote = text_[pos_++];
    const std::size_t end = text_.find(quote, pos_);
    if (end == std::string_view::npos) fail(std::string("a closing ") + quote);
    std::string value(text_.substr(pos_, end - pos_));
    if (value.find('\\') != std::string::npos) fail("a string without escapes");
    pos_ = end + 1;
    return value;
  }
  bool parse_bool() {
    if (text_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (text_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    fail("True or False for 'fortran_order'");
  }
  std::uint64_t parse_integer() {
    if (pos_ >= text_.size() || !std::isdigit(static_cast<unsigned char>(text_[pos_])))
      fail("a non-negative integer in 'shape'");
    std::uint64_t value = 0;
    while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
      const auto digit = static_cast<std::uint64_t>(text_[pos_] - '0');
      if (value > (std::numeric_limits<std::uint64_t>::max() - digit) / 10)
        throw InputError(label_ + ": shape entry too large");
      value = value * 10 + digit;
      ++pos_;
    }
    if (peek('L')) ++pos_;  // Python 2 long integers, as old NumPy wrote them
    return value;
  }
  std::vector<std::uint64_t> parse_shape() {
    std::vector<std::uint64_t> shape;
    expect('(', "'(' to open 'shape'");
    skip_space();
    bool trailing_comma = false;
    while (!peek(')')) {
      shape.push_back(parse_integer());
      skip_space();
      trailing_comma = false;
      if (peek(',')) {
        ++pos_;
        trailing_comma = true;
        skip_space();
      } else if (!peek(')')) {
        fail("',' or ')' in 'shape'");
      }
    }
    if (shape.size() == 1 && !trailing_comma)
      fail("',' after the only entry of 'shape', as in (5,)");
    ++pos_;
    return shape;
  }

  std::string_view text_;
  const std::string& label_;
  std::size_t pos_ = 0;
};

// An open .npy file whose header has been read and checked.
class NpyFile {
 public:
  NpyFile(const std::filesystem::path& path, const std::string& label)
      : label_(label_of(path, label)) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status))
      throw InputError(
          label_ + ": cannot open: " + (ec ? ec.message() : std::string(std::strerror(ENOENT))));
    if (!std::filesystem::is_regular_file(status))
      throw InputError(label_ + ": not a regular file; expected a .npy file");
    const std::uint64_t size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(label_ + ": cannot read its size: " + ec.message());
    file_.reset(std::fopen(path.c_str(), "rb"));
    if (!file_) throw InputError(label_ + ": cannot open: " + std::strerror(errno));
    read_header(size);
  }

  const NpyHeader& header() const { return header_; }
  const std::string& label() const { return label_; }

  // Requires the element type to be one of `allowed`; returns it.
  NpyType require_type(std::initializer_list<NpyType> allowed, const char* expected) const {
    if (header_.type)
      for (NpyType t : allowed)
        if (*header_.type == t) return t;
    throw InputError(label_ + ": dtype '" + header_.descr + "' not supported; expected " +
                     expected);
  }

  // Calls sink(index, value) for each element, converted to T, in file order.
  template <class T, class Sink>
  void read_all(Sink&& sink) {
    const NpyType type = *header_.type;
    const std::size_t item = npy_item_size(type);
    std::vector<unsigned char> buffer(std::size_t{1} << 16);
    const std::size_t per_chunk = buffer.size() / item;
    std::uint64_t index = 0;
    const std::uint64_t total = header_.count();
    while (index < total) {
      const std::size_t n =
          static_cast<std::size_t>(std::min<std::uint64_t>(per_chunk, total - index));
      if (std::fread(buffer.data(), item, n, file_.get()) != n)
        throw InputError(label_ + ": read failed after " + std::to_string(index) + " of " +
                         std::to_string(total) + " values");
      for (std::size_t k = 0; k < n; ++k)
        sink(index + k, decode<T>(type, buffer.data() + k * item));
      index += n;
    }
  }

 private:
  template <class U>
  static U load(const unsigned char* at) {
    unsigned char raw[sizeof(U)];
    std::memcpy(raw, at, sizeof(U));
    if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(U));
    U value;
    std::memcpy(&value, raw, sizeof(U));
    return value;
  }
  // Integers come back as int64 (u8 values above INT64_MAX saturate to INT64_MAX).
  template <class T>
  static T decode(NpyType type, const unsigned char* at) {
    switch (type) {
      case NpyType::F4:
        return static_cast<T>(load<float>(at));
      case NpyType::F8:
        return static_cast<T>(load<double>(at));
      case NpyType::I4:
        return static_cast<T>(load<std::int32_t>(at));
      case NpyType::I8:
        return static_cast<T>(load<std::int64_t>(at));
      case NpyType::U4:
        return static_cast<T>(load<std::uint32_t>(at));
      case NpyType::U8: {
        const auto v = load<std::uint64_t>(at);
        return static_cast<T>(
            v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
                ? std::numeric_limits<std::int64_t>::max()
                : static_cast<std::int64_t>(v));
      }
      case NpyType::B1:
      case NpyType::U1:
        return static_cast<T>(*at);
    }
    return T{};
  }

  void read_bytes(void* into, std::size_t n, std::uint64_t file_size, const char* what) {
    if (std::fread(into, 1, n, file_.get()) != n)
      throw InputError(label_ + ": " + what + " truncated: the file has " +
                       std::to_string(file_size) + " bytes");
  }

  void read_header(std::uint64_t file_size) {
    unsigned char start[kNpyMagicSize + 2];
    if (file_size < sizeof start ||
        std::fread(start, 1, sizeof start, file_.get()) != sizeof start ||
        std::memcmp(start, kNpyMagic, kNpyMagicSize) != 0)
      throw InputError(label_ + ": not a NumPy .npy file; expected it to start with \\x93NUMPY");
    header_.major = start[kNpyMagicSize];
    header_.minor = start[kNpyMagicSize + 1];
    std::uint64_t header_len = 0;
    std::uint64_t prefix = 0;
    if (header_.major == 1 && header_.minor == 0) {
      unsigned char len[2];
      read_bytes(len, 2, file_size, "header length");
      header_len = len[0] | (std::uint64_t{len[1]} << 8);
      prefix = kNpyMagicSize + 4;
    } else if ((header_.major == 2 || header_.major == 3) && header_.minor == 0) {
      unsigned char len[4];
      read_bytes(len, 4, file_size, "header length");
      header_len = len[0] | (std::uint64_t{len[1]} << 8) | (std::uint64_t{len[2]} << 16) |
                   (std::uint64_t{len[3]} << 24);
      prefix = kNpyMagicSize + 6;
    } else {
      throw InputError(label_ + ": .npy format version " + std::to_string(header_.major) + "." +
                       std::to_string(header_.minor) + " not supported; expected 1.0, 2.0 or 3.0");
    }
    if (header_len > kMaxHeaderBytes)
      throw InputError(label_ + ": header of " + std::to_string(header_len) +
                       " bytes; expected at most " + std::to_string(kMaxHeaderBytes));
    if (prefix + header_len > file_size)
      throw InputError(label_ + ": header truncated: it needs " + std::to_string(header_len) +
                       " bytes, the file has " + std::to_string(file_size - prefix) +
                       " after the length");
    std::string text(static_cast<std::size_t>(header_len), '\0');
    read_bytes(text.data(), text.size(), file_size, "header");
    if (text.empty() || text.back() != '\n')
      throw InputError(label_ + ": header does not end with a newline");
    header_.data_offset = prefix + header_len;
    HeaderParser(text, label_).parse(header_);

    const std::string& d = header_.descr;
    header_.type = npy_type_of_descr(d);
    if (!header_.type && d.size() >= 2 && d[0] == '>' && d.substr(1) != "u1" &&
        d.substr(1) != "b1" && d.substr(1) != "i1")
      throw InputError(label_ + ": dtype '" + d + "' is big-endian; expected little-endian ('<" +
                       d.substr(1) + "')");
    if (!header_.type && d.size() >= 2 && (d[0] == '<' || d[0] == '|' || d[0] == '=') &&
        (d.substr(1) == "u1" || d.substr(1) == "b1")) {
      // One byte has no byte order; accept the spellings NumPy reads as the same type.
      header_.type = d.substr(1) == "u1" ? NpyType::U1 : NpyType::B1;
    }

    if (!header_.type) return;  // unknown dtype: the role check names it
    const std::uint64_t available = file_size - header_.data_offset;
    const std::size_t item = npy_item_size(*header_.type);
    std::uint64_t count = 1;
    for (std::uint64_t n : header_.shape) {
      const auto product = npy_checked_product(count, n);
      if (!product)
        throw InputError(label_ + ": shape " + shape_text(header_.shape) + " too large");
      count = *product;
    }
    const auto needed = npy_checked_product(count, item);
    if (!needed) throw InputError(label_ + ": shape " + shape_text(header_.shape) + " too large");
    if (available < *needed)
      throw InputError(label_ + ": data truncated: shape " + shape_text(header_.shape) + " of '" +
                       d + "' needs " + std::to_string(*needed) +
                       " bytes after the header, the file has " + std::to_string(available));
    if (available > *needed)
      throw InputError(label_ + ": " + std::to_string(available - *needed) +
                       " bytes after the data; shape " + shape_text(header_.shape) + " of '" + d +
                       "' needs " + std::to_string(*needed));
  }

  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::string label_;
  std::unique_ptr<std::FILE, Closer> file_;
  NpyHeader header_;
};

constexpr const char* kFloatExpected = "'<f4' or '<f8'";

std::string value_text(double v) {
  if (std::isnan(v)) return "nan";
  return v > 0 ? "inf" : "-inf";
}

// Reads a float array of any shape into doubles, checking every value is finite; `where`
// describes element i for messages.
template <class Where>
std::vector<double> read_finite(NpyFile& file, Where&& where) {
  std::vector<double> values(static_cast<std::size_t>(file.header().count()));
  file.read_all<double>([&](std::uint64_t i, double v) {
    if (!std::isfinite(v))
      throw InputError(file.label() + ": value " + value_text(v) + " at " + where(i) +
                       "; expected a finite number");
    values[static_cast<std::size_t>(i)] = v;
  });
  return values;
}

void require_dim(const NpyFile& file, std::uint64_t dim, const char* what) {
  if (dim < 1 || dim > 4)
    throw InputError(file.label() + ": shape " + shape_text(file.header().shape) + ": " + what +
                     " " + std::to_string(dim) + "; expected 1 to 4");
}

// The cross-checks of a curve batch's offsets against its points' row count.
void check_offsets(const std::vector<std::size_t>& offsets, std::size_t rows,
                   const std::string& offsets_label, const std::string& points_label) {
  if (offsets.size() < 2)
    throw InputError(offsets_label + ": shape " + shape_text({offsets.size()}) +
                     " holds no curve; expected at least 2 entries [curves + 1]");
  if (offsets[0] != 0)
    throw InputError(offsets_label + ": offsets[0] is " + std::to_string(offsets[0]) +
                     "; expected 0");
  for (std::size_t c = 0; c + 1 < offsets.size(); ++c) {
    if (offsets[c + 1] < offsets[c])
      throw InputError(offsets_label + ": offsets[" + std::to_string(c + 1) + "] is " +
                       std::to_string(offsets[c + 1]) + ", below offsets[" + std::to_string(c) +
                       "] = " + std::to_string(offsets[c]) + "; expected non-decreasing values");
    if (offsets[c + 1] == offsets[c])
      throw InputError(offsets_label + ": curve " + std::to_string(c) + " is empty (offsets[" +
                       std::to_string(c) + "] = offsets[" + std::to_string(c + 1) + "] = " +
                       std::to_string(offsets[c]) + "); expected at least one point per curve");
  }
  if (offsets.back() != rows)
    throw InputError(offsets_label + ": offsets[" + std::to_string(offsets.size() - 1) +
                     "] (the last) is " + std::to_string(offsets.back()) + "; expected " +
                     std::to_string(rows) + ", the row count of " + points_label);
}

}  // namespace

std::uint64_t NpyHeader::count() const { return npy_element_count(shape); }

NpyHeader read_npy_header(const std::filesystem::path& path, const std::string& label) {
  return NpyFile(path, label).header();
}

NpyPoints read_points(const std::filesystem::path& path, const std::string& label) {
  NpyFile file(path, label);
  file.require_type({NpyType::F4, NpyType::F8}, kFloatExpected);
  const auto& shape = file.header().shape;
  if (shape.size() != 2)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " not supported; expected 2 dimensions [points, dim]");
  require_dim(file, shape[1], "dim");
  if (shape[0] == 0)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " holds no point; expected at least one row");
  NpyPoints points;
  points.rows = static_cast<std::size_t>(shape[0]);
  points.cols = static_cast<int>(shape[1]);
  const std::uint64_t cols = shape[1];
  points.values = read_finite(file, [cols](std::uint64_t i) {
    return "row " + std::to_string(i / cols) + ", column " + std::to_string(i % cols);
  });
  return points;
}

std::vector<std::size_t> read_offsets(const std::filesystem::path& path, const std::string& label) {
  NpyFile file(path, label);
  file.require_type({NpyType::I8, NpyType::I4, NpyType::U4, NpyType::U8},
                    "'<i8' (or '<i4', '<u4', '<u8')");
  const auto& shape = file.header().shape;
  if (shape.size() != 1)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " not supported; expected 1 dimension [curves + 1]");
  std::vector<std::size_t> offsets(static_cast<std::size_t>(shape[0]));
  file.read_all<std::int64_t>([&](std::uint64_t i, std::int64_t v) {
    if (v < 0)
      throw InputError(file.label() + ": offsets[" + std::to_string(i) + "] is " +
                       std::to_string(v) + "; expected a value >= 0");
    offsets[static_cast<std::size_t>(i)] = static_cast<std::size_t>(v);
  });
  return offsets;
}

std::vector<std::uint8_t> read_flags(const std::filesystem::path& path, const std::string& label) {
  NpyFile file(path, label);
  file.require_type({NpyType::B1, NpyType::U1}, "'|b1' or '|u1'");
  const auto& shape = file.header().shape;
  if (shape.size() != 1)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " not supported; expected 1 dimension [curves]");
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(shape[0]));
  file.read_all<int>([&](std::uint64_t i, int v) {
    if (v != 0 && v != 1)
      throw InputError(file.label() + ": closed[" + std::to_string(i) + "] is " +
                       std::to_string(v) + "; expected 0 or 1");
    flags[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v);
  });
  return flags;
}

PieceBatch read_pieces(const std::filesystem::path& path, const std::string& label) {
  NpyFile file(path, label);
  file.require_type({NpyType::F4, NpyType::F8}, kFloatExpected);
  const auto& shape = file.header().shape;
  if (shape.size() != 3)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " not supported; expected 3 dimensions [pieces, r, dim]");
  if (shape[0] == 0)
    throw InputError(file.label() + ": shape " + shape_text(shape) +
                     " holds no piece; expected at least one");
  if (shape[1] == 0 || shape[1] > 1024)
    throw InputError(file.label() + ": shape " + shape_text(shape) + ": tuple size " +
                     std::to_string(shape[1]) + "; expected 1 to 1024 points per piece");
  require_dim(file, shape[2], "dim");
  PieceBatch batch;
  batch.tuple_size = static_cast<int>(shape[1]);
  batch.dim = static_cast<int>(shape[2]);
  const std::uint64_t r = shape[1], dim = shape[2];
  batch.coords = read_finite(file, [r, dim](std::uint64_t i) {
    return "piece " + std::to_string(i / (r * dim)) + ", point " + std::to_string(i / dim % r) +
           ", coordinate " + std::to_string(i % dim);
  });
  return batch;
}

CurveBatch load_curve_batch(const NpyCurveFiles& files) {
  using Role = CurveFileError::Role;
  // Runs one step; its InputError becomes a CurveFileError for `role`'s file.
  const auto step = [](Role role, auto&& run) {
    try {
      return run();
    } catch (const CurveFileError&) {
      throw;
    } catch (const InputError& e) {
      throw CurveFileError(role, e.what());
    }
  };
  const std::string points_label = label_of(files.points, files.points_label);
  const std::string offsets_label = label_of(files.offsets, files.offsets_label);
  NpyPoints points = step(Role::Points, [&] { return read_points(files.points, points_label); });
  std::vector<std::size_t> offsets = step(Role::Offsets, [&] {
    std::vector<std::size_t> read = read_offsets(files.offsets, offsets_label);
    check_offsets(read, points.rows, offsets_label, points_label);
    return read;
  });
  const std::size_t curves = offsets.size() - 1;
  std::vector<std::uint8_t> closed(curves, 0);
  if (!files.closed.empty()) {
    closed = step(Role::Closed, [&] {
      const std::string closed_label = label_of(files.closed, files.closed_label);
      std::vector<std::uint8_t> flags = read_flags(files.closed, closed_label);
      if (flags.size() != curves)
        throw InputError(closed_label + ": shape " + shape_text({flags.size()}) + " holds " +
                         std::to_string(flags.size()) + " flags; expected " +
                         std::to_string(curves) + ", one per curve of " + offsets_label);
      return flags;
    });
  }
  CurveBatch batch;
  batch.dim = points.cols;
  batch.coords = std::move(points.values);
  batch.offsets = std::move(offsets);
  batch.closed = std::move(closed);
  return batch;
}

}  // namespace subdiv::host
