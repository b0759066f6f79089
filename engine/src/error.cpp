#include "subdiv/error.hpp"

#include <string>

#include "vulkan/check.hpp"

namespace subdiv {

VulkanError::VulkanError(const std::string& call, const char* file, int line, int result)
    : DeviceError(call + " failed with " + vk::result_name(result) + " (" + file + ":" +
                  std::to_string(line) + ")"),
      result_(result) {}

}  // namespace subdiv
