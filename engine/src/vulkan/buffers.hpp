// A job's buffers, sub-allocated from as few memory allocations as the device allows (one per
// maxMemoryAllocationSize), and mapped persistently when the memory is host-visible.
#pragma once

#include <volk.h>

#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <vector>

#include "vulkan/context.hpp"
#include "vulkan/handles.hpp"

namespace subdiv::vk {

// A copy between two buffers of a BufferSet, from offset 0.
struct Copy {
  std::size_t source = 0;
  std::size_t target = 0;
  VkDeviceSize bytes = 0;
};

enum class MemoryKind {
  Device,   // where kernels read and write; host-visible on UMA devices such as lavapipe
  Staging,  // host-visible and coherent, for uploads and readbacks through vkCmdCopyBuffer
};

// One device memory allocation and, when host-visible, where it is mapped.
struct MemoryBlock {
  Memory memory;
  VkDeviceSize size = 0;
  std::uint32_t type = 0;
  void* mapped = nullptr;
};

// Memory blocks kept from one job for the next: the chunks of a streamed job reuse the same
// memory instead of allocating it again (which on lavapipe means fresh pages to fault in, and
// memory the allocator may keep from the process). Holds at most a few blocks.
class MemoryPool {
 public:
  // The smallest kept block of `type` holding at least `size` bytes; if there is none, frees
  // every kept block of that type and returns nothing.
  std::optional<MemoryBlock> take(std::uint32_t type, VkDeviceSize size);
  // Keeps a block; the oldest beyond kKeep are freed.
  void give(MemoryBlock block);
  // Frees every kept block.
  void clear();

 private:
  static constexpr std::size_t kKeep = 4;
  std::mutex mutex_;
  std::deque<MemoryBlock> blocks_;
};

class BufferSet {
 public:
  // `pool` (optional) lends memory blocks and takes them back when the set is destroyed.
  BufferSet(const Context& context, VkDeviceSize max_allocation, MemoryPool* pool = nullptr)
      : context_(&context), max_allocation_(max_allocation), pool_(pool) {}
  ~BufferSet();
  BufferSet(const BufferSet&) = delete;
  BufferSet& operator=(const BufferSet&) = delete;

  // Creates a buffer (not yet backed by memory); returns its index. bytes may be 0.
  std::size_t add(VkDeviceSize bytes, VkBufferUsageFlags usage, MemoryKind kind);
  // Allocates memory for every buffer added so far and binds it; maps host-visible memory.
  void allocate();

  VkBuffer buffer(std::size_t i) const { return entries_[i].buffer.get(); }
  VkDeviceSize size(std::size_t i) const { return entries_[i].bytes; }
  std::size_t count() const { return entries_.size(); }
  // The mapped address of a host-visible buffer; nullptr otherwise.
  void* mapped(std::size_t i) const { return entries_[i].mapped; }

 private:
  struct Entry {
    Buffer buffer;
    VkDeviceSize bytes = 0;
    MemoryKind kind = MemoryKind::Device;
    VkMemoryRequirements requirements{};
    void* mapped = nullptr;
  };
  std::uint32_t memory_type(std::uint32_t type_bits, MemoryKind kind, bool* host_visible) const;

  const Context* context_;
  VkDeviceSize max_allocation_;
  MemoryPool* pool_;
  std::vector<MemoryBlock> blocks_;  // declared first: buffers are destroyed before their memory
  std::vector<Entry> entries_;
};

// The device buffers of a job and, where device memory is not host-visible (discrete GPUs, or
// SUBDIV_FORCE_STAGING=1), a staging twin for each buffer with data in or out, plus the copies
// that move it. Host code only sees host_pointer(), whichever path is taken.
class StagedBuffers {
 public:
  StagedBuffers(const Context& context, VkDeviceSize max_allocation, MemoryPool* pool = nullptr);

  // A device storage buffer; `upload` / `download` say whether the host writes / reads it.
  std::size_t add(VkDeviceSize bytes, bool upload, bool download);
  void allocate() { set_.allocate(); }
  // Where the host writes a buffer's initial data or reads its result.
  void* host_pointer(std::size_t device_buffer) const;
  const BufferSet& set() const { return set_; }
  const std::vector<Copy>& uploads() const { return uploads_; }
  const std::vector<Copy>& downloads() const { return downloads_; }

 private:
  BufferSet set_;
  bool direct_;
  std::vector<std::size_t> staging_;  // per buffer: its staging twin, or SIZE_MAX
  std::vector<Copy> uploads_, downloads_;
};

}  // namespace subdiv::vk
