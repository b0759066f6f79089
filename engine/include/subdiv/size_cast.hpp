// Size estimates are computed in floating point, so that m^L pieces or 2^L points cannot wrap;
// this turns them into byte or point counts.
#pragma once

#include <cstdint>
#include <limits>

namespace subdiv {

// `estimate` rounded down to an integer and saturated to [0, cap]: NaN and negatives give 0,
// anything at or above `cap` gives `cap`. A plain cast of a double of 2^64 or more is undefined
// behaviour, and 2^64 - 1 is no double (the literal 18446744073709551615.0 is 2^64), so every
// such conversion goes through here.
constexpr std::uint64_t saturating_u64(
    double estimate, std::uint64_t cap = std::numeric_limits<std::uint64_t>::max()) {
  if (!(estimate > 0)) return 0;
  if (estimate >= 0x1p64) return cap;
  const auto value = static_cast<std::uint64_t>(estimate);
  return value < cap ? value : cap;
}

}  // namespace subdiv
