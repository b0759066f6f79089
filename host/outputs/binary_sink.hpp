// A buffered little-endian byte sink over a stdio stream, shared by the binary writers (.npy,
// PLY, raw). Values are encoded little-endian whatever the host's byte order.
#pragma once

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cli/host_error.hpp"

namespace subdiv::host {

class BinarySink {
 public:
  // `label` names the output in messages ("out.npy").
  BinarySink(std::FILE* out, std::string label)
      : out_(out), label_(std::move(label)), buffer_(kBufferSize) {}
  BinarySink(const BinarySink&) = delete;
  BinarySink& operator=(const BinarySink&) = delete;

  // Appends raw bytes.
  void bytes(const void* data, std::size_t size) {
    const auto* from = static_cast<const unsigned char*>(data);
    while (size > 0) {
      if (used_ == buffer_.size()) flush();
      const std::size_t n = std::min(size, buffer_.size() - used_);
      std::memcpy(buffer_.data() + used_, from, n);
      used_ += n;
      from += n;
      size -= n;
    }
  }

  // Appends one arithmetic value, little-endian.
  template <class T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    if (buffer_.size() - used_ < sizeof(T)) flush();
    unsigned char* at = buffer_.data() + used_;
    std::memcpy(at, &value, sizeof(T));
    if constexpr (std::endian::native == std::endian::big) std::reverse(at, at + sizeof(T));
    used_ += sizeof(T);
  }

  // Hands the buffered bytes to the stream; throws RunTimeError when the write fails.
  void flush() {
    if (used_ == 0) return;
    if (std::fwrite(buffer_.data(), 1, used_, out_) != used_) {
      const int error = errno;
      used_ = 0;
      throw RunTimeError("writing " + label_ + " failed: " + std::strerror(error));
    }
    used_ = 0;
  }

  const std::string& label() const { return label_; }

 private:
  static constexpr std::size_t kBufferSize = std::size_t{1} << 16;
  std::FILE* out_;
  std::string label_;
  std::vector<unsigned char> buffer_;
  std::size_t used_ = 0;
};

}  // namespace subdiv::host
