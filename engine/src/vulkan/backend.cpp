#include "vulkan/backend.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <map>

#include "kernel_params.h"
#include "spec_constants.h"
#include "subdiv/error.hpp"
#include "vulkan/job_recipe.hpp"
#include "vulkan/policy.hpp"

namespace subdiv::vk {

// The parameter structs are shared with GLSL (shaders/kernel_params.h): pin their layout.
static_assert(sizeof(gpu::MaskLevelParams) == 7 * 4 && alignof(gpu::MaskLevelParams) == 4);
static_assert(offsetof(gpu::MaskLevelParams, in_base) == 2 * 4);
static_assert(offsetof(gpu::MaskLevelParams, first_output) == 6 * 4);
static_assert(sizeof(gpu::IfsLevelParams) == 8 * 4);
static_assert(offsetof(gpu::IfsLevelParams, row_count) == 7 * 4);
static_assert(sizeof(gpu::IfsUnrolledParams) == 5 * 4);
static_assert(sizeof(gpu::MaskLevelParams) <= 128, "Vulkan guarantees 128 bytes of push constants");

namespace {

// The embedded kernel for a precision; `words64`: the float32 one that moves 64-bit words,
// `texels`: that one reading its input as texels, where the kernel has them (see
// VulkanBackend::words64 and texel_input).
std::string variant(const std::string& kernel, std::size_t scalar_bytes, bool words64 = false,
                    bool texels = false) {
  if (scalar_bytes == 8) return kernel + (texels ? "_f64t" : "_f64");
  if (texels) return kernel + "_f32t";  // texels come with words64 (use_texel_input)
  return kernel + (words64 ? "_f32w" : "_f32");
}

}  // namespace

VulkanBackend::VulkanBackend(const RefinerOptions& options, const Settings& settings,
                             std::uint64_t resident_before)
    : context_(options, settings) {
  std::filesystem::path dir;
  if (options.pipeline_cache_dir.empty())
    dir = settings.cache_dir;
  else if (options.pipeline_cache_dir != "-")
    dir = options.pipeline_cache_dir;
  cache_ = std::make_unique<PipelineCacheFile>(context_.physical(), context_.device(), dir);
  cache_dir_ = dir.string();
  if (settings.tune != false) wisdom_ = load_wisdom(cache_dir_, context_.info());
  settings_ = settings;
  policy_ = device_policy(context_.info(), settings, wisdom_ ? &*wisdom_ : nullptr);
  limits_ = PlanLimits::from_device(context_.info(), policy_.texel_input).lowered(settings);
  // What the loader, the driver and any layer keep resident, for limits that bound the process.
  const std::uint64_t after = resident_bytes();
  driver_bytes_ = after > resident_before ? after - resident_before : 0;
}

Precision VulkanBackend::level_precision(Precision asked) const {
  if (asked == Precision::F64 && !info().float64)
    throw InputError("precision f64: device '" + info().name +
                     "' has no shaderFloat64; use Precision::F32 or Backend::Cpu");
  return asked;
}

std::unique_ptr<PreparedRun> VulkanBackend::prepare(const MaskScheme&,
                                                    std::shared_ptr<const MaskPlan> plan,
                                                    const CurveBatch& input, bool all_levels) {
  return prepare(std::move(plan), input, all_levels);
}

std::unique_ptr<PreparedRun> VulkanBackend::prepare(const IfsScheme& scheme,
                                                    std::shared_ptr<const IfsPlan> plan,
                                                    const PieceBatch& input, bool all_levels) {
  return prepare(*plan, scheme, input, all_levels);
}

std::string VulkanBackend::describe_policy() const {
  std::string text = policy_.words64 ? "float levels in 64-bit words" : "float levels as vec4s";
  if (policy_.texel_input) text += ", input read as texels";
  if (!wisdom_) return text + " (built-in defaults)";
  return text + " (wisdom " + wisdom_path(cache_dir_, info()) + ": " + wisdom_->measured + ")";
}

std::string VulkanBackend::kernel_name(const MaskPlan& plan) const {
  return variant("mask_level", plan.scalar_bytes, words64(), texel_input());
}

std::string VulkanBackend::kernel_name(const IfsPlan& plan) const {
  return plan.group > 0 ? variant("ifs_unrolled", plan.scalar_bytes, words64(), texel_input())
                        : variant("ifs_level", plan.scalar_bytes);
}

PlanLimits VulkanBackend::limits() const { return limits_; }

std::unique_ptr<DeviceJob> VulkanBackend::build(JobRecipe& recipe) {
  recipe.compile();
  std::unique_ptr<DeviceJob> job(new DeviceJob(context_, limits(), reuse_ ? &pool_ : nullptr));
  StagedBuffers& buffers = job->buffers_;
  recipe.add_buffers(buffers, job->outputs_);
  buffers.allocate();
  recipe.fill(buffers);
  Recording recording{buffers.uploads(), {}, buffers.downloads()};
  recording.levels = recipe.record(buffers.set(), limits().binding_alignment);
  job->recorded_ =
      std::make_unique<RecordedJob>(context_, recipe.any_kernel(), buffers.set(), recording);
  return job;
}

std::uint64_t DeviceJob::device_bytes() const {
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < buffers_.set().count(); ++i) total += buffers_.set().size(i);
  return total;
}

const Kernel& VulkanBackend::kernel(const std::string& name, std::uint32_t bindings,
                                    std::uint32_t push_bytes, const Specialization& constants) {
  const std::string key = name + constants.key();
  auto it = kernels_.find(key);
  if (it == kernels_.end())
    it = kernels_
             .emplace(key, Kernel::create(context_.device(), cache_->get(), name, bindings,
                                          push_bytes, limits().local_size, constants))
             .first;
  return it->second;
}

}  // namespace subdiv::vk
