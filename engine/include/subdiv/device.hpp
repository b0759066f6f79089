// Vulkan devices: what is there, and which one a job runs on.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace subdiv {

// The facts about one physical device that a user or the planner needs.
struct DeviceInfo {
  int index = -1;             // position in vkEnumeratePhysicalDevices order
  std::string name;           // deviceName
  std::string type;           // "discrete", "integrated", "virtual", "cpu", "other"
  std::string driver;         // driverName + driverInfo, e.g. "llvmpipe (Mesa 22.3.6 ...)"
  std::string api_version;    // e.g. "1.3.230"
  bool float64 = false;       // shaderFloat64
  bool int64 = false;         // shaderInt64 (float32 kernels may move 64-bit words)
  bool host_visible = false;  // a DEVICE_LOCAL memory type is also HOST_VISIBLE and COHERENT
  std::uint32_t subgroup_size = 0;
  std::uint64_t max_storage_buffer_range = 0;
  std::uint32_t max_workgroup_count_x = 0;
  std::uint32_t max_workgroup_size_x = 0;
  std::uint64_t max_allocation_size = 0;
  std::uint64_t device_memory = 0;  // size of the largest DEVICE_LOCAL heap
  std::uint64_t min_storage_offset_alignment = 0;
  // Uniform texel buffers of R32G32B32A32_UINT and R32G32_UINT texels: how the kernels read
  // their input on CPU devices, where a texel fetch costs less than a storage-buffer load.
  bool texel_input = false;
  std::uint64_t max_texel_buffer_elements = 0;
  std::uint64_t min_texel_offset_alignment = 0;
  double timestamp_period_ns = 0;  // 0 when the compute queue has no timestamps
  bool compute = false;            // has a queue family with compute
};

// A device that was not chosen, and why ("no shaderFloat64", "name does not match 'nv'").
struct DeviceRejection {
  DeviceInfo device;
  std::string reason;
};

// The outcome of a selection: the chosen device, if any, and every rejected one with its reason.
struct DeviceSelection {
  std::optional<DeviceInfo> chosen;
  std::vector<DeviceRejection> rejected;
  // One line for an error message when nothing was chosen, listing each rejection.
  std::string explain() const;
};

// Builder for device choice. Default order: discrete GPU, integrated, virtual, CPU (lavapipe).
class DeviceSelector {
 public:
  // "INDEX" or a case-insensitive substring of the name; empty means any.
  // When empty, the SUBDIV_DEVICE environment variable is used if set.
  DeviceSelector& prefer(std::string index_or_name);
  DeviceSelector& require_float64(bool required = true);
  // Enumerates devices (needs a Vulkan loader) and chooses one. Throws DeviceError when no
  // loader or no device exists at all; otherwise returns the selection, possibly empty.
  DeviceSelection select() const;
  // Chooses among already described devices (the part of select() that needs no Vulkan).
  DeviceSelection choose(const std::vector<DeviceInfo>& devices) const;

 private:
  std::string wanted_;
  bool float64_ = false;
};

// Every Vulkan device present. Throws DeviceError when there is no loader or no device.
std::vector<DeviceInfo> list_devices();

// Mesa's drivers (lavapipe among them) keep a shader cache in $MESA_SHADER_CACHE_DIR, else
// $XDG_CACHE_HOME, else ~/.cache (the home in the password database), and print "Failed to
// create ... for shader cache" on stderr when they cannot make it. Before its first Vulkan
// instance the engine checks that folder and, when it cannot be written, turns the cache off
// (setenv MESA_SHADER_CACHE_DISABLE=true), so that the driver says nothing. Returns why, in one
// line, or "" when the folder is fine or the cache is off already; the same at every call.
std::string driver_cache_notice();

}  // namespace subdiv
