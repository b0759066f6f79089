// The Vulkan context: loader, instance (with the validation layer when asked), the chosen
// physical device, a logical device with one compute queue, and validation message counting.
#pragma once

#include <volk.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "settings.hpp"
#include "subdiv/device.hpp"
#include "subdiv/types.hpp"
#include "vulkan/handles.hpp"

namespace subdiv::vk {

// Loads the Vulkan loader once per process; throws DeviceError when it is missing.
void load_loader();

// An instance without layers, for enumeration only.
Instance make_plain_instance();

// Every physical device of an instance; throws DeviceError when there is none.
std::vector<VkPhysicalDevice> physical_devices(VkInstance instance);

// The facts about one physical device (index = its enumeration position).
DeviceInfo describe(VkPhysicalDevice device, int index);

// Counts validation warnings and errors delivered to a debug-utils messenger.
class ValidationCounter {
 public:
  void record(VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT type,
              const char* message);
  ValidationReport report() const;

 private:
  mutable std::mutex mutex_;
  ValidationReport report_;
};

class Context {
 public:
  // Selects a device as RefinerOptions says and creates the logical device.
  Context(const RefinerOptions& options, const Settings& settings);
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  VkDevice device() const { return device_.get(); }
  VkPhysicalDevice physical() const { return physical_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queue_family() const { return queue_family_; }
  const DeviceInfo& info() const { return info_; }
  std::uint32_t timestamp_valid_bits() const { return timestamp_bits_; }
  ValidationReport validation_report() const;
  // SUBDIV_FORCE_STAGING=1: treat device memory as not host-visible, so that the staging path
  // of discrete GPUs runs (and is tested) on lavapipe too.
  bool force_staging() const { return force_staging_; }

 private:
  bool force_staging_ = false;
  std::unique_ptr<ValidationCounter> counter_;  // stable address for the messenger callback
  Instance instance_;
  DebugMessenger messenger_;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  DeviceInfo info_;
  Device device_;
  VkQueue queue_ = VK_NULL_HANDLE;
  std::uint32_t queue_family_ = 0;
  std::uint32_t timestamp_bits_ = 0;
};

}  // namespace subdiv::vk
