// Wisdom, in the manner of FFTW: which kernel variants a short measurement found fastest on one
// device, driver and host processor, kept beside the pipeline cache and taken by the policy
// (policy.hpp) in place of its built-in defaults. Every variant computes the same bits, so
// wisdom changes speed alone.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "subdiv/device.hpp"

namespace subdiv::vk {

struct Wisdom {
  // What it was measured on: the device, its driver, and the host processor (llvmpipe's speed
  // depends on both).
  std::string device, driver, host;
  // The variants chosen: how float levels move (64-bit words) and whether they are read as
  // texels (shaders/words.glsl).
  bool words64 = false;
  bool texel_input = false;
  // The job sizes (output points over all levels) from which a one-off mask job earns back the
  // compile of the unrolled kernel, and of the fused one: compile time over time saved a point.
  std::optional<std::uint64_t> unroll_from, fuse_masks_from;
  std::string measured;  // one line: the variants and their speeds, for reports
};

// The host processor as wisdom keys it: "AMD EPYC 7B13 (family 25, model 1)".
std::string host_processor();

// The wisdom file for a device in `cache_dir` (one file a device, driver and host).
std::string wisdom_path(const std::string& cache_dir, const DeviceInfo& device);

// The wisdom kept for this device, driver and host, if any (a file for another, or unreadable,
// counts as none).
std::optional<Wisdom> load_wisdom(const std::string& cache_dir, const DeviceInfo& device);

// Writes it (a temporary file renamed into place); throws DeviceError naming the file when that
// fails.
void save_wisdom(const std::string& cache_dir, const Wisdom& wisdom, const DeviceInfo& device);

}  // namespace subdiv::vk
