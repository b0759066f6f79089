// One NumPy .npy file opened for reading: its header parsed and checked against the file, and
// its elements decoded in file order. These are the format's rules, the same for every file;
// what each role of a file (points, offsets, flags, pieces) accepts is npy_reader.hpp's.
//
// Format versions 1.0, 2.0 and 3.0 (3.0 differs from 2.0 only in the header's text
// encoding). The header dict must hold exactly 'descr', 'fortran_order' and 'shape'; the data must
// be little-endian, C order, and exactly as long as the shape says (no truncation, no trailing
// bytes). Every error is an InputError with a one-line message naming the file (its label).
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "inputs/npy_format.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

// The header of a .npy file, as read.
struct NpyHeader {
  int major = 1;
  int minor = 0;
  std::string descr;            // as written, e.g. "<f8"
  std::optional<NpyType> type;  // empty for a descr this module does not know (e.g. "<i2")
  std::vector<std::uint64_t> shape;
  std::uint64_t data_offset = 0;  // bytes before the data
  std::uint64_t count() const;    // elements: the product of the shape (1 for shape ())
};

// How messages name a file: `label`, or the path as given when `label` is empty.
std::string npy_label(const std::filesystem::path& path, const std::string& label);

// Opens `path`, parses and checks its header (magic, version, dict, byte order, fortran_order)
// and checks that the file holds exactly count() elements after it. `label` names the file in
// messages; empty: the path as given.
NpyHeader read_npy_header(const std::filesystem::path& path, const std::string& label = {});

// An open .npy file whose header has been read and checked (as read_npy_header does).
class NpyFile {
 public:
  NpyFile(const std::filesystem::path& path, const std::string& label);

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

  void read_bytes(void* into, std::size_t n, std::uint64_t file_size, const char* what);
  void read_header(std::uint64_t file_size);

  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::string label_;
  std::unique_ptr<std::FILE, Closer> file_;
  NpyHeader header_;
};

}  // namespace subdiv::host
