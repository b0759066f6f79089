// The Vulkan backend's kernel policy: which variants and thresholds suit its device.
#pragma once

#include "kernel_policy.hpp"
#include "settings.hpp"
#include "subdiv/device.hpp"
#include "vulkan/wisdom.hpp"

namespace subdiv::vk {

// The defaults for `device`, measured on lavapipe and carried over to GPUs where they apply:
// - float levels move as 64-bit words on CPU devices with shaderInt64 (llvmpipe makes every
//   component of an access a scalar access per lane: words halve them), and read their input
//   as texels there too where the device has the texel format (llvmpipe gathers a texel fetch
//   for all lanes at once);
// - a one-off job fuses levels on a CPU device only once it is large enough to earn back the
//   fused pipeline's compile, which lavapipe does in every process; GPUs always fuse.
// `wisdom`, when kept for this device, driver and host, replaces the access variants by what was
// measured fastest there, and the unroll and mask fusion thresholds by the measured ones. The
// settings force any of these for comparisons.
KernelPolicy device_policy(const DeviceInfo& device, const Settings& settings,
                           const Wisdom* wisdom = nullptr);

}  // namespace subdiv::vk
