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

template <typename T>
std::vector<std::byte> as_push(const T& params) {
  std::vector<std::byte> bytes(sizeof(T));
  std::memcpy(bytes.data(), &params, sizeof(T));
  return bytes;
}

std::uint32_t groups_for(std::uint64_t invocations, std::uint32_t local_size) {
  return static_cast<std::uint32_t>((invocations + local_size - 1) / local_size);
}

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

std::string variant(const std::string& kernel, std::size_t scalar_bytes) {
  return kernel + (scalar_bytes == 8 ? "_f64" : "_f32");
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

std::unique_ptr<DeviceJob> VulkanBackend::prepare(const MaskPlan& plan, const MaskScheme& scheme,
                                                  const CurveBatch& input, bool all_levels) {
  const PlanLimits lim = limits();
  const Kernel& k = kernel(variant("mask_level", plan.scalar_bytes), 7, sizeof(gpu::MaskLevelParams));
  const std::size_t S = plan.scalar_bytes;
  const auto dim = static_cast<std::uint64_t>(plan.dim);
  const int last = static_cast<int>(plan.levels.size()) - 1;

  std::unique_ptr<DeviceJob> job(new DeviceJob(context_, lim));
  StagedBuffers& buffers = job->buffers_;
  std::vector<std::size_t> points, offsets;
  for (int l = 0; l <= last; ++l) {
    const bool returned = l == last || all_levels;
    points.push_back(buffers.add(plan.levels[l].points * dim * S, l == 0, returned));
    offsets.push_back(buffers.add(plan.levels[l].offsets.size() * 4, true, false));
    if (returned)
      job->outputs_.push_back({points.back(), plan.levels[l].points * dim,
                               {plan.levels[l].offsets.begin(), plan.levels[l].offsets.end()}});
  }
  const std::size_t flags = buffers.add(plan.closed.size() * 4, true, false);
  const std::size_t mask = buffers.add(scheme.coefficients.size() * S, true, false);
  buffers.allocate();

  store(buffers.host_pointer(points[0]), input.coords, S);
  for (int l = 0; l <= last; ++l) store_u32(buffers.host_pointer(offsets[l]), plan.levels[l].offsets);
  store_u32(buffers.host_pointer(flags), plan.closed);
  store(buffers.host_pointer(mask), scheme.coefficients, S);

  const BufferSet& set = buffers.set();
  const std::uint64_t align = lim.binding_alignment;
  std::uint32_t unused = 0;
  Recording recording{buffers.uploads(), {}, buffers.downloads()};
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
    recording.levels.push_back(std::move(level));
  }
  job->recorded_ = std::make_unique<RecordedJob>(context_, k, set, recording);
  job->scalar_bytes_ = S;
  job->dim_ = plan.dim;
  job->closed_ = input.closed;
  return job;
}

std::unique_ptr<DeviceJob> VulkanBackend::prepare(const IfsPlan& plan, const IfsScheme& scheme,
                                                  const PieceBatch& input, bool all_levels) {
  const PlanLimits lim = limits();
  const Kernel& k = kernel(variant("ifs_level", plan.scalar_bytes), 4, sizeof(gpu::IfsLevelParams));
  const std::size_t S = plan.scalar_bytes;
  const auto dim = static_cast<std::uint64_t>(plan.dim);
  const auto r = static_cast<std::uint64_t>(plan.tuple_size);
  const auto m = static_cast<std::uint64_t>(plan.map_count);
  const int last = static_cast<int>(plan.levels.size()) - 1;

  std::unique_ptr<DeviceJob> job(new DeviceJob(context_, lim));
  StagedBuffers& buffers = job->buffers_;
  std::vector<std::size_t> points;
  for (int l = 0; l <= last; ++l) {
    const bool returned = l == last || all_levels;
    points.push_back(buffers.add(plan.levels[l].pieces * r * dim * S, l == 0, returned));
    if (returned) job->outputs_.push_back({points.back(), plan.levels[l].pieces * r * dim, {}});
  }
  const std::size_t rows = buffers.add(scheme.rows.size() * S, true, false);
  const std::size_t slots = buffers.add(plan.slots.size() * 4, true, false);
  buffers.allocate();
  store(buffers.host_pointer(points[0]), input.coords, S);
  store(buffers.host_pointer(rows), scheme.rows, S);
  store_u32(buffers.host_pointer(slots), plan.slots);

  const BufferSet& set = buffers.set();
  const std::uint64_t align = lim.binding_alignment;
  std::uint32_t unused = 0;
  Recording recording{buffers.uploads(), {}, buffers.downloads()};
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
    recording.levels.push_back(std::move(level));
  }
  job->recorded_ = std::make_unique<RecordedJob>(context_, k, set, recording);
  job->scalar_bytes_ = S;
  job->dim_ = plan.dim;
  job->tuple_size_ = plan.tuple_size;
  return job;
}

CurveResult DeviceJob::curves() const {
  CurveResult result;
  for (const Output& o : outputs_) {
    CurveBatch batch;
    batch.dim = dim_;
    batch.closed = closed_;
    batch.offsets = o.offsets;
    batch.coords = load(buffers_.host_pointer(o.buffer), o.scalars, scalar_bytes_);
    result.levels.push_back(std::move(batch));
  }
  return result;
}

PieceResult DeviceJob::pieces() const {
  PieceResult result;
  for (const Output& o : outputs_) {
    PieceBatch batch;
    batch.dim = dim_;
    batch.tuple_size = tuple_size_;
    batch.coords = load(buffers_.host_pointer(o.buffer), o.scalars, scalar_bytes_);
    result.levels.push_back(std::move(batch));
  }
  return result;
}

}  // namespace subdiv::vk
