#include "inputs/npy_format.hpp"

#include <array>
#include <limits>
#include <stdexcept>

namespace subdiv::host {

namespace {

struct TypeInfo {
  NpyType type;
  const char* descr;
  std::size_t size;
};
constexpr std::array<TypeInfo, 8> kTypes{{{NpyType::F4, "<f4", 4},
                                          {NpyType::F8, "<f8", 8},
                                          {NpyType::I4, "<i4", 4},
                                          {NpyType::I8, "<i8", 8},
                                          {NpyType::U4, "<u4", 4},
                                          {NpyType::U8, "<u8", 8},
                                          {NpyType::B1, "|b1", 1},
                                          {NpyType::U1, "|u1", 1}}};

const TypeInfo& info(NpyType type) {
  for (const TypeInfo& t : kTypes)
    if (t.type == type) return t;
  throw std::logic_error("unknown NpyType");
}

}  // namespace

const char* npy_descr(NpyType type) { return info(type).descr; }
std::size_t npy_item_size(NpyType type) { return info(type).size; }
NpyType npy_float_type(Precision precision) {
  return precision == Precision::F64 ? NpyType::F8 : NpyType::F4;
}

std::optional<NpyType> npy_type_of_descr(const std::string& descr) {
  for (const TypeInfo& t : kTypes)
    if (descr == t.descr) return t.type;
  return std::nullopt;
}

bool npy_is_float(NpyType t) { return t == NpyType::F4 || t == NpyType::F8; }
bool npy_is_byte(NpyType t) { return t == NpyType::B1 || t == NpyType::U1; }

std::optional<std::uint64_t> npy_checked_product(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::nullopt;
  return a * b;
}

std::uint64_t npy_element_count(const std::vector<std::uint64_t>& shape) {
  std::uint64_t count = 1;
  for (std::uint64_t n : shape) {
    const auto product = npy_checked_product(count, n);
    if (!product) throw std::logic_error("npy shape too large");
    count = *product;
  }
  return count;
}

std::string shape_text(const std::vector<std::uint64_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) text += ", ";
    text += std::to_string(shape[i]);
  }
  if (shape.size() == 1) text += ",";
  return text + ")";
}

}  // namespace subdiv::host
