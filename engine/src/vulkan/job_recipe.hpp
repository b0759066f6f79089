// What a family contributes to a job on the device: its pipelines, its buffers, its data and
// its dispatches. VulkanBackend::build carries the steps out in the same order for every family
// (vulkan/curve_job.cpp and vulkan/piece_job.cpp hold the two families').
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "vulkan/backend.hpp"
#include "vulkan/buffers.hpp"
#include "vulkan/executor.hpp"
#include "vulkan/kernel.hpp"

namespace subdiv::vk {

class JobRecipe {
 public:
  virtual ~JobRecipe() = default;
  // Every pipeline the dispatches use, created first: compiling takes memory (much of it on
  // lavapipe) that is better returned before the job's buffers exist than held beside them.
  virtual void compile() = 0;
  // The job's buffers, and which of them are read back (in level order).
  virtual void add_buffers(StagedBuffers& buffers, std::vector<DeviceJob::Output>& outputs) = 0;
  // The input and the tables the kernels read, into the allocated buffers' host memory.
  virtual void fill(StagedBuffers& buffers) = 0;
  // The dispatches of every level made by a dispatch of its own (a barrier after each).
  virtual std::vector<std::vector<Dispatch>> record(const BufferSet& set,
                                                    std::uint64_t alignment) = 0;
  // The job's default pipeline, which matters only when it records no dispatch (levels = 0).
  virtual const Kernel& any_kernel() = 0;
};

// Shared by the recipes: parameters as push-constant bytes, workgroups for invocations, and
// values stored in a level's scalars.
template <typename T>
std::vector<std::byte> as_push(const T& params) {
  std::vector<std::byte> bytes(sizeof(T));
  std::memcpy(bytes.data(), &params, sizeof(T));
  return bytes;
}

inline std::uint32_t groups_for(std::uint64_t invocations, std::uint32_t local_size) {
  return static_cast<std::uint32_t>((invocations + local_size - 1) / local_size);
}

inline void store(void* target, const std::vector<double>& values, std::size_t scalar_bytes) {
  if (scalar_bytes == 8) {
    std::memcpy(target, values.data(), values.size() * 8);
    return;
  }
  auto* out = static_cast<float*>(target);
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = static_cast<float>(values[i]);
}

inline void store_u32(void* target, const std::vector<std::uint32_t>& values) {
  std::memcpy(target, values.data(), values.size() * 4);
}

}  // namespace subdiv::vk
