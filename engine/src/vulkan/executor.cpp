#include "vulkan/executor.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "vulkan/check.hpp"

namespace subdiv::vk {

namespace {

void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src,
                    VkPipelineStageFlags dst_stage, VkAccessFlags dst) {
  VkMemoryBarrier barrier{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  barrier.srcAccessMask = src;
  barrier.dstAccessMask = dst;
  vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

void copy(VkCommandBuffer cmd, const BufferSet& buffers, const Copy& c) {
  if (c.bytes == 0) return;
  VkBufferCopy region{0, 0, c.bytes};
  vkCmdCopyBuffer(cmd, buffers.buffer(c.source), buffers.buffer(c.target), 1, &region);
}

// A binding seen as texels of 16 or 8 bytes: its range rounded up to 16 bytes, whole texels
// that stay within the buffer (BufferSet sizes buffers in whole 16-byte units, offsets are
// aligned).
BufferView texel_view(VkDevice device, const BufferSet& buffers, const Binding& binding,
                      VkFormat format) {
  VkBufferViewCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  info.buffer = buffers.buffer(binding.buffer);
  info.format = format;
  info.offset = binding.offset;
  info.range = (binding.range + 15) / 16 * 16;
  return make_buffer_view(device, info);
}

}  // namespace

Binding bind_elements(const BufferSet& buffers, std::size_t buffer, std::uint64_t first,
                      std::uint64_t count, std::uint64_t element_bytes, std::uint64_t alignment,
                      std::uint32_t* base) {
  const std::uint64_t begin = first * element_bytes;
  const std::uint64_t offset = begin / alignment * alignment;
  const std::uint64_t end = std::max(begin + count * element_bytes, offset + element_bytes);
  *base = static_cast<std::uint32_t>(offset / element_bytes);
  Binding b;
  b.buffer = buffer;
  b.offset = offset;
  b.range =
      std::min<std::uint64_t>(end, std::max<std::uint64_t>(buffers.size(buffer), 16)) - offset;
  return b;
}

RecordedJob::RecordedJob(const Context& context, const Kernel& kernel, const BufferSet& buffers,
                         const Recording& recording)
    : context_(&context) {
  const VkDevice device = context.device();
  std::uint32_t dispatch_count = 0;
  for (const auto& level : recording.levels)
    dispatch_count += static_cast<std::uint32_t>(level.size());

  VkCommandPoolCreateInfo pool_info{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool_info.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  pool_info.queueFamilyIndex = context.queue_family();
  pool_ = make_command_pool(device, pool_info);
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = pool_.get();
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  SUBDIV_VK_CHECK(vkAllocateCommandBuffers(device, &alloc, &cmd_));
  const VkCommandBuffer cmd = cmd_;

  // One descriptor set per dispatch, all from one pool that lives as long as this job, as do
  // the texel views of the bindings the kernel reads as texels.
  std::vector<VkDescriptorSet> sets(dispatch_count);
  if (dispatch_count > 0) {
    std::vector<VkDescriptorPoolSize> sizes;
    for (std::uint32_t b = 0; b < kernel.bindings(); ++b) {
      const VkDescriptorType type = kernel.descriptor_type(b);
      auto it = std::find_if(sizes.begin(), sizes.end(),
                             [&](const VkDescriptorPoolSize& s) { return s.type == type; });
      if (it == sizes.end()) it = sizes.insert(sizes.end(), {type, 0});
      it->descriptorCount += dispatch_count;
    }
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = dispatch_count;
    info.poolSizeCount = static_cast<std::uint32_t>(sizes.size());
    info.pPoolSizes = sizes.data();
    descriptors_ = make_descriptor_pool(device, info);
    std::vector<VkDescriptorSetLayout> layouts(dispatch_count, kernel.set_layout());
    VkDescriptorSetAllocateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    set_info.descriptorPool = descriptors_.get();
    set_info.descriptorSetCount = dispatch_count;
    set_info.pSetLayouts = layouts.data();
    SUBDIV_VK_CHECK(vkAllocateDescriptorSets(device, &set_info, sets.data()));
    // The writes point into these two, so neither may grow past what is reserved.
    std::vector<VkDescriptorBufferInfo> infos;
    std::vector<VkBufferView> view_handles;
    infos.reserve(dispatch_count * kernel.bindings());
    view_handles.reserve(dispatch_count * kernel.bindings());
    std::vector<VkWriteDescriptorSet> writes;
    std::size_t s = 0;
    for (const auto& level : recording.levels)
      for (const Dispatch& d : level) {
        if (d.bindings.size() != kernel.bindings())
          throw std::logic_error("a dispatch's bindings do not match its kernel's layout");
        for (std::uint32_t b = 0; b < d.bindings.size(); ++b) {
          const Binding& binding = d.bindings[b];
          VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
          w.dstSet = sets[s];
          w.dstBinding = b;
          w.descriptorCount = 1;
          w.descriptorType = kernel.descriptor_type(b);
          if (w.descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER) {
            views_.push_back(texel_view(device, buffers, binding, kernel.texel_format(b)));
            view_handles.push_back(views_.back().get());
            w.pTexelBufferView = &view_handles.back();
          } else {
            infos.push_back({buffers.buffer(binding.buffer), binding.offset, binding.range});
            w.pBufferInfo = &infos.back();
          }
          writes.push_back(w);
        }
        ++s;
      }
    vkUpdateDescriptorSets(device, static_cast<std::uint32_t>(writes.size()), writes.data(), 0,
                           nullptr);
  }

  const bool timestamps = context.timestamp_valid_bits() > 0;
  if (timestamps) {
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = 2;
    queries_ = make_query_pool(device, info);
  }

  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  SUBDIV_VK_CHECK(vkBeginCommandBuffer(cmd, &begin));
  if (timestamps) vkCmdResetQueryPool(cmd, queries_.get(), 0, 2);
  if (!recording.uploads.empty()) {
    for (const Copy& c : recording.uploads) copy(cmd, buffers, c);
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  }
  if (timestamps) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries_.get(), 0);
  VkPipeline bound = VK_NULL_HANDLE;
  std::size_t s = 0;
  for (const auto& level : recording.levels) {
    for (const Dispatch& d : level) {
      const VkPipeline pipeline = d.kernel ? d.kernel->pipeline() : kernel.pipeline();
      if (pipeline != bound) vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
      bound = pipeline;
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, kernel.layout(), 0, 1,
                              &sets[s++], 0, nullptr);
      vkCmdPushConstants(cmd, kernel.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0,
                         static_cast<std::uint32_t>(d.push.size()), d.push.data());
      vkCmdDispatch(cmd, d.groups, 1, 1);
    }
    // The next level reads what this one wrote.
    memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                   VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  }
  if (timestamps) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_.get(), 1);
  if (!recording.downloads.empty()) {
    memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                   VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    for (const Copy& c : recording.downloads) copy(cmd, buffers, c);
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  } else {
    memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                   VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
                   VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  }
  SUBDIV_VK_CHECK(vkEndCommandBuffer(cmd));
  fence_ = make_fence(device);
}

