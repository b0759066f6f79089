// Ceilings for benchmarks: how fast the device copies memory with trivial kernels (several
// shapes, the best of which is the bar a refinement kernel is measured against) and with
// vkCmdCopyBuffer.
#pragma once

#include <cstdint>
#include <vector>

#include "subdiv/refine.hpp"
#include "vulkan/backend.hpp"

namespace subdiv::vk {

std::vector<DeviceCeiling> measure_ceilings(VulkanBackend& backend, std::uint64_t bytes, int runs);

}  // namespace subdiv::vk
