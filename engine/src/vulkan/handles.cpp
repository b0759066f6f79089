#include "vulkan/handles.hpp"

#include "vulkan/check.hpp"

namespace subdiv::vk {

namespace {

// Calls a vkCreateX(device, &info, nullptr, &handle) and wraps the handle at once.
template <typename Object, typename Info, typename Create>
Object create(VkDevice device, const Info& info, Create create_fn, const char* call) {
  typename Object::Handle handle = VK_NULL_HANDLE;
  check(create_fn(device, &info, nullptr, &handle), call, __FILE__, __LINE__);
  return Object(device, handle);
}

}  // namespace

Buffer make_buffer(VkDevice device, const VkBufferCreateInfo& info) {
  return create<Buffer>(device, info, vkCreateBuffer, "vkCreateBuffer");
}

BufferView make_buffer_view(VkDevice device, const VkBufferViewCreateInfo& info) {
  return create<BufferView>(device, info, vkCreateBufferView, "vkCreateBufferView");
}

Memory make_memory(VkDevice device, const VkMemoryAllocateInfo& info) {
  return create<Memory>(device, info, vkAllocateMemory, "vkAllocateMemory");
}

CommandPool make_command_pool(VkDevice device, const VkCommandPoolCreateInfo& info) {
  return create<CommandPool>(device, info, vkCreateCommandPool, "vkCreateCommandPool");
}

Fence make_fence(VkDevice device) {
  const VkFenceCreateInfo info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  return create<Fence>(device, info, vkCreateFence, "vkCreateFence");
}

DescriptorPool make_descriptor_pool(VkDevice device, const VkDescriptorPoolCreateInfo& info) {
  return create<DescriptorPool>(device, info, vkCreateDescriptorPool, "vkCreateDescriptorPool");
}

DescriptorSetLayout make_descriptor_set_layout(VkDevice device,
                                               const VkDescriptorSetLayoutCreateInfo& info) {
  return create<DescriptorSetLayout>(device, info, vkCreateDescriptorSetLayout,
                                     "vkCreateDescriptorSetLayout");
}

PipelineLayout make_pipeline_layout(VkDevice device, const VkPipelineLayoutCreateInfo& info) {
  return create<PipelineLayout>(device, info, vkCreatePipelineLayout, "vkCreatePipelineLayout");
}

Pipeline make_compute_pipeline(VkDevice device, VkPipelineCache cache,
                               const VkComputePipelineCreateInfo& info) {
  VkPipeline handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateComputePipelines(device, cache, 1, &info, nullptr, &handle));
  return Pipeline(device, handle);
}

PipelineCache make_pipeline_cache(VkDevice device, std::span<const std::byte> initial_data) {
  VkPipelineCacheCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  info.initialDataSize = initial_data.size();
  info.pInitialData = initial_data.data();
  return create<PipelineCache>(device, info, vkCreatePipelineCache, "vkCreatePipelineCache");
}

ShaderModule make_shader_module(VkDevice device, std::span<const std::uint32_t> code) {
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = code.size_bytes();
  info.pCode = code.data();
  return create<ShaderModule>(device, info, vkCreateShaderModule, "vkCreateShaderModule");
}

QueryPool make_query_pool(VkDevice device, const VkQueryPoolCreateInfo& info) {
  return create<QueryPool>(device, info, vkCreateQueryPool, "vkCreateQueryPool");
}

}  // namespace subdiv::vk
