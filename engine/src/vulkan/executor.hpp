// Records a whole job into one command buffer (uploads, every level's dispatches with a
// barrier after each level, downloads), submits it once and waits for it.
#pragma once

#include <volk.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vulkan/buffers.hpp"
#include "vulkan/context.hpp"
#include "vulkan/kernel.hpp"

namespace subdiv::vk {

// One binding: a byte range of a buffer of the BufferSet (a storage buffer, or a texel view of
// the range where the kernel reads the binding as texels).
struct Binding {
  std::size_t buffer = 0;
  VkDeviceSize offset = 0;
  VkDeviceSize range = 0;
};

// Elements [first, first + count) of `element_bytes` each, bound from the aligned offset at or
// before the first one. *base receives the element index at which the binding starts, which
// the kernel subtracts from the indices it computes.
Binding bind_elements(const BufferSet& buffers, std::size_t buffer, std::uint64_t first,
                      std::uint64_t count, std::uint64_t element_bytes, std::uint64_t alignment,
                      std::uint32_t* base);

struct Dispatch {
  const Kernel* kernel = nullptr;  // a specialization of the job's kernel (same layout); null: it
  std::vector<Binding> bindings;   // one per binding of the kernel, in order
  std::vector<std::byte> push;     // the kernel's parameter struct
  std::uint32_t groups = 0;        // workgroups along x
};

struct Recording {
  std::vector<Copy> uploads;                  // staging -> device, before the first level
  std::vector<std::vector<Dispatch>> levels;  // a barrier follows every level
  std::vector<Copy> downloads;                // device -> staging, after the last level
};

struct ExecutionTiming {
  double wall_ms = 0;  // submit to fence
  double gpu_ms = 0;   // timestamps around all levels (0 when the queue has none)
};

// A job recorded once into a command buffer, to be submitted once or many times (benchmarks).
class RecordedJob {
 public:
  RecordedJob(const Context& context, const Kernel& kernel, const BufferSet& buffers,
              const Recording& recording);
  RecordedJob(const RecordedJob&) = delete;
  RecordedJob& operator=(const RecordedJob&) = delete;
  // Submits the command buffer, waits for it, returns the timing.
  ExecutionTiming submit();

 private:
  const Context* context_;
  CommandPool pool_;
  DescriptorPool descriptors_;
  std::vector<BufferView> views_;  // of the bindings read as texels
  QueryPool queries_;
  Fence fence_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;  // freed with pool_
};

// Records and submits once.
ExecutionTiming execute(const Context& context, const Kernel& kernel, const BufferSet& buffers,
                        const Recording& recording);

}  // namespace subdiv::vk
