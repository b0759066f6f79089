// What a backend wants of the kernels a job runs: which variants, and from which sizes.
#pragma once

#include <cstdint>
#include <optional>

#include "settings.hpp"

namespace subdiv {

// The output points from which a pipeline of a job's own (the unrolled mask kernel, an IFS
// last level's, VulkanBackend::prepare) pays for its compile: lavapipe keeps no compiled code in
// its pipeline cache, so every process compiles its pipelines again.
constexpr std::uint64_t kOwnPipelineFrom = std::uint64_t{1} << 18;

// How a backend wants its kernels chosen: the variants and thresholds the planner and the
// refiner follow. The defaults are those measured on lavapipe; the Vulkan backend adjusts them
// to its device (vulkan/policy.hpp), and the settings force some of them for comparisons.
struct KernelPolicy {
  // Mask jobs whose outputs over all levels reach this get the unrolled kernel (masks short
  // enough for it); smaller ones the plain kernel, whose compile is cheap.
  std::uint64_t unroll_from = kOwnPipelineFrom;
  // The same for a job prepared to run many times, which earns its compile back over its runs:
  // the built-in threshold (or the setting) even where wisdom measured another for one-off jobs.
  std::uint64_t repeated_unroll_from = kOwnPipelineFrom;
  int most_fused_levels = 4;  // mask levels one dispatch may make (1: none fused)
  bool fuse_ifs = true;       // whether pairs of IFS levels may be made in one dispatch
  // Whether a one-off job (not prepared to run many times) fuses levels: forced on or off, or
  // from these sizes on: a device that compiles every process's pipelines anew (lavapipe) must
  // earn the fused pipeline's compile back; a GPU fuses from 0.
  std::optional<bool> force_fuse_masks, force_fuse_ifs;
  std::uint64_t fuse_masks_from = 0;  // outputs over all levels
  double fuse_ifs_from = 0;           // output points
  // How float levels move (shaders/words.glsl): as 64-bit words, and read as texels.
  bool words64 = false;
  bool texel_input = false;

  // The defaults with the settings' forced choices (SUBDIV_FUSE_*, SUBDIV_UNROLL_FROM).
  static KernelPolicy from_settings(const Settings& settings);
};

}  // namespace subdiv
