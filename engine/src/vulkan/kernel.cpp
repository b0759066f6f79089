#include "vulkan/kernel.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "spec_constants.h"
#include "vulkan/check.hpp"

namespace subdiv::vk {

std::string Specialization::key() const {
  std::string key;
  char text[24];
  for (const VkSpecializationMapEntry& e : entries_) {
    std::uint64_t value = 0;
    std::memcpy(&value, data_.data() + e.offset, e.size);
    std::snprintf(text, sizeof text, "/%u=%llx", e.constantID,
                  static_cast<unsigned long long>(value));
    key += text;
  }
  return key;
}

VkFormat texel_format(const std::string& name, std::uint32_t binding) {
  if (!reads_texels(name)) return VK_FORMAT_UNDEFINED;
  if (binding == 0) return VK_FORMAT_R32G32B32A32_UINT;
  if (binding == 3 && name.starts_with("mask_level")) return VK_FORMAT_R32G32_UINT;
  return VK_FORMAT_UNDEFINED;
}

Kernel Kernel::create(VkDevice device, VkPipelineCache cache, const std::string& name,
                      std::uint32_t bindings, std::uint32_t push_bytes, std::uint32_t local_size,
                      const Specialization& constants) {
  Kernel k;
  k.bindings_ = bindings;
  k.push_bytes_ = push_bytes;
  k.local_size_ = local_size;
  for (std::uint32_t b = 0; b < bindings; ++b)
    k.texel_formats_.push_back(vk::texel_format(name, b));

  std::vector<VkDescriptorSetLayoutBinding> layout_bindings(bindings);
  for (std::uint32_t b = 0; b < bindings; ++b) {
    layout_bindings[b].binding = b;
    layout_bindings[b].descriptorType = k.descriptor_type(b);
    layout_bindings[b].descriptorCount = 1;
    layout_bindings[b].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo set_info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.bindingCount = bindings;
  set_info.pBindings = layout_bindings.data();
  k.set_layout_ = make_descriptor_set_layout(device, set_info);

  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
  VkDescriptorSetLayout set_layout = k.set_layout_.get();
  VkPipelineLayoutCreateInfo layout_info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &set_layout;
  layout_info.pushConstantRangeCount = 1;
  layout_info.pPushConstantRanges = &push;
  k.layout_ = make_pipeline_layout(device, layout_info);

  ShaderModule module = make_shader_module(device, embedded_shader(name));
  // Constant 0 is the workgroup size; the others follow it in one data block.
  std::vector<VkSpecializationMapEntry> entries{{SUBDIV_SC_LOCAL_SIZE, 0, sizeof(std::uint32_t)}};
  std::vector<std::byte> data(sizeof(std::uint32_t));
  std::memcpy(data.data(), &k.local_size_, sizeof(std::uint32_t));
  for (VkSpecializationMapEntry e : constants.entries()) {
    e.offset += static_cast<std::uint32_t>(data.size());
    entries.push_back(e);
  }
  data.insert(data.end(), constants.data().begin(), constants.data().end());
  VkSpecializationInfo specialization{static_cast<std::uint32_t>(entries.size()), entries.data(),
                                      data.size(), data.data()};
  VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  info.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module.get();
  info.stage.pName = "main";
  info.stage.pSpecializationInfo = &specialization;
  info.layout = k.layout_.get();
  k.pipeline_ = make_compute_pipeline(device, cache, info);
  return k;
}

namespace {

// The 32-byte header every pipeline cache starts with (VkPipelineCacheHeaderVersionOne).
bool header_matches(const std::vector<char>& data, const VkPhysicalDeviceProperties& props) {
  if (data.size() < 32) return false;
  std::uint32_t words[4];
  std::memcpy(words, data.data(), sizeof words);
  return words[0] >= 32 && words[1] == VK_PIPELINE_CACHE_HEADER_VERSION_ONE &&
         words[2] == props.vendorID && words[3] == props.deviceID &&
         std::memcmp(data.data() + 16, props.pipelineCacheUUID, VK_UUID_SIZE) == 0;
}

}  // namespace

PipelineCacheFile::PipelineCacheFile(VkPhysicalDevice physical, VkDevice device,
                                     const std::filesystem::path& dir)
    : device_(device) {
  VkPhysicalDeviceProperties props{};
  vkGetPhysicalDeviceProperties(physical, &props);
  std::vector<char> data;
  if (!dir.empty()) {
    char name[64];
    std::snprintf(name, sizeof name, "pipelines-%04x-%04x-", props.vendorID, props.deviceID);
    std::string uuid;
    for (std::uint8_t b : props.pipelineCacheUUID) {
      char hex[3];
      std::snprintf(hex, sizeof hex, "%02x", b);
      uuid += hex;
    }
    path_ = dir / (std::string(name) + uuid + ".bin");
    std::ifstream in(path_, std::ios::binary);
    data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (!header_matches(data, props)) data.clear();
  }
  cache_ = make_pipeline_cache(device, std::as_bytes(std::span(data)));
}

PipelineCacheFile::~PipelineCacheFile() {
  if (path_.empty()) return;
  std::size_t size = 0;
  if (vkGetPipelineCacheData(device_, cache_.get(), &size, nullptr) != VK_SUCCESS) return;
  std::vector<char> data(size);
  if (vkGetPipelineCacheData(device_, cache_.get(), &size, data.data()) != VK_SUCCESS) return;
  std::error_code error;
  std::filesystem::create_directories(path_.parent_path(), error);
  const auto temp = path_.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::binary);
    out.write(data.data(), static_cast<std::streamsize>(size));
    if (!out) {
      std::filesystem::remove(temp, error);
      return;
    }
  }
  std::filesystem::rename(temp, path_, error);
  if (error) std::filesystem::remove(temp, error);
}

}  // namespace subdiv::vk
