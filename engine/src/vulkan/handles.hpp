// One small move-only owner per Vulkan object. Each make_*() wraps the handle the moment the
// create call returns it, so an exception thrown later can never leak it.
#pragma once

#include <volk.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>

namespace subdiv::vk {

// Owns one handle created from a VkDevice; Destroy is a functor calling vkDestroyX.
template <typename T, typename Destroy>
class DeviceObject {
 public:
  using Handle = T;
  DeviceObject() = default;
  DeviceObject(VkDevice device, T handle) : device_(device), handle_(handle) {}
  DeviceObject(DeviceObject&& other) noexcept
      : device_(other.device_), handle_(std::exchange(other.handle_, T(VK_NULL_HANDLE))) {}
  DeviceObject& operator=(DeviceObject&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = other.device_;
      handle_ = std::exchange(other.handle_, T(VK_NULL_HANDLE));
    }
    return *this;
  }
  DeviceObject(const DeviceObject&) = delete;
  DeviceObject& operator=(const DeviceObject&) = delete;
  ~DeviceObject() { reset(); }

  T get() const { return handle_; }
  explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }
  void reset() {
    if (handle_ != VK_NULL_HANDLE) Destroy{}(device_, handle_);
    handle_ = VK_NULL_HANDLE;
  }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  T handle_ = VK_NULL_HANDLE;
};

#define SUBDIV_DEVICE_OBJECT(Name, VkType, destroy)                                             \
  struct Name##Destroy {                                                                        \
    void operator()(VkDevice device, VkType handle) const { destroy(device, handle, nullptr); } \
  };                                                                                            \
  using Name = DeviceObject<VkType, Name##Destroy>;

SUBDIV_DEVICE_OBJECT(Buffer, VkBuffer, vkDestroyBuffer)
SUBDIV_DEVICE_OBJECT(BufferView, VkBufferView, vkDestroyBufferView)
SUBDIV_DEVICE_OBJECT(Memory, VkDeviceMemory, vkFreeMemory)
SUBDIV_DEVICE_OBJECT(CommandPool, VkCommandPool, vkDestroyCommandPool)
SUBDIV_DEVICE_OBJECT(Fence, VkFence, vkDestroyFence)
SUBDIV_DEVICE_OBJECT(DescriptorPool, VkDescriptorPool, vkDestroyDescriptorPool)
SUBDIV_DEVICE_OBJECT(DescriptorSetLayout, VkDescriptorSetLayout, vkDestroyDescriptorSetLayout)
SUBDIV_DEVICE_OBJECT(PipelineLayout, VkPipelineLayout, vkDestroyPipelineLayout)
SUBDIV_DEVICE_OBJECT(Pipeline, VkPipeline, vkDestroyPipeline)
SUBDIV_DEVICE_OBJECT(PipelineCache, VkPipelineCache, vkDestroyPipelineCache)
SUBDIV_DEVICE_OBJECT(ShaderModule, VkShaderModule, vkDestroyShaderModule)
SUBDIV_DEVICE_OBJECT(QueryPool, VkQueryPool, vkDestroyQueryPool)
#undef SUBDIV_DEVICE_OBJECT

Buffer make_buffer(VkDevice device, const VkBufferCreateInfo& info);
BufferView make_buffer_view(VkDevice device, const VkBufferViewCreateInfo& info);
Memory make_memory(VkDevice device, const VkMemoryAllocateInfo& info);
CommandPool make_command_pool(VkDevice device, const VkCommandPoolCreateInfo& info);
Fence make_fence(VkDevice device);
DescriptorPool make_descriptor_pool(VkDevice device, const VkDescriptorPoolCreateInfo& info);
DescriptorSetLayout make_descriptor_set_layout(VkDevice device,
                                               const VkDescriptorSetLayoutCreateInfo& info);
PipelineLayout make_pipeline_layout(VkDevice device, const VkPipelineLayoutCreateInfo& info);
Pipeline make_compute_pipeline(VkDevice device, VkPipelineCache cache,
                               const VkComputePipelineCreateInfo& info);
PipelineCache make_pipeline_cache(VkDevice device, std::span<const std::byte> initial_data);
ShaderModule make_shader_module(VkDevice device, std::span<const std::uint32_t> code);
QueryPool make_query_pool(VkDevice device, const VkQueryPoolCreateInfo& info);

// The instance and device own everything else, so they are owners of their own.
class Instance {
 public:
  Instance() = default;
  explicit Instance(VkInstance handle) : handle_(handle) {}
  Instance(Instance&& other) noexcept : handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
  Instance& operator=(Instance&& other) noexcept {
    std::swap(handle_, other.handle_);
    return *this;
  }
  ~Instance() {
    if (handle_) vkDestroyInstance(handle_, nullptr);
  }
  VkInstance get() const { return handle_; }

 private:
  VkInstance handle_ = VK_NULL_HANDLE;
};

class Device {
 public:
  Device() = default;
  explicit Device(VkDevice handle) : handle_(handle) {}
  Device(Device&& other) noexcept : handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
  Device& operator=(Device&& other) noexcept {
    std::swap(handle_, other.handle_);
    return *this;
  }
  ~Device() {
    if (handle_) {
      vkDeviceWaitIdle(handle_);
      vkDestroyDevice(handle_, nullptr);
    }
  }
  VkDevice get() const { return handle_; }

 private:
  VkDevice handle_ = VK_NULL_HANDLE;
};

class DebugMessenger {
 public:
  DebugMessenger() = default;
  DebugMessenger(VkInstance instance, VkDebugUtilsMessengerEXT handle)
      : instance_(instance), handle_(handle) {}
  DebugMessenger(DebugMessenger&& other) noexcept
      : instance_(other.instance_), handle_(std::exchange(other.handle_, VK_NULL_HANDLE)) {}
  DebugMessenger& operator=(DebugMessenger&& other) noexcept {
    std::swap(instance_, other.instance_);
    std::swap(handle_, other.handle_);
    return *this;
  }
  ~DebugMessenger() {
    if (handle_) vkDestroyDebugUtilsMessengerEXT(instance_, handle_, nullptr);
  }

 private:
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT handle_ = VK_NULL_HANDLE;
};

}  // namespace subdiv::vk
