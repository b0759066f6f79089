#include "vulkan/backend.hpp"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <map>

#include "kernel_params.h"
#include "spec_constants.h"
#include "vulkan/policy.hpp"
#include "subdiv/error.hpp"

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

void store_u32(void* target, const std::vector<std::uint32_t>& values) {
  std::memcpy(target, values.data(), values.size() * 4);
}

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
  policy_ = device_policy(context_.info(), settings, wisdom_ ? &*wisdom_ : nullptr);
  apply(settings);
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

void VulkanBackend::apply(const Settings& settings) {
  const KernelPolicy set_up = policy_;
  settings_ = settings;
  policy_ = device_policy(context_.info(), settings, wisdom_ ? &*wisdom_ : nullptr);
  policy_.words64 = set_up.words64;
  policy_.texel_input = set_up.texel_input;
  limits_ = PlanLimits::from_device(context_.info(), policy_.texel_input).lowered(settings);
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

// The bits of a step's mask, as the kernel reads them for masks too long to unroll.
std::vector<std::uint32_t> mask_bits(const MaskPlan& plan, const MaskStep& step) {
  std::vector<std::uint32_t> e;
  for (double s : step.mask) {
    std::uint32_t bits[2];
    if (plan.scalar_bytes == 8) {
      std::memcpy(bits, &s, 8);
      e.insert(e.end(), {bits[0], bits[1]});
    } else {
      const auto f = static_cast<float>(s);
      std::memcpy(bits, &f, 4);
      e.push_back(bits[0]);
    }
  }
  return e;
}

// Per block of a level, in block order, its window's first input position and its first
// output position, as uint pairs into `target` (a batch's dispatches read them; see
// MaskLevelParams).
void store_block_starts(void* target, const MaskPlan& plan, int level) {
  const MaskLevelPlan& lp = plan.levels[static_cast<std::size_t>(level)];
  auto* out = static_cast<std::uint32_t*>(target);
  for (std::size_t c = 0; c + 1 < lp.blocks.size(); ++c) {
    const MaskBlockGeometry g = mask_block_geometry(plan, level, c);
    for (std::uint32_t q = 0; q < lp.blocks[c + 1] - lp.blocks[c]; ++q) {
      *out++ = static_cast<std::uint32_t>(g.window(q));
      *out++ = static_cast<std::uint32_t>(g.output(q));
    }
  }
}

// The kernel's specialization for one step: dimension, mask length, window, whether unrolled,
// batch or single curve, arity, block, mask.
Specialization mask_specialization(const MaskPlan& plan, const MaskStep& step, bool batch) {
  Specialization spec;
  spec.set(SUBDIV_SC_MASK_DIM, plan.dim).set(SUBDIV_SC_MASK_SUPPORT, step.support());
  spec.set(SUBDIV_SC_MASK_PRE, step.pre).set(SUBDIV_SC_MASK_LOAD, step.load);
  // bool constants (FAST, BATCH) are 32 bits
  spec.set(SUBDIV_SC_MASK_FAST, static_cast<std::uint32_t>(plan.unrolled));
  spec.set(SUBDIV_SC_MASK_BATCH, static_cast<std::uint32_t>(batch));
  spec.set(SUBDIV_SC_MASK_ARITY, step.arity).set(SUBDIV_SC_MASK_BLOCK, step.block);
  for (int i = 0; i < std::min(step.support(), SUBDIV_MASK_MAX_FAST_SUPPORT); ++i) {
    const double s = step.mask[static_cast<std::size_t>(i)];
    if (plan.scalar_bytes == 8)
      spec.set(SUBDIV_SC_MASK_TAP_BASE + static_cast<std::uint32_t>(i), s);
    else
      spec.set(SUBDIV_SC_MASK_TAP_BASE + static_cast<std::uint32_t>(i), static_cast<float>(s));
  }
  return spec;
}

// Level 0 in the device layout: every curve at its start, a closed curve with its ghosts, its
// wrapped points (a_{n mod N} for n from -P to N + Q - 1). Nothing else is written: what the
// windows read past a slot only feeds outputs outside the result (MaskWindow).
template <typename T>
void store_slots(T* device, const CurveBatch& input, const MaskPlan& plan) {
  const auto dim = static_cast<std::size_t>(input.dim);
  const MaskWindow& w = plan.window;
  const MaskLevelPlan& level = plan.levels[0];
  for (std::size_t c = 0; c < input.curve_count(); ++c) {
    const auto n = static_cast<std::int64_t>(input.curve_size(c));
    const bool closed = input.closed[c] != 0;
    const std::int64_t before = input_room_before(w, closed);
    const std::int64_t after = input_room_after(w, closed);
    const double* curve = input.coords.data() + input.offsets[c] * dim;
    T* slot = device + level.starts[c] * dim;
    for (std::int64_t i = -before; i < n + after; ++i) {
      const std::int64_t src = ((i % n) + n) % n;  // the wrapped point, for closed ghosts
      for (std::size_t d = 0; d < dim; ++d)
        slot[i * static_cast<std::int64_t>(dim) + static_cast<std::int64_t>(d)] =
            static_cast<T>(curve[static_cast<std::size_t>(src) * dim + d]);
    }
  }
}

void store_input(void* target, const CurveBatch& input, const MaskPlan& plan) {
  if (plan.scalar_bytes == 8)
    store_slots(static_cast<double*>(target), input, plan);
  else
    store_slots(static_cast<float*>(target), input, plan);
}

std::uint64_t DeviceJob::device_bytes() const {
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < buffers_.set().count(); ++i) total += buffers_.set().size(i);
  return total;
}

