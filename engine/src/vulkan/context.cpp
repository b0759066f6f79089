#include "vulkan/context.hpp"

#include <pwd.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "vulkan/check.hpp"

namespace subdiv::vk {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string version_string(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

std::string type_name(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "cpu";
    default:
      return "other";
  }
}

// The first queue family with compute; -1 if none.
int compute_family(VkPhysicalDevice device, std::uint32_t* timestamp_bits) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(device, &count, families.data());
  for (std::uint32_t i = 0; i < count; ++i) {
    if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
      if (timestamp_bits) *timestamp_bits = families[i].timestampValidBits;
      return static_cast<int>(i);
    }
  }
  return -1;
}

bool has_layer(const char* name) {
  std::uint32_t count = 0;
  SUBDIV_VK_CHECK(vkEnumerateInstanceLayerProperties(&count, nullptr));
  std::vector<VkLayerProperties> layers(count);
  SUBDIV_VK_CHECK(vkEnumerateInstanceLayerProperties(&count, layers.data()));
  return std::any_of(layers.begin(), layers.end(), [&](const VkLayerProperties& l) {
    return std::strcmp(l.layerName, name) == 0;
  });
}

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                          VkDebugUtilsMessageTypeFlagsEXT type,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data,
                                          void* user) {
  static_cast<ValidationCounter*>(user)->record(severity, type, data->pMessage);
  return VK_FALSE;
}

VkApplicationInfo application_info() {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "subdiv";
  app.pEngineName = "subdiv";
  app.apiVersion = VK_API_VERSION_1_2;
  return app;
}

// vkCreateInstance, with the common failure (no driver at all) explained.
VkInstance create_instance(const VkInstanceCreateInfo& info) {
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult result = vkCreateInstance(&info, nullptr, &instance);
  if (result == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw DeviceError(
        "no Vulkan driver found (vkCreateInstance: VK_ERROR_INCOMPATIBLE_DRIVER): install one, "
        "e.g. mesa-vulkan-drivers for lavapipe, or use Backend::Cpu");
  SUBDIV_VK_CHECK(result);
  return instance;
}

// Where Mesa's shader cache lives (util/disk_cache_os.c): $MESA_SHADER_CACHE_DIR, else
// $XDG_CACHE_HOME (even empty), else the password database's home + "/.cache" (not $HOME);
// then "mesa_shader_cache" inside. Each folder is made with one mkdir, parent first.
struct MesaCache {
  std::string variable;  // the one that named the base ("" for the home)
  std::vector<std::string> folders;
};

MesaCache mesa_cache(const Settings& settings) {
  if (!settings.mesa_cache_variable.empty()) {
    const std::string& base = settings.mesa_cache_base;
    return {settings.mesa_cache_variable, {base, base + "/mesa_shader_cache"}};
  }
  std::vector<char> buffer(16384);
  passwd entry{}, *found = nullptr;
  if (::getpwuid_r(::getuid(), &entry, buffer.data(), buffer.size(), &found) != 0 || !found)
    return {};
  const std::string base = std::string(found->pw_dir) + "/.cache";
  return {"", {base, base + "/mesa_shader_cache"}};
}

// Why the last of the cache's folders cannot be made or written, or "" when it can.
std::string unusable(const MesaCache& cache) {
  for (const std::string& folder : cache.folders) {
    if (folder.empty()) return cache.variable + " is empty";
    struct stat st {};
    if (::stat(folder.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) return folder + " is not a folder";
      continue;
    }
    if (errno != ENOENT) return folder + ": " + std::strerror(errno);
    // Missing: Mesa makes it (and those below) if its parent is a folder it may write.
    const std::string parent = std::filesystem::path(folder).parent_path().string();
    if (::access(parent.empty() ? "." : parent.c_str(), W_OK | X_OK) != 0)
      return "cannot create " + folder + ": " + std::strerror(errno);
    return "";
  }
  if (!cache.folders.empty() && ::access(cache.folders.back().c_str(), W_OK | X_OK) != 0)
    return cache.folders.back() + ": " + std::strerror(errno);
  return "";
}

}  // namespace

std::vector<VkPhysicalDevice> physical_devices(VkInstance instance) {
  std::uint32_t count = 0;
  SUBDIV_VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, nullptr));
  std::vector<VkPhysicalDevice> devices(count);
  SUBDIV_VK_CHECK(vkEnumeratePhysicalDevices(instance, &count, devices.data()));
  if (devices.empty())
    throw DeviceError(
        "no Vulkan device found (install a driver, e.g. mesa-vulkan-drivers for lavapipe, or use "
        "Backend::Cpu)");
  return devices;
}

