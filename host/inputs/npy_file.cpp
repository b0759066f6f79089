#include "inputs/npy_file.hpp"

#include <cctype>
#include <cerrno>
#include <string_view>
#include <utility>

namespace subdiv::host {

namespace {

constexpr std::uint64_t kMaxHeaderBytes = std::uint64_t{1} << 20;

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

}  // namespace

std::string npy_label(const std::filesystem::path& path, const std::string& label) {
  return label.empty() ? path.string() : label;
}

std::uint64_t NpyHeader::count() const { return npy_element_count(shape); }

NpyHeader read_npy_header(const std::filesystem::path& path, const std::string& label) {
  return NpyFile(path, label).header();
}

NpyFile::NpyFile(const std::filesystem::path& path, const std::string& label)
    : label_(npy_label(path, label)) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw InputError(label_ +
                     ": cannot open: " + (ec ? ec.message() : std::string(std::strerror(ENOENT))));
  if (!std::filesystem::is_regular_file(status))
    throw InputError(label_ + ": not a regular file; expected a .npy file");
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(label_ + ": cannot read its size: " + ec.message());
  file_.reset(std::fopen(path.c_str(), "rb"));
  if (!file_) throw InputError(label_ + ": cannot open: " + std::strerror(errno));
  read_header(size);
}

void NpyFile::read_bytes(void* into, std::size_t n, std::uint64_t file_size, const char* what) {
  if (std::fread(into, 1, n, file_.get()) != n)
    throw InputError(label_ + ": " + what + " truncated: the file has " +
                     std::to_string(file_size) + " bytes");
}

void NpyFile::read_header(std::uint64_t file_size) {
  unsigned char start[kNpyMagicSize + 2];
  if (file_size < sizeof start || std::fread(start, 1, sizeof start, file_.get()) != sizeof start ||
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
  if (!header_.type && d.size() >= 2 && d[0] == '>' && d.substr(1) != "u1" && d.substr(1) != "b1" &&
      d.substr(1) != "i1")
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
    if (!product) throw InputError(label_ + ": shape " + shape_text(header_.shape) + " too large");
    count = *product;
  }
  const auto needed = npy_checked_product(count, item);
  if (!needed) throw InputError(label_ + ": shape " + shape_text(header_.shape) + " too large");
  if (available < *needed)
    throw InputError(label_ + ": data truncated: shape " + shape_text(header_.shape) + " of '" + d +
                     "' needs " + std::to_string(*needed) +
                     " bytes after the header, the file has " + std::to_string(available));
  if (available > *needed)
    throw InputError(label_ + ": " + std::to_string(available - *needed) +
                     " bytes after the data; shape " + shape_text(header_.shape) + " of '" + d +
                     "' needs " + std::to_string(*needed));
}

}  // namespace subdiv::host
