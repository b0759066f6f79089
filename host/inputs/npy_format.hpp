// The NumPy .npy format as this program reads and writes it: the element types, their
// descriptors and sizes, and shapes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "subdiv/refine.hpp"

namespace subdiv::host {

// The element types .npy files are read or written with.
enum class NpyType { F4, F8, I4, I8, U4, U8, B1, U1 };

inline constexpr char kNpyMagic[] = "\x93NUMPY";
inline constexpr std::size_t kNpyMagicSize = 6;

const char* npy_descr(NpyType type);      // "<f4", "<f8", "<i4", "<i8", "<u4", "<u8", "|b1", "|u1"
std::size_t npy_item_size(NpyType type);  // 4, 8, 4, 8, 4, 8, 1, 1
NpyType npy_float_type(Precision precision);  // F32 -> F4, F64 -> F8
// The type of a descriptor as written; empty for one this program does not know (e.g. "<i2").
std::optional<NpyType> npy_type_of_descr(const std::string& descr);
bool npy_is_float(NpyType type);  // F4, F8
bool npy_is_byte(NpyType type);   // B1, U1

// a * b, or nullopt on overflow.
std::optional<std::uint64_t> npy_checked_product(std::uint64_t a, std::uint64_t b);
// Elements of an array of `shape`: the product (1 for shape ()); std::logic_error on overflow.
std::uint64_t npy_element_count(const std::vector<std::uint64_t>& shape);

// "(3, 2)", "(5,)", "()": a shape as Python writes it, for messages.
std::string shape_text(const std::vector<std::uint64_t>& shape);

}  // namespace subdiv::host
