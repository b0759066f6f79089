// Ceilings for benchmarks: how fast the device copies memory with trivial kernels (several
// shapes, the best of which is the bar a refinement kernel is measured against) and with
// vkCmdCopyBuffer.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "subdiv/ceilings.hpp"
#include "vulkan/backend.hpp"

namespace subdiv::vk {

// One copy or expand shader of the sweep: its name in the results, and how it is run.
struct CeilingShader {
  std::string name;    // "copy_shader_4_texel_strided", "expand_shader_1to2_texel", ...
  std::string access;  // "vec4", "u64x2", "texel", "dvec4", "dvec4_texel"
  std::string kernel;  // embedded kernel
  Specialization constants;
  std::uint64_t element = 16;                              // bytes of one element read
  std::uint32_t per_invocation = 1;                        // elements one invocation reads
  std::uint32_t out_factor = 1;                            // elements written per element read
  std::uint64_t moved(std::uint64_t source_bytes) const {  // bytes read + written
    return source_bytes * (1 + out_factor);
  }
};

// The limits ceiling jobs are recorded within: the device's, the texel limits included (the
// texel-input shaders read through views).
PlanLimits ceiling_limits(const VulkanBackend& backend);

// A source of `bytes` (cut to whole 32-byte elements, of every access) and a destination
// `dst_factor` times as large, added to `buffers` and allocated, the source filled.
struct CeilingBuffers {
  std::size_t src = 0, dst = 0;
  std::uint64_t bytes = 0;  // of the source
};
CeilingBuffers add_ceiling_buffers(StagedBuffers& buffers, std::uint64_t bytes,
                                   std::uint32_t dst_factor);

// The shaders of the sweep on this device, in the order they are measured.
std::vector<CeilingShader> ceiling_shaders(const DeviceInfo& info);

// Records one level of `shader` over a source of `bytes` in buffer `src` of `buffers`, written
// to `dst` (out_factor times as large), in dispatches within the binding range and group count.
std::unique_ptr<RecordedJob> record_ceiling(VulkanBackend& backend, const CeilingShader& shader,
                                            const BufferSet& buffers, std::size_t src,
                                            std::size_t dst, std::uint64_t bytes);

// Every shader of the sweep and vkCmdCopyBuffer, over a source of `bytes`: a warm-up run of
// each, then `runs` rounds of one run of each; each result from the median of its runs.
std::vector<DeviceCeiling> measure_ceilings(VulkanBackend& backend, std::uint64_t bytes, int runs);

// A ceiling shader by name, over a source of `bytes`, as a job of its own (no output to read).
std::unique_ptr<DeviceJob> prepare_ceiling(VulkanBackend& backend, const std::string& name,
                                           std::uint64_t bytes);

}  // namespace subdiv::vk