std::unique_ptr<DeviceJob> VulkanBackend::prepare(std::shared_ptr<const MaskPlan> shared_plan,
                                                  const CurveBatch& input, bool all_levels) {
  const MaskPlan& plan = *shared_plan;
  const PlanLimits lim = limits();
  // Per step (one level, a fused pair), two pipelines: one reads each block's positions from
  // the level's block starts (a batch), one steps from its first block's, given in push
  // constants (a run of blocks of one curve). Each is created (compiled) only if some dispatch
  // uses it.
  const std::string name = kernel_name(plan);
  std::vector<std::array<const Kernel*, 2>> pipelines(plan.steps.size(), {nullptr, nullptr});
  auto pipeline = [&](int step, bool batch) -> const Kernel& {
    const Kernel*& k = pipelines[static_cast<std::size_t>(step)][batch];
    if (!k)
      k = &kernel(name, 4, sizeof(gpu::MaskLevelParams),
                  mask_specialization(plan, plan.steps[static_cast<std::size_t>(step)], batch));
    return *k;
  };
  const std::uint32_t local = lim.local_size;
  const std::size_t S = plan.scalar_bytes;
  const auto dim = static_cast<std::uint64_t>(plan.dim);
  const int last = static_cast<int>(plan.levels.size()) - 1;

  // The pipelines first: compiling takes memory (much of it on lavapipe) that is better
  // returned before the job's buffers exist than held beside them.
  for (int l = 1; l <= last; ++l)
    for (const MaskChunk& c : plan.levels[l].chunks)
      pipeline(plan.levels[l].step, c.last_curve != c.first_curve);

  std::unique_ptr<DeviceJob> job(new DeviceJob(context_, lim, reuse_ ? &pool_ : nullptr));
  StagedBuffers& buffers = job->buffers_;
  // Per level its buffers; none for a level never stored (the first of a fused pair).
  std::vector<std::size_t> points(plan.levels.size(), SIZE_MAX);
  std::vector<std::size_t> masks(plan.levels.size(), SIZE_MAX);
  std::vector<std::size_t> starts(plan.levels.size(), SIZE_MAX);
  std::vector<std::vector<std::uint32_t>> mask_data(plan.levels.size());
  for (int l = 0; l <= last; ++l) {
    const MaskLevelPlan& lp = plan.levels[l];
    if (!lp.stored) continue;
    const bool returned = l == last || all_levels;
    points[l] = buffers.add(lp.device_points * dim * S, l == 0, returned);
    if (l > 0) {
      mask_data[l] = mask_bits(plan, plan.steps[static_cast<std::size_t>(lp.step)]);
      masks[l] = buffers.add(mask_data[l].size() * 4, true, false);
      starts[l] = buffers.add(std::uint64_t{lp.blocks.back()} * 8, true, false);
    }
    if (returned) job->outputs_.push_back({points[l], &lp});
  }
  buffers.allocate();

  store_input(buffers.host_pointer(points[0]), input, plan);
  for (int l = 1; l <= last; ++l) {
    if (!plan.levels[l].stored) continue;
    store_u32(buffers.host_pointer(masks[l]), mask_data[l]);
    store_block_starts(buffers.host_pointer(starts[l]), plan, l);
  }

  const BufferSet& set = buffers.set();
  const std::uint64_t align = lim.binding_alignment;
  std::uint32_t mask_base = 0;  // always 0: the mask's binding starts at its buffer's start
  Recording recording{buffers.uploads(), {}, buffers.downloads()};
  for (int l = 1; l <= last; ++l) {
    const MaskLevelPlan& lp = plan.levels[l];
    if (!lp.stored) continue;  // made with a later level, by a fused step's dispatch
    std::vector<Dispatch> level;
    for (const MaskChunk& c : lp.chunks) {
      gpu::MaskLevelParams p{};
      Dispatch d;
      d.bindings = {
          bind_elements(set, points[lp.from], c.in_first * dim, c.in_count * dim, S, align,
                        &p.in_base),
          bind_elements(set, points[l], c.out_first * dim, c.out_count * dim, S, align,
                        &p.out_base),
          bind_elements(set, masks[l], 0, mask_data[l].size(), 4, align, &mask_base),
          bind_elements(set, starts[l], c.block_first, c.block_count, 8, align, &p.starts_base),
      };
      p.block_first = c.block_first;
      p.block_count = c.block_count;
      // A dispatch within one curve takes its first block's positions from push constants and
      // reads no block starts.
      const bool batch = c.last_curve != c.first_curve;
      d.kernel = &pipeline(lp.step, batch);
      if (!batch) {
        const MaskBlockGeometry g = mask_block_geometry(plan, l, c.first_curve);
        const std::uint32_t q = c.block_first - lp.blocks[c.first_curve];
        p.first_window = static_cast<std::uint32_t>(g.window(q));
        p.first_output = static_cast<std::uint32_t>(g.output(q));
      }
      d.push = as_push(p);
      d.groups = groups_for(c.block_count, local);
      level.push_back(std::move(d));
    }
    recording.levels.push_back(std::move(level));
  }
  // The job's default pipeline only matters when it records no dispatch (levels = 0): any one
  // already created (a job of fused pairs alone never creates the one-level step's), else one.
  const Kernel* any = nullptr;
  for (const auto& step : pipelines)
    for (const Kernel* k : step)
      if (k && !any) any = k;
  if (!any) any = &pipeline(0, true);
  job->recorded_ = std::make_unique<RecordedJob>(context_, *any, set, recording);
  job->scalar_bytes_ = S;
  job->dim_ = plan.dim;
  job->closed_ = input.closed;
  job->mask_plan_ = std::move(shared_plan);
  return job;
}