ExecutionTiming RecordedJob::submit() {
  const Context& context = *context_;
  const VkDevice device = context.device();
  const bool timestamps = static_cast<bool>(queries_);
  VkFence f = fence_.get();
  SUBDIV_VK_CHECK(vkResetFences(device, 1, &f));
  VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &cmd_;
  const auto start = std::chrono::steady_clock::now();
  SUBDIV_VK_CHECK(vkQueueSubmit(context.queue(), 1, &submit, f));
  SUBDIV_VK_CHECK(vkWaitForFences(device, 1, &f, VK_TRUE, UINT64_MAX));
  ExecutionTiming timing;
  timing.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (timestamps) {
    std::uint64_t stamps[2] = {0, 0};
    SUBDIV_VK_CHECK(vkGetQueryPoolResults(device, queries_.get(), 0, 2, sizeof stamps, stamps,
                                          sizeof(std::uint64_t),
                                          VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    const std::uint32_t bits = context.timestamp_valid_bits();
    const std::uint64_t mask = bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
    const std::uint64_t ticks = ((stamps[1] & mask) - (stamps[0] & mask)) & mask;
    timing.gpu_ms = static_cast<double>(ticks) * context.info().timestamp_period_ns * 1e-6;
  }
  return timing;
}

ExecutionTiming execute(const Context& context, const Kernel& kernel, const BufferSet& buffers,
                        const Recording& recording) {
  return RecordedJob(context, kernel, buffers, recording).submit();
}

}  // namespace subdiv::vk
