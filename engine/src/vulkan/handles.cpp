#include "vulkan/handles.hpp"

#include "vulkan/check.hpp"

namespace subdiv::vk {

Buffer make_buffer(VkDevice device, const VkBufferCreateInfo& info) {
  VkBuffer handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateBuffer(device, &info, nullptr, &handle));
  return Buffer(device, handle);
}

Memory make_memory(VkDevice device, const VkMemoryAllocateInfo& info) {
  VkDeviceMemory handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkAllocateMemory(device, &info, nullptr, &handle));
  return Memory(device, handle);
}

CommandPool make_command_pool(VkDevice device, const VkCommandPoolCreateInfo& info) {
  VkCommandPool handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateCommandPool(device, &info, nullptr, &handle));
  return CommandPool(device, handle);
}

Fence make_fence(VkDevice device) {
  VkFenceCreateInfo info{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateFence(device, &info, nullptr, &handle));
  return Fence(device, handle);
}

DescriptorPool make_descriptor_pool(VkDevice device, const VkDescriptorPoolCreateInfo& info) {
  VkDescriptorPool handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateDescriptorPool(device, &info, nullptr, &handle));
  return DescriptorPool(device, handle);
}

DescriptorSetLayout make_descriptor_set_layout(VkDevice device,
                                               const VkDescriptorSetLayoutCreateInfo& info) {
  VkDescriptorSetLayout handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateDescriptorSetLayout(device, &info, nullptr, &handle));
  return DescriptorSetLayout(device, handle);
}

PipelineLayout make_pipeline_layout(VkDevice device, const VkPipelineLayoutCreateInfo& info) {
  VkPipelineLayout handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreatePipelineLayout(device, &info, nullptr, &handle));
  return PipelineLayout(device, handle);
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
  VkPipelineCache handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreatePipelineCache(device, &info, nullptr, &handle));
  return PipelineCache(device, handle);
}

ShaderModule make_shader_module(VkDevice device, std::span<const std::uint32_t> code) {
  VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = code.size_bytes();
  info.pCode = code.data();
  VkShaderModule handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateShaderModule(device, &info, nullptr, &handle));
  return ShaderModule(device, handle);
}

QueryPool make_query_pool(VkDevice device, const VkQueryPoolCreateInfo& info) {
  VkQueryPool handle = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateQueryPool(device, &info, nullptr, &handle));
  return QueryPool(device, handle);
}

}  // namespace subdiv::vk