// The unrolled IFS kernel's specialization: sizes, the stacked matrix and every child slot's row.
// With `rows_out` (an indexed mesh's last level), each parent stores its rows once, in order.
// `scheme` is the plan's scheme or its two-level scheme (a fused pair of levels). `direct`:
// where every slot takes its own row, store the rows as they are computed (DIRECT, id 7); it
// gained on llvmpipe in 64-bit words and lost in vec4s of floats (BENCHMARKS.md, entry 29).
// `whole_lines`: every group's output starts on a 64-byte line (a last level), so that all
// but an odd group's last vec4 are stored in pairs (WHOLE_LINES, id 8).
Specialization ifs_specialization(const IfsPlan& plan, const IfsScheme& scheme, bool rows_out,
                                  bool direct, bool whole_lines) {
  const int maps = scheme.map_count(), rows = scheme.row_count();
  Specialization spec;
  spec.set(SUBDIV_SC_IFS_DIM, plan.dim).set(SUBDIV_SC_IFS_TUPLE, plan.tuple_size);
  spec.set(SUBDIV_SC_IFS_MAPS, maps).set(SUBDIV_SC_IFS_ROWS, rows);
  spec.set(SUBDIV_SC_IFS_GROUP, plan.group);
  spec.set(SUBDIV_SC_IFS_OUTS, rows_out ? rows : maps * plan.tuple_size);
  spec.set(SUBDIV_SC_IFS_WHOLE_LINES, static_cast<std::uint32_t>(whole_lines));
  for (std::size_t i = 0; i < scheme.rows.size(); ++i) {
    const auto id = static_cast<std::uint32_t>(SUBDIV_SC_IFS_WEIGHT_BASE + i);
    if (plan.scalar_bytes == 8)
      spec.set(id, scheme.rows[i]);
    else
      spec.set(id, static_cast<float>(scheme.rows[i]));
  }
  if (rows_out) {
    for (int q = 0; q < rows; ++q)
      spec.set(static_cast<std::uint32_t>(SUBDIV_SC_IFS_SLOT_BASE + q), q);
    spec.set(SUBDIV_SC_IFS_DIRECT, static_cast<std::uint32_t>(direct));
    return spec;
  }
  bool own_rows = true;  // the matrix form
  for (int j = 0; j < maps; ++j)
    for (int v = 0; v < plan.tuple_size; ++v)
      own_rows = own_rows && scheme.maps[j][v] == j * plan.tuple_size + v;
  spec.set(SUBDIV_SC_IFS_DIRECT, static_cast<std::uint32_t>(direct && own_rows));
  for (int j = 0; j < maps; ++j)
    for (int v = 0; v < plan.tuple_size; ++v)
      spec.set(static_cast<std::uint32_t>(SUBDIV_SC_IFS_SLOT_BASE + j * plan.tuple_size + v),
               scheme.maps[j][v]);
  return spec;
}

