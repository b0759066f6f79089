#include "kernel_policy.hpp"

namespace subdiv {

KernelPolicy KernelPolicy::from_settings(const Settings& settings) {
  KernelPolicy policy;
  if (settings.unroll_from) policy.unroll_from = *settings.unroll_from;
  policy.repeated_unroll_from = policy.unroll_from;
  if (settings.fuse_masks == false)
    policy.most_fused_levels = 1;
  else if (settings.fuse_levels)
    policy.most_fused_levels = *settings.fuse_levels;
  policy.fuse_ifs = settings.fuse_ifs != false;
  if (settings.fuse_masks == true) policy.force_fuse_masks = true;
  policy.force_fuse_ifs = settings.fuse_ifs;
  return policy;
}

}  // namespace subdiv
