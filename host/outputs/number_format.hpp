// Numbers as text that reads back to the same value: 9 significant digits for float32 results
// (the CPU reference's rounded to float32 under f32), 17 for float64.
#pragma once

#include <cstdio>

#include "subdiv/refine.hpp"

namespace subdiv::host {

// Significant digits that round-trip results of this precision and backend.
inline int round_trip_digits(Precision precision) { return precision == Precision::F64 ? 17 : 9; }

// Writes x with `digits` significant digits ("%.*g"); returns the length.
inline int format_number(char* buffer, std::size_t size, double x, int digits) {
  return std::snprintf(buffer, size, "%.*g", digits, x);
}

// Writes x to a stream ("%.*g").
inline void put_number(std::FILE* out, double x, int digits) {
  char buffer[40];
  const int n = format_number(buffer, sizeof buffer, x, digits);
  std::fwrite(buffer, 1, static_cast<std::size_t>(n), out);
}

}  // namespace subdiv::host