std::unique_ptr<DeviceJob> VulkanBackend::prepare(const IfsPlan& plan, const IfsScheme& scheme,
                                                  const PieceBatch& input, bool all_levels) {
  const PlanLimits lim = limits();
  const bool unrolled = plan.group > 0;
  const std::string name = kernel_name(plan);
  const std::uint32_t bindings = unrolled ? 2 : 4;
  const std::uint32_t push =
      unrolled ? sizeof(gpu::IfsUnrolledParams) : sizeof(gpu::IfsLevelParams);
  const bool direct = words64() && plan.scalar_bytes == 4;
  // The kernel's pipelines, each created (compiled) only if a dispatch uses it: a level made
  // from the one before (the scheme) or by a fused pair (its two-level scheme, the same
  // kernel), an indexed mesh's last level (each parent's rows stored once), and a large last
  // level whose groups of an odd number of vec4s, in 64-bit words, start on lines, so that it
  // stores all but one of each group's vec4s in pairs (the levels before it store none so;
  // Sierpinski 1.2x faster, BENCHMARKS.md, entry 40). Only from kOwnPipelineFrom points:
  // the pipeline of its own costs a compile, 0.2 s on lavapipe.
  std::map<std::array<bool, 3>, const Kernel*> pipelines;
  auto pipeline = [&](bool pair, bool rows_out, bool whole_lines) -> const Kernel& {
    const Kernel*& k = pipelines[{pair, rows_out, whole_lines}];
    if (!k)
      k = unrolled ? &kernel(name, bindings, push,
                             ifs_specialization(plan, pair ? *plan.two_levels : scheme, rows_out,
                                                direct, whole_lines))
                   : &kernel(name, bindings, push);
    return *k;
  };
  const int last = static_cast<int>(plan.levels.size()) - 1;
  auto level_pipeline = [&](int l) -> const Kernel& {
    const IfsLevelPlan& lp = plan.levels[l];
    const bool rows_out = plan.indexed && l == last;
    const bool large = lp.pieces * static_cast<std::uint64_t>(lp.tuple) >= kOwnPipelineFrom;
    const bool whole_lines =
        l == last && (rows_out || (direct && large && lp.group_scalars % 8 != 0));
    return pipeline(l - lp.from == 2, rows_out, whole_lines);
  };
  // The pipelines first: compiling takes memory (much of it on lavapipe) that is better
  // returned before the job's buffers exist than held beside them.
  for (int l = 1; l <= last; ++l)
    if (plan.levels[l].stored) level_pipeline(l);
  const std::size_t S = plan.scalar_bytes;
  const auto dim = static_cast<std::uint64_t>(plan.dim);
  const auto r = static_cast<std::uint64_t>(plan.tuple_size);

  std::unique_ptr<DeviceJob> job(new DeviceJob(context_, lim, reuse_ ? &pool_ : nullptr));
  StagedBuffers& buffers = job->buffers_;
  std::vector<std::size_t> points(plan.levels.size(), SIZE_MAX);  // none for unstored levels
  for (int l = 0; l <= last; ++l) {
    if (!plan.levels[l].stored) continue;
    const bool returned = l == last || all_levels;
    const IfsLevelPlan& lp = plan.levels[l];
    points[l] = buffers.add(lp.device_scalars * S, l == 0, returned);
    if (returned)
      job->outputs_.push_back({points[l], nullptr,
                               lp.pieces * static_cast<std::uint64_t>(lp.tuple) * dim,
                               lp.group_scalars, lp.group_stride});
  }
  const std::size_t rows = unrolled ? 0 : buffers.add(scheme.rows.size() * S, true, false);
  const std::size_t slots = unrolled ? 0 : buffers.add(plan.slots.size() * 4, true, false);
  buffers.allocate();
  std::vector<double> padded = input.coords;  // the level's last group filled up with zeros
  padded.resize(plan.levels[0].device_pieces * r * dim, 0.0);
  store(buffers.host_pointer(points[0]), padded, S);
  if (!unrolled) {
    store(buffers.host_pointer(rows), scheme.rows, S);
    store_u32(buffers.host_pointer(slots), plan.slots);
  }

  const BufferSet& set = buffers.set();
  const std::uint64_t align = lim.binding_alignment;
  std::uint32_t unused = 0;
  Recording recording{buffers.uploads(), {}, buffers.downloads()};
  for (int l = 1; l <= last; ++l) {
    const IfsLevelPlan& lp = plan.levels[l];
    if (!lp.stored) continue;  // made with a later level, by a fused step's dispatch
    std::vector<Dispatch> level;
    const Kernel& kernel = level_pipeline(l);
    const auto group = static_cast<std::uint64_t>(std::max(plan.group, 1));
    for (const IfsChunk& c : lp.chunks) {
      Dispatch d;
      std::uint32_t in_base = 0, out_base = 0;
      d.bindings = {
          bind_elements(set, points[lp.from], c.parent_first * r * dim, c.parent_count * r * dim, S,
                        align, &in_base),
          bind_elements(set, points[l], c.parent_first / group * lp.group_stride,
                        c.parent_count / group * lp.group_stride, S, align, &out_base),
      };
      d.kernel = &kernel;
      if (unrolled) {
        gpu::IfsUnrolledParams p{};
        p.group_first = static_cast<std::uint32_t>(c.parent_first / group);
        p.group_count = static_cast<std::uint32_t>(c.parent_count / group);
        p.in_base = in_base;
        p.out_base = out_base;
        p.out_stride = static_cast<std::uint32_t>(lp.group_stride);
        d.push = as_push(p);
        d.groups = groups_for(p.group_count, kernel.local_size());
      } else {
        d.bindings.push_back(bind_elements(set, rows, 0, scheme.rows.size(), S, align, &unused));
        d.bindings.push_back(bind_elements(set, slots, 0, plan.slots.size(), 4, align, &unused));
        gpu::IfsLevelParams p{};
        p.parent_first = static_cast<std::uint32_t>(c.parent_first);
        p.parent_count = static_cast<std::uint32_t>(c.parent_count);
        p.in_base = in_base;
        p.out_base = out_base;
        p.dim = static_cast<std::uint32_t>(plan.dim);
        p.tuple_size = static_cast<std::uint32_t>(plan.tuple_size);
        p.map_count = static_cast<std::uint32_t>(plan.map_count);
        p.row_count = static_cast<std::uint32_t>(plan.row_count);
        d.push = as_push(p);
        d.groups = groups_for(c.parent_count * static_cast<std::uint64_t>(plan.row_count),
                              kernel.local_size());
      }
      level.push_back(std::move(d));
    }
    recording.levels.push_back(std::move(level));
  }
  // The job's default pipeline only matters when it records no dispatch (levels = 0).
  const Kernel& any =
      pipelines.empty() ? pipeline(false, false, false) : *pipelines.begin()->second;
  job->recorded_ = std::make_unique<RecordedJob>(context_, any, set, recording);
  job->scalar_bytes_ = S;
  job->dim_ = plan.dim;
  job->tuple_size_ = plan.tuple_size;
  if (plan.indexed) {
    // The rows are those of the scheme that makes the last level: the two-level one if fused.
    const IfsScheme& last_scheme = last - plan.levels.back().from == 2 ? *plan.two_levels : scheme;
    IndexedPieces mesh;
    mesh.dim = plan.dim;
    mesh.tuple_size = plan.tuple_size;
    mesh.rows = last_scheme.row_count();
    mesh.maps = last_scheme.maps;
    job->indexed_ = std::move(mesh);
  }
  return job;
}

