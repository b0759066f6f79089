#include "plan.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "kernel_params.h"
#include "plan_checks.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

namespace {

void lower(std::uint64_t& limit, const std::optional<std::uint64_t>& to) {
  if (to) limit = std::min(limit, *to);
}

}  // namespace

namespace plan_detail {

// The points a binding of `max_bytes` holds once its start is aligned down.
std::uint64_t points_per_binding(const PlanLimits& limits, std::uint64_t point_bytes) {
  const std::uint64_t usable = limits.max_binding_bytes > 2 * limits.binding_alignment
                                   ? limits.max_binding_bytes - 2 * limits.binding_alignment
                                   : 0;
  return usable / point_bytes;
}

std::optional<PlanRefusal> level_capacity_refusal(int level, std::uint64_t points, int dim,
                                                  std::size_t scalar_bytes,
                                                  const PlanLimits& limits) {
  const std::uint64_t scalars = points * static_cast<std::uint64_t>(dim);
  const std::uint64_t bytes = scalars * scalar_bytes;
  if (scalars > kMaxScalarsPerLevel)
    return PlanRefusal{"level " + std::to_string(level) + " has " + std::to_string(points) +
                           " points (" + format_bytes(bytes) +
                           "); one level holds at most 2^32 coordinates",
                       bytes};
  if (bytes > limits.max_allocation)
    return PlanRefusal{"level " + std::to_string(level) + " needs " + format_bytes(bytes) +
                           " in one buffer; the device allows " +
                           format_bytes(limits.max_allocation) + " per allocation",
                       bytes};
  return std::nullopt;
}

std::optional<PlanRefusal> total_refusal(std::uint64_t bytes, const PlanLimits& limits) {
  if (bytes > limits.memory)
    return PlanRefusal{"the job needs " + format_bytes(bytes) + " of memory; it may hold " +
                           format_bytes(limits.memory) + " (device memory or memory_limit)",
                       bytes};
  return std::nullopt;
}

std::optional<PlanRefusal> total_estimate_refusal(double bytes, const PlanLimits& limits) {
  if (bytes > static_cast<double>(limits.memory))
    return total_refusal(saturating_u64(bytes), limits);
  return std::nullopt;
}

}  // namespace plan_detail

PlanLimits PlanLimits::from_device(const DeviceInfo& device, bool texel_input) {
  PlanLimits limits;
  limits.max_binding_bytes = device.max_storage_buffer_range;
  limits.max_groups = device.max_workgroup_count_x;
  // At least 32 bytes: the kernels index bindings as (d)vec4 arrays from their start.
  limits.binding_alignment = std::max<std::uint64_t>(device.min_storage_offset_alignment, 32);
  if (texel_input) {  // 16-byte texels
    limits.max_binding_bytes =
        std::min(limits.max_binding_bytes, device.max_texel_buffer_elements * 16);
    limits.binding_alignment =
        std::max(limits.binding_alignment, device.min_texel_offset_alignment);
  }
  limits.max_allocation =
      device.max_allocation_size ? device.max_allocation_size : limits.max_allocation;
  limits.memory = device.device_memory;
  limits.local_size = std::min<std::uint32_t>(256, device.max_workgroup_size_x);
  return limits;
}

PlanLimits PlanLimits::unlimited(std::uint64_t memory) {
  PlanLimits limits;
  limits.max_binding_bytes = ~std::uint64_t{0} >> 2;
  limits.max_allocation = ~std::uint64_t{0} >> 2;
  limits.max_groups = ~std::uint32_t{0};
  limits.memory = memory;
  return limits;
}

PlanLimits PlanLimits::lowered(const Settings& settings) const {
  PlanLimits limits = *this;
  lower(limits.max_binding_bytes, settings.max_storage_range);
  std::uint64_t groups = limits.max_groups;
  lower(groups, settings.max_workgroup_count);
  limits.max_groups = static_cast<std::uint32_t>(groups);
  lower(limits.max_allocation, settings.max_allocation);
  lower(limits.memory, settings.device_memory);
  return limits;
}

}  // namespace subdiv
