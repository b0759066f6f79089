#include "vulkan/buffers.hpp"

#include <algorithm>
#include <cstdint>

#include "plan.hpp"
#include "vulkan/check.hpp"

namespace subdiv::vk {

std::optional<MemoryBlock> MemoryPool::take(std::uint32_t type, VkDeviceSize size) {
  std::lock_guard lock(mutex_);
  auto best = blocks_.end();
  for (auto it = blocks_.begin(); it != blocks_.end(); ++it)
    if (it->type == type && it->size >= size && (best == blocks_.end() || it->size < best->size))
      best = it;
  if (best == blocks_.end()) {
    // None fits: all of this type are freed before a new block is made, so that the memory
    // held is never more than the largest job's (what the stream's plan accounts for).
    std::erase_if(blocks_, [&](const MemoryBlock& b) { return b.type == type; });
    return std::nullopt;
  }
  MemoryBlock block = std::move(*best);
  blocks_.erase(best);
  return block;
}

void MemoryPool::give(MemoryBlock block) {
  std::lock_guard lock(mutex_);
  blocks_.push_back(std::move(block));
  while (blocks_.size() > kKeep) blocks_.pop_front();
}

void MemoryPool::clear() {
  std::lock_guard lock(mutex_);
  blocks_.clear();
}

BufferSet::~BufferSet() {
  entries_.clear();  // the buffers go before their memory
  if (pool_)
    for (MemoryBlock& block : blocks_) pool_->give(std::move(block));
}

std::size_t BufferSet::add(VkDeviceSize bytes, VkBufferUsageFlags usage, MemoryKind kind) {
  VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  // Whole 16-byte units (never zero, which is invalid), so a texel view of a binding can
  // always round its range up to whole texels.
  info.size = std::max<VkDeviceSize>((bytes + 15) / 16 * 16, 16);
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  Entry entry;
  entry.buffer = make_buffer(context_->device(), info);
  entry.bytes = bytes;
  entry.kind = kind;
  vkGetBufferMemoryRequirements(context_->device(), entry.buffer.get(), &entry.requirements);
  entries_.push_back(std::move(entry));
  return entries_.size() - 1;
}

std::uint32_t BufferSet::memory_type(std::uint32_t type_bits, MemoryKind kind,
                                     bool* host_visible) const {
  VkPhysicalDeviceMemoryProperties memory{};
  vkGetPhysicalDeviceMemoryProperties(context_->physical(), &memory);
  const VkMemoryPropertyFlags host =
      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  // In order of preference. Device buffers are host-visible only where the device says its
  // device-local memory is (UMA): then the job needs no staging copies.
  std::vector<VkMemoryPropertyFlags> wanted;
  if (kind == MemoryKind::Device) {
    if (context_->info().host_visible && !context_->force_staging())
      wanted.push_back(VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT | host);
    wanted.push_back(VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
    wanted.push_back(0);
  } else {
    wanted.push_back(host | VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
    wanted.push_back(host);
  }
  for (VkMemoryPropertyFlags flags : wanted)
    for (std::uint32_t t = 0; t < memory.memoryTypeCount; ++t)
      if ((type_bits & (1u << t)) && (memory.memoryTypes[t].propertyFlags & flags) == flags) {
        *host_visible = (memory.memoryTypes[t].propertyFlags & host) == host;
        return t;
      }
  throw DeviceError("no Vulkan memory type fits a storage buffer on " + context_->info().name);
}

void BufferSet::allocate() {
  // Group buffers by memory type, then fill blocks of at most max_allocation_ bytes in order.
  struct Placement {
    std::size_t entry;
    VkDeviceSize offset;
  };
  std::vector<bool> placed(entries_.size(), false);
  for (std::size_t first = 0; first < entries_.size(); ++first) {
    if (placed[first]) continue;
    bool host_visible = false;
    const std::uint32_t type = memory_type(entries_[first].requirements.memoryTypeBits,
                                           entries_[first].kind, &host_visible);
    std::size_t next = first;
    while (next < entries_.size()) {
      std::vector<Placement> block;
      VkDeviceSize size = 0;
      for (std::size_t i = next; i < entries_.size(); ++i) {
        if (placed[i]) continue;
        bool visible = false;
        const Entry& e = entries_[i];
        if (memory_type(e.requirements.memoryTypeBits, e.kind, &visible) != type) continue;
        const VkDeviceSize offset = (size + e.requirements.alignment - 1) /
                                    e.requirements.alignment * e.requirements.alignment;
        if (!block.empty() && offset + e.requirements.size > max_allocation_) continue;
        if (e.requirements.size > max_allocation_)
          throw CapacityError("a buffer of " + format_bytes(e.requirements.size) +
                                  " exceeds the allocation limit of " +
                                  format_bytes(max_allocation_),
                              e.requirements.size);
        block.push_back({i, offset});
        placed[i] = true;
        size = offset + e.requirements.size;
      }
      if (block.empty()) break;
      std::optional<MemoryBlock> kept = pool_ ? pool_->take(type, size) : std::nullopt;
      MemoryBlock b;
      if (kept) {
        b = std::move(*kept);
      } else {
        VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
        info.allocationSize = size;
        info.memoryTypeIndex = type;
        b.memory = make_memory(context_->device(), info);
        b.size = info.allocationSize;
        b.type = type;
        if (host_visible)
          SUBDIV_VK_CHECK(
              vkMapMemory(context_->device(), b.memory.get(), 0, VK_WHOLE_SIZE, 0, &b.mapped));
      }
      for (const Placement& p : block) {
        Entry& e = entries_[p.entry];
        SUBDIV_VK_CHECK(
            vkBindBufferMemory(context_->device(), e.buffer.get(), b.memory.get(), p.offset));
        if (b.mapped) e.mapped = static_cast<std::byte*>(b.mapped) + p.offset;
      }
      blocks_.push_back(std::move(b));
      next = first;
    }
  }
}

StagedBuffers::StagedBuffers(const Context& context, VkDeviceSize max_allocation, MemoryPool* pool)
    : set_(context, max_allocation, pool),
      direct_(context.info().host_visible && !context.force_staging()) {}

std::size_t StagedBuffers::add(VkDeviceSize bytes, bool upload, bool download) {
  // Any level may be read as texels by the next one (kernels of the texel-input variant).
  constexpr VkBufferUsageFlags storage =
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
      VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  constexpr VkBufferUsageFlags staging =
      VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  const std::size_t device = set_.add(bytes, storage, MemoryKind::Device);
  staging_.push_back(SIZE_MAX);
  if (!direct_ && (upload || download)) {
    const std::size_t twin = set_.add(bytes, staging, MemoryKind::Staging);
    staging_.push_back(SIZE_MAX);
    staging_[device] = twin;
    if (upload) uploads_.push_back({twin, device, bytes});
    if (download) downloads_.push_back({device, twin, bytes});
  }
  return device;
}

void* StagedBuffers::host_pointer(std::size_t device_buffer) const {
  const std::size_t twin = staging_[device_buffer];
  return set_.mapped(twin == SIZE_MAX ? device_buffer : twin);
}

}  // namespace subdiv::vk