template <typename T>
void load_curves(const T* device, const MaskLevelPlan& level, std::size_t dim, double* out) {
  for (std::size_t c = 0; c + 1 < level.offsets.size(); ++c) {
    const T* curve = device + level.starts[c] * dim;
    double* target = out + level.offsets[c] * dim;
    for (std::size_t i = 0; i < level.count(c) * dim; ++i)
      target[i] = static_cast<double>(curve[i]);
  }
}

void DeviceJob::load_curves_into(const Output& o, CurveBatch& batch) const {
  const auto dim = static_cast<std::size_t>(dim_);
  batch.dim = dim_;
  batch.closed = closed_;
  batch.offsets.assign(o.curves->offsets.begin(), o.curves->offsets.end());
  batch.coords.resize(o.curves->points * dim);  // within its capacity when reused
  const void* device = buffers_.host_pointer(o.buffer);
  if (scalar_bytes_ == 8)
    load_curves(static_cast<const double*>(device), *o.curves, dim, batch.coords.data());
  else
    load_curves(static_cast<const float*>(device), *o.curves, dim, batch.coords.data());
}

// The first `scalars` of runs of `run` scalars, `stride` apart, packed into `out`.
template <typename T>
void load_runs(const T* device, std::uint64_t scalars, std::uint64_t run, std::uint64_t stride,
               double* out) {
  for (std::uint64_t i = 0; i < scalars; i += run) {
    const T* from = device + i / run * stride;
    for (std::uint64_t k = 0; k < std::min(run, scalars - i); ++k)
      out[i + k] = static_cast<double>(from[k]);
  }
}

