#include "vulkan/backend.hpp"

#include <cstddef>
#include <cstring>

#include "kernel_params.h"

namespace subdiv::vk {

// The parameter structs are shared with GLSL (shaders/kernel_params.h): pin their layout.
static_assert(sizeof(gpu::MaskLevelParams) == 14 * 4 && alignof(gpu::MaskLevelParams) == 4);
static_assert(offsetof(gpu::MaskLevelParams, in_base) == 6 * 4);
static_assert(offsetof(gpu::MaskLevelParams, support) == 13 * 4);
static_assert(sizeof(gpu::IfsLevelParams) == 8 * 4);
static_assert(offsetof(gpu::IfsLevelParams, row_count) == 7 * 4);
static_assert(sizeof(gpu::MaskLevelParams) <= 128, "Vulkan guarantees 128 bytes of push constants");

namespace {

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                        VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                        VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr VkBufferUsageFlags kStaging =
    VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

template <typename T>
std::vector<std::byte> as_push(const T& params) {
  std::vector<std::byte> bytes(sizeof(T));
  std::memcpy(bytes.data(), &params, sizeof(T));
  return bytes;
}

std::uint32_t groups_for(std::uint64_t invocations, std::uint32_t local_size) {
  return static_cast<std::uint32_t>((invocations + local_size - 1) / local_size);
}

// The device buffers of a job and, where the device memory is not host-visible, the staging
// buffers and copies that move data in and out. Host code only sees host_pointer().
class JobBuffers {
 public:
  JobBuffers(const Context& context, const PlanLimits& limits)
      : set_(context, limits.max_allocation),
        direct_(context.info().host_visible && !context.force_staging()) {}

  std::size_t add(VkDeviceSize bytes, bool upload, bool download) {
    const std::size_t device = set_.add(bytes, kStorage, MemoryKind::Device);
    if (!direct_ && (upload || download)) {
      const std::size_t staging = set_.add(bytes, kStaging, MemoryKind::Staging);
      staging_[device] = staging;
      if (upload) recording.uploads.push_back({staging, device, bytes});
      if (download) recording.downloads.push_back({device, staging, bytes});
    }
    return device;
  }
  void allocate() { set_.allocate(); }
  void* host_pointer(std::size_t device) const {
    auto it = staging_.find(device);
    return set_.mapped(it == staging_.end() ? device : it->second);
  }
  const BufferSet& set() const { return set_; }

  Recording recording;

