#include "vulkan/check.hpp"

#include <string>

namespace subdiv::vk {

std::string result_name(int result) {
  switch (static_cast<VkResult>(result)) {
#define SUBDIV_RESULT_CASE(name) \
  case name:                     \
    return #name;
    SUBDIV_RESULT_CASE(VK_SUCCESS)
    SUBDIV_RESULT_CASE(VK_NOT_READY)
    SUBDIV_RESULT_CASE(VK_TIMEOUT)
    SUBDIV_RESULT_CASE(VK_INCOMPLETE)
    SUBDIV_RESULT_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    SUBDIV_RESULT_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    SUBDIV_RESULT_CASE(VK_ERROR_INITIALIZATION_FAILED)
    SUBDIV_RESULT_CASE(VK_ERROR_DEVICE_LOST)
    SUBDIV_RESULT_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    SUBDIV_RESULT_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    SUBDIV_RESULT_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    SUBDIV_RESULT_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    SUBDIV_RESULT_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    SUBDIV_RESULT_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    SUBDIV_RESULT_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    SUBDIV_RESULT_CASE(VK_ERROR_FRAGMENTED_POOL)
    SUBDIV_RESULT_CASE(VK_ERROR_UNKNOWN)
    SUBDIV_RESULT_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    SUBDIV_RESULT_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    SUBDIV_RESULT_CASE(VK_ERROR_FRAGMENTATION)
    SUBDIV_RESULT_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
#undef SUBDIV_RESULT_CASE
    default:
      return "VkResult(" + std::to_string(result) + ")";
  }
}

}  // namespace subdiv::vk

namespace subdiv {

// Defined here, beside the VkResult names it uses, so that the vocabulary of errors needs no
// Vulkan.
VulkanError::VulkanError(const std::string& call, const char* file, int line, int result)
    : DeviceError(call + " failed with " + vk::result_name(result) + " (" + file + ":" +
                  std::to_string(line) + ")"),
      result_(result) {}

}  // namespace subdiv