void DeviceJob::load_pieces_into(const Output& o, PieceBatch& batch) const {
  batch.dim = dim_;
  batch.tuple_size = tuple_size_;
  batch.coords.resize(o.scalars);
  const void* device = buffers_.host_pointer(o.buffer);
  if (scalar_bytes_ == 8 && o.run == o.stride)
    std::memcpy(batch.coords.data(), device, o.scalars * 8);
  else if (scalar_bytes_ == 8)
    load_runs(static_cast<const double*>(device), o.scalars, o.run, o.stride, batch.coords.data());
  else
    load_runs(static_cast<const float*>(device), o.scalars, o.run, o.stride, batch.coords.data());
}

CurveResult DeviceJob::curves() const {
  CurveResult result;
  for (const Output& o : outputs_) load_curves_into(o, result.levels.emplace_back());
  return result;
}

PieceResult DeviceJob::pieces() const {
  PieceResult result;
  for (const Output& o : outputs_) load_pieces_into(o, result.levels.emplace_back());
  return result;
}

IndexedPieces DeviceJob::indexed() const {
  if (!indexed_) throw InputError("indexed(): the job was not prepared as an indexed mesh");
  IndexedPieces mesh = *indexed_;
  PieceBatch rows;
  load_pieces_into(outputs_.back(), rows);
  mesh.coords = std::move(rows.coords);
  return mesh;
}

void DeviceJob::last_curves(CurveBatch& out) const { load_curves_into(outputs_.back(), out); }
void DeviceJob::last_pieces(PieceBatch& out) const { load_pieces_into(outputs_.back(), out); }

}  // namespace subdiv::vk