void load_loader() {
  subdiv::driver_cache_notice();  // before a driver is loaded, so that it reads the variable
  static const VkResult result = volkInitialize();
  if (result != VK_SUCCESS)
    throw DeviceError(
        "no Vulkan loader found (libvulkan.so.1): install libvulkan1 and a driver such as "
        "mesa-vulkan-drivers, or use Backend::Cpu");
}

Instance make_plain_instance() {
  load_loader();
  VkApplicationInfo app = application_info();
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  const VkInstance handle = create_instance(info);
  Instance instance(handle);
  volkLoadInstance(handle);
  return instance;
}

DeviceInfo describe(VkPhysicalDevice device, int index) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceSubgroupProperties subgroup{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceMaintenance3Properties maintenance3{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  driver.pNext = &subgroup;
  subgroup.pNext = &maintenance3;
  VkPhysicalDeviceProperties2 properties{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  properties.pNext = &driver;
  vkGetPhysicalDeviceProperties2(device, &properties);
  VkPhysicalDeviceFeatures features{};
  vkGetPhysicalDeviceFeatures(device, &features);
  VkPhysicalDeviceMemoryProperties memory{};
  vkGetPhysicalDeviceMemoryProperties(device, &memory);

  const VkPhysicalDeviceLimits& limits = properties.properties.limits;
  DeviceInfo info;
  info.index = index;
  info.name = properties.properties.deviceName;
  info.type = type_name(properties.properties.deviceType);
  info.driver = std::string(driver.driverName) + " (" + driver.driverInfo + ")";
  info.api_version = version_string(properties.properties.apiVersion);
  info.float64 = features.shaderFloat64 == VK_TRUE;
  info.int64 = features.shaderInt64 == VK_TRUE;
  info.subgroup_size = subgroup.subgroupSize;
  info.max_storage_buffer_range = limits.maxStorageBufferRange;
  info.max_workgroup_count_x = limits.maxComputeWorkGroupCount[0];
  info.max_workgroup_size_x =
      std::min(limits.maxComputeWorkGroupSize[0], limits.maxComputeWorkGroupInvocations);
  info.max_allocation_size = maintenance3.maxMemoryAllocationSize;
  info.min_storage_offset_alignment = limits.minStorageBufferOffsetAlignment;
  // The texel formats the texel-input kernels read (vec4s, and the mask kernel's block starts).
  info.texel_input = true;
  for (VkFormat format : {VK_FORMAT_R32G32B32A32_UINT, VK_FORMAT_R32G32_UINT}) {
    VkFormatProperties texel_format{};
    vkGetPhysicalDeviceFormatProperties(device, format, &texel_format);
    info.texel_input = info.texel_input && (texel_format.bufferFeatures &
                                            VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT) != 0;
  }
  info.max_texel_buffer_elements = limits.maxTexelBufferElements;
  info.min_texel_offset_alignment = limits.minTexelBufferOffsetAlignment;
  for (std::uint32_t h = 0; h < memory.memoryHeapCount; ++h)
    if (memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.device_memory = std::max<std::uint64_t>(info.device_memory, memory.memoryHeaps[h].size);
  for (std::uint32_t t = 0; t < memory.memoryTypeCount; ++t) {
    const VkMemoryPropertyFlags f = memory.memoryTypes[t].propertyFlags;
    const VkMemoryPropertyFlags want = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT |
                                       VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                       VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    // Host-visible device memory only counts when it is the whole heap (UMA, lavapipe), not a
    // 256 MiB BAR window of a discrete GPU.
    const VkDeviceSize heap = memory.memoryHeaps[memory.memoryTypes[t].heapIndex].size;
    if ((f & want) == want && heap == info.device_memory) info.host_visible = true;
  }
  std::uint32_t timestamp_bits = 0;
  info.compute = compute_family(device, &timestamp_bits) >= 0;
  info.timestamp_period_ns = timestamp_bits ? limits.timestampPeriod : 0.0;
  return info;
}

void ValidationCounter::record(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                               VkDebugUtilsMessageTypeFlagsEXT type, const char* message) {
  // The loader sends INFO / VERBOSE general messages even on a clean run: only validation
  // (and performance) warnings and errors count.
  if (!(type & (VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT)))
    return;
  const bool error = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  const bool warning = severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT;
  if (!error && !warning) return;
  std::lock_guard lock(mutex_);
  (error ? report_.errors : report_.warnings)++;
  if (report_.messages.size() < 32) report_.messages.emplace_back(message ? message : "");
}

ValidationReport ValidationCounter::report() const {
  std::lock_guard lock(mutex_);
  return report_;
}

Context::Context(const RefinerOptions& options, const Settings& settings)
    : counter_(std::make_unique<ValidationCounter>()) {
  load_loader();
  force_staging_ = settings.force_staging;
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (options.validation) {
    if (!has_layer(kValidationLayer))
      throw DeviceError(std::string("validation layer ") + kValidationLayer +
                        " is not installed (Debian: apt-get install vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkDebugUtilsMessengerCreateInfoEXT messenger{
      VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  messenger.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messenger.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                          VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                          VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messenger.pfnUserCallback = on_message;
  messenger.pUserData = counter_.get();

  VkValidationFeatureEnableEXT sync = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = &sync;

  VkApplicationInfo app = application_info();
  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  if (options.validation) {
    // Chained so that instance creation and destruction are validated as well.
    info.pNext = &messenger;
    if (options.sync_validation) messenger.pNext = &features;
  }
  const VkInstance instance = create_instance(info);
  instance_ = Instance(instance);
  volkLoadInstance(instance);
  if (options.validation) {
    messenger.pNext = nullptr;
    VkDebugUtilsMessengerEXT handle = VK_NULL_HANDLE;
    SUBDIV_VK_CHECK(vkCreateDebugUtilsMessengerEXT(instance, &messenger, nullptr, &handle));
    messenger_ = DebugMessenger(instance, handle);
  }

  DeviceSelector selector;
  selector.prefer(options.device.empty() ? settings.device : options.device)
      .require_float64(options.need_float64);
  const std::vector<VkPhysicalDevice> devices = physical_devices(instance);
  std::vector<DeviceInfo> infos;
  for (std::size_t i = 0; i < devices.size(); ++i)
    infos.push_back(describe(devices[i], static_cast<int>(i)));
  const DeviceSelection selection = selector.choose(infos);
  if (!selection.chosen) throw DeviceError(selection.explain());
  info_ = *selection.chosen;
  physical_ = devices.at(static_cast<std::size_t>(info_.index));

  const int family = compute_family(physical_, &timestamp_bits_);
  queue_family_ = static_cast<std::uint32_t>(family);
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue.queueFamilyIndex = queue_family_;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  VkPhysicalDeviceFeatures enabled{};
  enabled.shaderFloat64 = info_.float64 ? VK_TRUE : VK_FALSE;
  enabled.shaderInt64 = info_.int64 ? VK_TRUE : VK_FALSE;
  VkDeviceCreateInfo device_info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  device_info.queueCreateInfoCount = 1;
  device_info.pQueueCreateInfos = &queue;
  device_info.pEnabledFeatures = &enabled;
  VkDevice device = VK_NULL_HANDLE;
  SUBDIV_VK_CHECK(vkCreateDevice(physical_, &device_info, nullptr, &device));
  device_ = Device(device);
  // Device functions go through the loader's dispatch (volkLoadInstance), not volkLoadDevice:
  // volk's device pointers are global and two Refiners may use two devices.
  vkGetDeviceQueue(device, queue_family_, 0, &queue_);
}

ValidationReport Context::validation_report() const { return counter_->report(); }

}  // namespace subdiv::vk

namespace subdiv {

std::string driver_cache_notice() {
  // Once, before any instance: the variables must be set before a driver reads them.
  static const std::string notice = [] {
    const Settings settings = Settings::from_environment();
    if (settings.mesa_cache_disabled) return std::string();
    const vk::MesaCache cache = vk::mesa_cache(settings);
    const std::string why = vk::unusable(cache);
    if (why.empty()) return why;
    ::setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
    const std::string folder = cache.folders.front().empty()
                                   ? "$" + cache.variable + "/mesa_shader_cache"
                                   : cache.folders.back();
    return "the shader cache folder " + folder + " cannot be written (" + why +
           "); the driver's shader cache is off for this run (MESA_SHADER_CACHE_DISABLE=true)";
  }();
  return notice;
}

}  // namespace subdiv
