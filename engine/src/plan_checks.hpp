// What the planners of every family share: rounding, binding room and the capacity checks
// that refuse a job beyond its limits (a PlanRefusal with the bytes needed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <numeric>
#include <optional>

#include "plan.hpp"

namespace subdiv::plan_detail {

// Positions in a level are uint32 offsets: 2^32 coordinates at most.
inline constexpr std::uint64_t kMaxScalarsPerLevel = 0xFFFFFFFFu;

inline std::uint64_t round_up(std::uint64_t value, std::uint64_t alignment) {
  return (value + alignment - 1) / alignment * alignment;
}
inline int round_up_to(int v, int a) { return (v + a - 1) / a * a; }
inline int alignment_for(int dim) { return 4 / std::gcd(dim, 4); }
// x mod m in 0 .. m-1 for x of either sign.
inline std::int64_t modulo(std::int64_t x, std::int64_t m) { return ((x % m) + m) % m; }

// The points a binding of `max_bytes` holds once its start is aligned down.
std::uint64_t points_per_binding(const PlanLimits& limits, std::uint64_t point_bytes);
// Each is the refusal of a plan beyond one of its limits, none within it.
// A level's buffer: at most 2^32 coordinates and one allocation.
std::optional<PlanRefusal> level_capacity_refusal(int level, std::uint64_t points, int dim,
                                                  std::size_t scalar_bytes,
                                                  const PlanLimits& limits);
// The job's bytes within its memory.
std::optional<PlanRefusal> total_refusal(std::uint64_t bytes, const PlanLimits& limits);
std::optional<PlanRefusal> total_estimate_refusal(double bytes, const PlanLimits& limits);

}  // namespace subdiv::plan_detail
