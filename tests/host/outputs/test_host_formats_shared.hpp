// What the parts of test_host_formats (test_host_formats.<topic>.cpp, one executable) share.
#pragma once

#include <gtest/gtest.h>

#include <bit>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "subdiv/error.hpp"
#include "subdiv/geometry.hpp"
#include "test_support.hpp"

namespace subdiv::host::formats_test {

static_assert(std::endian::native == std::endian::little,
              "the tests build expected bytes natively");

// Little-endian bytes of a vector of scalars.
template <class T>
std::string bytes_of(const std::vector<T>& values) {
  std::string out(values.size() * sizeof(T), '\0');
  if (!values.empty()) std::memcpy(out.data(), values.data(), out.size());
  return out;
}

template <class T>
std::vector<T> values_of(const std::string& bytes, std::size_t offset = 0) {
  std::vector<T> out((bytes.size() - offset) / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), bytes.data() + offset, out.size() * sizeof(T));
  return out;
}

// A .npy file's bytes with the given header dict text (unpadded but for the newline).
inline std::string npy_file(const std::string& dict, const std::string& data, int major = 1) {
  std::string out("\x93NUMPY", 6);
  out += static_cast<char>(major);
  out += '\0';
  const std::size_t len = dict.size() + 1;
  out += static_cast<char>(len & 0xFF);
  out += static_cast<char>((len >> 8) & 0xFF);
  if (major >= 2) out += std::string(2, '\0');
  return out + dict + "\n" + data;
}

inline std::string dict(const std::string& descr, const std::string& shape,
                        const std::string& fortran = "False") {
  return "{'descr': '" + descr + "', 'fortran_order': " + fortran + ", 'shape': " + shape + ", }";
}

// The InputError message that f throws ("" if none).
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Writes a file through a plain stdio stream.
inline void write_with(const std::filesystem::path& path,
                       const std::function<void(std::FILE*)>& body) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  body(f);
  ASSERT_EQ(std::fclose(f), 0);
}

inline CurveBatch sample_curves(std::mt19937_64& rng, int dim, int count) {
  return subdiv::test::random_curves(rng, dim, count, 1, 40, 0.5, 0.0, 100.0);
}

inline std::vector<double> rounded_to_float(const std::vector<double>& values) {
  std::vector<double> out;
  out.reserve(values.size());
  for (double v : values) out.push_back(static_cast<double>(static_cast<float>(v)));
  return out;
}

}  // namespace subdiv::host::formats_test
