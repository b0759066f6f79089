// Every VkResult goes through here: a failure becomes a subdiv::VulkanError carrying the call,
// the source location and the result's name.
#pragma once

#include <volk.h>

#include <string>

#include "subdiv/error.hpp"

namespace subdiv::vk {

// "VK_ERROR_OUT_OF_DEVICE_MEMORY" for -2, and so on; "VkResult(N)" for unknown values.
std::string result_name(int result);

// Throws VulkanError for any result below VK_SUCCESS (VK_INCOMPLETE etc. are not errors).
inline void check(VkResult result, const char* call, const char* file, int line) {
  if (result < VK_SUCCESS) throw VulkanError(call, file, line, static_cast<int>(result));
}

}  // namespace subdiv::vk

#define SUBDIV_VK_CHECK(call) ::subdiv::vk::check((call), #call, __FILE__, __LINE__)
