#include "vulkan/backend.hpp"

#include <cstddef>
#include <cstring>

#include "kernel_params.h"

namespace subdiv::vk {

// The parameter structs are shared with GLSL (shaders/kernel_params.h): pin their layout.
static_assert(sizeof(gpu::MaskLevelParams) == 13 * 4 && alignof(gpu::MaskLevelParams) == 4);
static_assert(offsetof(gpu::MaskLevelParams, in_base) == 5 * 4);
static_assert(offsetof(gpu::MaskLevelParams, mask_at) == 12 * 4);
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

// The table of one mask level (see MaskLevelParams): (start, count) of every curve in the input
// and output levels, the block offsets, the closed flags, the chunks' group curves, the mask.
struct MaskTable {
  std::vector<std::uint32_t> entries;
  std::uint32_t in_curves_at = 0, out_curves_at = 0, blocks_at = 0, flags_at = 0, groups_at = 0,
                mask_at = 0;
};

MaskTable mask_table(const MaskLevelPlan& in, const MaskLevelPlan& out,
                     const std::vector<std::uint32_t>& closed, const MaskScheme& scheme,
                     std::size_t scalar_bytes) {
  MaskTable t;
  auto& e = t.entries;
  auto here = [&] { return static_cast<std::uint32_t>(e.size()); };
  t.in_curves_at = here();
  for (std::size_t c = 0; c < closed.size(); ++c) e.insert(e.end(), {in.starts[c], in.count(c)});
  t.out_curves_at = here();
  for (std::size_t c = 0; c < closed.size(); ++c) e.insert(e.end(), {out.starts[c], out.count(c)});
  t.blocks_at = here();
  e.insert(e.end(), out.blocks.begin(), out.blocks.end());
  t.flags_at = here();
  e.insert(e.end(), closed.begin(), closed.end());
  t.groups_at = here();
  e.insert(e.end(), out.group_curves.begin(), out.group_curves.end());
  t.mask_at = here();
  for (double s : scheme.coefficients) {
    std::uint32_t bits[2];
    if (scalar_bytes == 8) {
      std::memcpy(bits, &s, 8);
      e.insert(e.end(), {bits[0], bits[1]});
    } else {
      const auto f = static_cast<float>(s);
      std::memcpy(bits, &f, 4);
      e.push_back(bits[0]);
    }
  }
  return t;
}

// The fast path's specialization: dimension, mask length, window, and the mask itself.
Specialization mask_specialization(const MaskPlan& plan, const MaskScheme& scheme) {
  Specialization spec;
  spec.set(1, plan.dim).set(2, plan.support).set(3, plan.window.pre).set(4, plan.window.load);
  spec.set(5, static_cast<std::uint32_t>(plan.window.fast));  // a bool constant is 32 bits
  for (int i = 0; i < std::min(plan.support, SUBDIV_MASK_MAX_FAST_SUPPORT); ++i) {
    const double s = scheme.coefficients[static_cast<std::size_t>(i)];
    if (plan.scalar_bytes == 8)
      spec.set(10 + static_cast<std::uint32_t>(i), s);
    else
      spec.set(10 + static_cast<std::uint32_t>(i), static_cast<float>(s));
  }
  return spec;
}

// Copies each curve between the logical layout (offsets) and the device layout (starts).
void store_curves(void* target, const CurveBatch& input, const MaskLevelPlan& level,
                  std::size_t scalar_bytes) {
  const auto dim = static_cast<std::size_t>(input.dim);
  for (std::size_t c = 0; c < input.curve_count(); ++c) {
    const std::vector<double> coords(input.coords.begin() + input.offsets[c] * dim,
                                     input.coords.begin() + input.offsets[c + 1] * dim);
    store(static_cast<std::byte*>(target) + level.starts[c] * dim * scalar_bytes, coords,
          scalar_bytes);
  }
}

std::unique_ptr<DeviceJob> VulkanBackend::prepare(std::shared_ptr<const MaskPlan> shared_plan,
                                                  const MaskScheme& scheme,
                                                  const CurveBatch& input, bool all_levels) {
  const MaskPlan& plan = *shared_plan;
  const PlanLimits lim = limits();
  const Kernel& k = kernel(variant("mask_level", plan.scalar_bytes), 4,
                           sizeof(gpu::MaskLevelParams), mask_specialization(plan, scheme));
  const std::size_t S = plan.scalar_bytes;
  const auto dim = static_cast<std::uint64_t>(plan.dim);
  const int last = static_cast<int>(plan.levels.size()) - 1;

  std::unique_ptr<DeviceJob> job(new DeviceJob(context_, lim));
  StagedBuffers& buffers = job->buffers_;
  std::vector<std::size_t> points, tables;
  std::vector<MaskTable> table_data(plan.levels.size());
  for (int l = 0; l <= last; ++l) {
    const bool returned = l == last || all_levels;
    points.push_back(buffers.add(plan.levels[l].device_points * dim * S, l == 0, returned));
    if (l > 0) {
      table_data[l] = mask_table(plan.levels[l - 1], plan.levels[l], plan.closed, scheme, S);
      tables.push_back(buffers.add(table_data[l].entries.size() * 4, true, false));
    } else {
      tables.push_back(0);
    }
    if (returned) job->outputs_.push_back({points.back(), &plan.levels[l]});
  }
  buffers.allocate();

  store_curves(buffers.host_pointer(points[0]), input, plan.levels[0], S);
  for (int l = 1; l <= last; ++l) store_u32(buffers.host_pointer(tables[l]), table_data[l].entries);

  const BufferSet& set = buffers.set();
  const std::uint64_t align = lim.binding_alignment;
  std::uint32_t table_base = 0;
  Recording recording{buffers.uploads(), {}, buffers.downloads()};
  for (int l = 1; l <= last; ++l) {
    const MaskTable& t = table_data[l];
    std::vector<Dispatch> level;
    for (const MaskChunk& c : plan.levels[l].chunks) {
      gpu::MaskLevelParams p{};
      Dispatch d;
      d.bindings = {
          bind_elements(set, points[l - 1], c.in_first * dim, c.in_count * dim, S, align, &p.in_base),
          bind_elements(set, points[l - 1], c.tail_first * dim, c.tail_count * dim, S, align,
                        &p.tail_base),
          bind_elements(set, points[l], c.out_first * dim, c.out_count * dim, S, align, &p.out_base),
          bind_elements(set, tables[l], 0, t.entries.size(), 4, align, &table_base),
      };
      p.block_first = c.block_first;
      p.block_count = c.block_count;
      p.groups_at = t.groups_at + c.groups_at;
      p.in_first = static_cast<std::uint32_t>(c.in_first);
      p.in_count = static_cast<std::uint32_t>(c.in_count);
      p.in_curves_at = t.in_curves_at;
      p.out_curves_at = t.out_curves_at;
      p.blocks_at = t.blocks_at;
      p.flags_at = t.flags_at;
      p.mask_at = t.mask_at;
      d.push = as_push(p);
      d.groups = groups_for(c.block_count, k.local_size());
      level.push_back(std::move(d));
    }
    recording.levels.push_back(std::move(level));
  }
  job->recorded_ = std::make_unique<RecordedJob>(context_, k, set, recording);
  job->scalar_bytes_ = S;
  job->dim_ = plan.dim;
  job->closed_ = input.closed;
  job->mask_plan_ = std::move(shared_plan);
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
    if (returned) job->outputs_.push_back({points.back(), nullptr, plan.levels[l].pieces * r * dim});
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
  const auto dim = static_cast<std::size_t>(dim_);
  for (const Output& o : outputs_) {
    CurveBatch batch;
    batch.dim = dim_;
    batch.closed = closed_;
    batch.offsets.assign(o.curves->offsets.begin(), o.curves->offsets.end());
    batch.coords.resize(o.curves->points * dim);
    const auto* device = static_cast<const std::byte*>(buffers_.host_pointer(o.buffer));
    for (std::size_t c = 0; c < closed_.size(); ++c) {
      const std::vector<double> curve =
          load(device + o.curves->starts[c] * dim * scalar_bytes_, o.curves->count(c) * dim,
               scalar_bytes_);
      std::copy(curve.begin(), curve.end(), batch.coords.begin() + batch.offsets[c] * dim);
    }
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
