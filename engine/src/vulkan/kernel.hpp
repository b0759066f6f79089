// A compute kernel: the embedded SPIR-V, its descriptor set layout (N storage buffers, some of
// them uniform texel buffers in the texel-input variants: texel_format), its push-constant
// range and the pipeline, with the workgroup size as specialization constant 0.
#pragma once

#include <volk.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "vulkan/handles.hpp"

namespace subdiv::vk {

// The SPIR-V compiled into the library at build time (cmake/EmbedShaders.cmake).
std::span<const std::uint32_t> embedded_shader(const std::string& name);

// Specialization constants beyond the workgroup size (which is always constant 0).
class Specialization {
 public:
  template <typename T>
  Specialization& set(std::uint32_t id, T value) {
    static_assert(sizeof(T) == 4 || sizeof(T) == 8);
    entries_.push_back({id, static_cast<std::uint32_t>(data_.size()), sizeof(T)});
    const auto* bytes = reinterpret_cast<const std::byte*>(&value);
    data_.insert(data_.end(), bytes, bytes + sizeof(T));
    return *this;
  }
  const std::vector<VkSpecializationMapEntry>& entries() const { return entries_; }
  const std::vector<std::byte>& data() const { return data_; }
  // A key that tells two specializations apart, for caching pipelines.
  std::string key() const;

 private:
  std::vector<VkSpecializationMapEntry> entries_;
  std::vector<std::byte> data_;
};

// Whether an embedded kernel is a texel-input variant, which reads binding 0 (the level read)
// as a uniform texel buffer of R32G32B32A32_UINT texels: "_f32t" (64-bit words out) and
// "_f64t", what CPU devices run (words.glsl).
inline bool reads_texels(const std::string& name) {
  return name.ends_with("_f32t") || name.ends_with("_f64t");
}
// The format of a kernel's binding where the shader declares it a uniform texel buffer, else
// VK_FORMAT_UNDEFINED (a storage buffer): in the texel-input variants the level read, and the
// mask kernel's block starts (uvec2 texels, mask_level.comp).
VkFormat texel_format(const std::string& name, std::uint32_t binding);

class Kernel {
 public:
  // `name` is the embedded shader, e.g. "mask_level_f32"; its variant decides which bindings
  // are texel buffers (texel_format).
  static Kernel create(VkDevice device, VkPipelineCache cache, const std::string& name,
                       std::uint32_t bindings, std::uint32_t push_bytes, std::uint32_t local_size,
                       const Specialization& constants = {});

  VkPipeline pipeline() const { return pipeline_.get(); }
  VkPipelineLayout layout() const { return layout_.get(); }
  VkDescriptorSetLayout set_layout() const { return set_layout_.get(); }
  std::uint32_t bindings() const { return bindings_; }
  // The texel format of a binding read as a uniform texel buffer; VK_FORMAT_UNDEFINED for a
  // storage buffer.
  VkFormat texel_format(std::uint32_t binding) const { return texel_formats_[binding]; }
  VkDescriptorType descriptor_type(std::uint32_t binding) const {
    return texel_format(binding) != VK_FORMAT_UNDEFINED ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                                        : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  }
  std::uint32_t push_bytes() const { return push_bytes_; }
  std::uint32_t local_size() const { return local_size_; }

 private:
  DescriptorSetLayout set_layout_;
  PipelineLayout layout_;
  Pipeline pipeline_;
  std::uint32_t bindings_ = 0;
  std::uint32_t push_bytes_ = 0;
  std::uint32_t local_size_ = 0;
  std::vector<VkFormat> texel_formats_;  // per binding
};

// The pipeline cache kept across runs in a file per device. A file written for another device
// or driver (checked through the cache header) is ignored rather than handed to the driver.
class PipelineCacheFile {
 public:
  // dir empty: no file. The file name carries the device's vendor, device ID and cache UUID.
  PipelineCacheFile(VkPhysicalDevice physical, VkDevice device, const std::filesystem::path& dir);
  ~PipelineCacheFile();  // writes the cache back (temp file + rename); errors are ignored
  PipelineCacheFile(const PipelineCacheFile&) = delete;
  PipelineCacheFile& operator=(const PipelineCacheFile&) = delete;

  VkPipelineCache get() const { return cache_.get(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  VkDevice device_;
  std::filesystem::path path_;
  PipelineCache cache_;
};

}  // namespace subdiv::vk