 private:
  BufferSet set_;
  bool direct_;
  std::map<std::size_t, std::size_t> staging_;
};

void store(void* target, const std::vector<double>& values, std::size_t scalar_bytes) {
  if (scalar_bytes == 8) {
    std::memcpy(target, values.data(), values.size() * 8);
    return;
  }
  auto* out = static_cast<float*>(target);
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = static_cast<float>(values[i]);
}

std::vector<double> load(const void* source, std::size_t count, std::size_t scalar_bytes) {
  std::vector<double> values(count);
  if (scalar_bytes == 8) {
    std::memcpy(values.data(), source, count * 8);
  } else {
    const auto* in = static_cast<const float*>(source);
    for (std::size_t i = 0; i < count; ++i) values[i] = in[i];
  }
  return values;
}

void store_u32(void* target, const std::vector<std::uint32_t>& values) {
  std::memcpy(target, values.data(), values.size() * 4);
}

std::string variant(const std::string& kernel, Precision precision) {
  return kernel + (precision == Precision::F64 ? "_f64" : "_f32");
}

}  // namespace

VulkanBackend::VulkanBackend(const RefinerOptions& options) : context_(options) {
  std::filesystem::path dir;
  if (options.pipeline_cache_dir.empty())
    dir = default_cache_dir();
  else if (options.pipeline_cache_dir != "-")
    dir = options.pipeline_cache_dir;
  cache_ = std::make_unique<PipelineCacheFile>(context_.physical(), context_.device(), dir);
}

PlanLimits VulkanBackend::limits() const { return PlanLimits::from_device(context_.info()); }

const Kernel& VulkanBackend::kernel(const std::string& name, std::uint32_t bindings,
                                    std::uint32_t push_bytes) {
  auto it = kernels_.find(name);
  if (it == kernels_.end())
    it = kernels_
             .emplace(name, Kernel::create(context_.device(), cache_->get(), name, bindings,
                                           push_bytes, limits().local_size))
             .first;
  return it->second;
}

CurveResult VulkanBackend::run(const MaskPlan& plan, const MaskScheme& scheme,
                               const CurveBatch& input, bool all_levels, Precision precision) {
  const PlanLimits lim = limits();
  const Kernel& k = kernel(variant("mask_level", precision), 7, sizeof(gpu::MaskLevelParams));
  const std::size_t S = plan.scalar_bytes;
  const auto dim = static_cast<std::uint64_t>(plan.dim);
  const int last = static_cast<int>(plan.levels.size()) - 1;

  JobBuffers job(context_, lim);
  std::vector<std::size_t> points, offsets;
  for (int l = 0; l <= last; ++l) {
    const bool wanted = l == last || all_levels;
    points.push_back(job.add(plan.levels[l].points * dim * S, l == 0, wanted));
    offsets.push_back(job.add(plan.levels[l].offsets.size() * 4, true, false));
  }
  const std::size_t flags = job.add(plan.closed.size() * 4, true, false);
  const std::size_t mask = job.add(scheme.coefficients.size() * S, true, false);
  job.allocate();

  store(job.host_pointer(points[0]), input.coords, S);
  for (int l = 0; l <= last; ++l) store_u32(job.host_pointer(offsets[l]), plan.levels[l].offsets);
  store_u32(job.host_pointer(flags), plan.closed);
  store(job.host_pointer(mask), scheme.coefficients, S);

  const BufferSet& set = job.set();
  const std::uint64_t align = lim.binding_alignment;
  std::uint32_t unused = 0;
  for (int l = 1; l <= last; ++l) {
    std::vector<Dispatch> level;
    for (const MaskChunk& c : plan.levels[l].chunks) {
      gpu::MaskLevelParams p{};
      Dispatch d;
      d.bindings = {
          bind_elements(set, points[l - 1], c.in_first * dim, c.in_count * dim, S, align, &p.in_base),
          bind_elements(set, points[l - 1], c.tail_first * dim, c.tail_count * dim, S, align,
                        &p.tail_base),
          bind_elements(set, points[l], c.out_first * dim, c.out_count * dim, S, align, &p.out_base),
          bind_elements(set, offsets[l - 1], c.item_first, c.item_count + 1, 4, align,
                        &p.in_offsets_base),
          bind_elements(set, offsets[l], c.item_first, c.item_count + 1, 4, align,
                        &p.out_offsets_base),
          bind_elements(set, flags, c.item_first, c.item_count, 4, align, &p.flags_base),
          bind_elements(set, mask, 0, scheme.coefficients.size(), S, align, &unused),
      };
      p.item_first = c.item_first;
      p.item_count = c.item_count;
      p.out_first = static_cast<std::uint32_t>(c.out_first);
      p.out_count = static_cast<std::uint32_t>(c.out_count);
      p.in_first = static_cast<std::uint32_t>(c.in_first);
      p.in_count = static_cast<std::uint32_t>(c.in_count);
      p.dim = static_cast<std::uint32_t>(plan.dim);
      p.support = static_cast<std::uint32_t>(plan.support);
      d.push = as_push(p);
      d.groups = groups_for(c.out_count, k.local_size());
      level.push_back(std::move(d));
    }
    job.recording.levels.push_back(std::move(level));
  }
  last_timing_ = execute(context_, k, set, job.recording);

  CurveResult result;
  for (int l = all_levels ? 0 : last; l <= last; ++l) {
    CurveBatch batch;
    batch.dim = plan.dim;
    batch.closed = input.closed;
    batch.offsets.assign(plan.levels[l].offsets.begin(), plan.levels[l].offsets.end());
    batch.coords = load(job.host_pointer(points[l]), plan.levels[l].points * dim, S);
    result.levels.push_back(std::move(batch));
  }
  return result;
}

PieceResult VulkanBackend::run(const IfsPlan& plan, const IfsScheme& scheme,
                               const PieceBatch& input, bool all_levels, Precision precision) {
  const PlanLimits lim = limits();
  const Kernel& k = kernel(variant("ifs_level", precision), 4, sizeof(gpu::IfsLevelParams));
  const std::size_t S = plan.scalar_bytes;
  const auto dim = static_cast<std::uint64_t>(plan.dim);
  const auto r = static_cast<std::uint64_t>(plan.tuple_size);
  const auto m = static_cast<std::uint64_t>(plan.map_count);
  const int last = static_cast<int>(plan.levels.size()) - 1;

  JobBuffers job(context_, lim);
  std::vector<std::size_t> points;
  for (int l = 0; l <= last; ++l)
    points.push_back(job.add(plan.levels[l].pieces * r * dim * S, l == 0, l == last || all_levels));
  const std::size_t rows = job.add(scheme.rows.size() * S, true, false);
  const std::size_t slots = job.add(plan.slots.size() * 4, true, false);
  job.allocate();
  store(job.host_pointer(points[0]), input.coords, S);
  store(job.host_pointer(rows), scheme.rows, S);
  store_u32(job.host_pointer(slots), plan.slots);

  const BufferSet& set = job.set();
  const std::uint64_t align = lim.binding_alignment;
  std::uint32_t unused = 0;
  for (int l = 1; l <= last; ++l) {
    std::vector<Dispatch> level;
    for (const IfsChunk& c : plan.levels[l].chunks) {
      gpu::IfsLevelParams p{};
      Dispatch d;
      d.bindings = {
          bind_elements(set, points[l - 1], c.parent_first * r * dim, c.parent_count * r * dim, S,
                        align, &p.in_base),
          bind_elements(set, points[l], c.parent_first * m * r * dim, c.parent_count * m * r * dim,
                        S, align, &p.out_base),
          bind_elements(set, rows, 0, scheme.rows.size(), S, align, &unused),
          bind_elements(set, slots, 0, plan.slots.size(), 4, align, &unused),
      };
      p.parent_first = static_cast<std::uint32_t>(c.parent_first);
      p.parent_count = static_cast<std::uint32_t>(c.parent_count);
      p.dim = static_cast<std::uint32_t>(plan.dim);
      p.tuple_size = static_cast<std::uint32_t>(plan.tuple_size);
      p.map_count = static_cast<std::uint32_t>(plan.map_count);
      p.row_count = static_cast<std::uint32_t>(plan.row_count);
      d.push = as_push(p);
      d.groups = groups_for(c.parent_count * static_cast<std::uint64_t>(plan.row_count),
                            k.local_size());
      level.push_back(std::move(d));
    }
    job.recording.levels.push_back(std::move(level));
  }
  last_timing_ = execute(context_, k, set, job.recording);

  PieceResult result;
  for (int l = all_levels ? 0 : last; l <= last; ++l) {
    PieceBatch batch;
    batch.dim = plan.dim;
    batch.tuple_size = plan.tuple_size;
    batch.coords = load(job.host_pointer(points[l]), plan.levels[l].pieces * r * dim, S);
    result.levels.push_back(std::move(batch));
  }
  return result;
}

}  // namespace subdiv::vk
