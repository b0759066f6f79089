#include "vulkan/policy.hpp"

namespace subdiv::vk {

namespace {

// Outputs (points) over all levels from which a one-off job fuses levels on a CPU device.
constexpr std::uint64_t kFuseMasksFrom = std::uint64_t{1} << 27;
constexpr double kFuseIfsFrom = 134217728.0;  // 2^27 output points

}  // namespace

KernelPolicy device_policy(const DeviceInfo& device, const Settings& settings,
                           const Wisdom* wisdom) {
  KernelPolicy policy = KernelPolicy::from_settings(settings);
  const bool cpu = device.type == "cpu";
  const bool words64 = wisdom ? wisdom->words64 : cpu;
  const bool texels = wisdom ? wisdom->texel_input : true;
  policy.words64 = device.int64 && settings.words64.value_or(words64);
  policy.texel_input =
      policy.words64 && device.texel_input && texels && settings.texel_input != false;
  policy.fuse_masks_from = cpu ? kFuseMasksFrom : 0;
  // Measured thresholds replace the defaults; a setting still forces its choice.
  if (wisdom && wisdom->unroll_from && !settings.unroll_from)
    policy.unroll_from = *wisdom->unroll_from;
  if (wisdom && wisdom->fuse_masks_from) policy.fuse_masks_from = *wisdom->fuse_masks_from;
  policy.fuse_ifs_from = cpu ? kFuseIfsFrom : 0;
  return policy;
}

}  // namespace subdiv::vk
