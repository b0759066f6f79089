// The curve family on the device: each level's blocks of outputs from windows of the level
// before (shaders/mask_level.comp), one pipeline a step and kind of dispatch, and the levels
// read back without their ghosts and slack.
#include <algorithm>
#include <array>

#include "kernel_params.h"
#include "spec_constants.h"
#include "vulkan/job_recipe.hpp"

namespace subdiv::vk {

namespace {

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

// Per step (one level, a fused group), two pipelines: one reads each block's positions from
// the level's block starts (a batch), one steps from its first block's, given in push constants
// (a run of blocks of one curve). Each is created (compiled) only if some dispatch uses it.
class CurveRecipe : public JobRecipe {
 public:
  CurveRecipe(VulkanBackend& backend, const MaskPlan& plan, const CurveBatch& input,
              bool all_levels)
      : backend_(backend),
        plan_(plan),
        input_(input),
        all_levels_(all_levels),
        name_(backend.kernel_name(plan)),
        pipelines_(plan.steps.size(), {nullptr, nullptr}),
        points_(plan.levels.size(), SIZE_MAX),
        masks_(plan.levels.size(), SIZE_MAX),
        starts_(plan.levels.size(), SIZE_MAX),
        mask_data_(plan.levels.size()) {}

  void compile() override {
    for (std::size_t l = 1; l < plan_.levels.size(); ++l)
      for (const MaskDispatch& c : plan_.levels[l].dispatches)
        pipeline(plan_.levels[l].step, c.last_curve != c.first_curve);
  }

  void add_buffers(StagedBuffers& buffers, std::vector<DeviceJob::Output>& outputs) override {
    // Per level its buffers; none for a level never stored (within a fused step).
    const std::size_t S = plan_.scalar_bytes, last = plan_.levels.size() - 1;
    const auto dim = static_cast<std::uint64_t>(plan_.dim);
    for (std::size_t l = 0; l <= last; ++l) {
      const MaskLevelPlan& lp = plan_.levels[l];
      if (!lp.stored) continue;
      const bool returned = l == last || all_levels_;
      points_[l] = buffers.add(lp.device_points * dim * S, l == 0, returned);
      if (l > 0) {
        mask_data_[l] = mask_bits(plan_, plan_.steps[static_cast<std::size_t>(lp.step)]);
        masks_[l] = buffers.add(mask_data_[l].size() * 4, true, false);
        starts_[l] = buffers.add(std::uint64_t{lp.blocks.back()} * 8, true, false);
      }
      if (returned) outputs.push_back({points_[l], &lp});
    }
  }

  void fill(StagedBuffers& buffers) override {
    store_input(buffers.host_pointer(points_[0]), input_, plan_);
    for (std::size_t l = 1; l < plan_.levels.size(); ++l) {
      if (!plan_.levels[l].stored) continue;
      store_u32(buffers.host_pointer(masks_[l]), mask_data_[l]);
      store_block_starts(buffers.host_pointer(starts_[l]), plan_, static_cast<int>(l));
    }
  }

  std::vector<std::vector<Dispatch>> record(const BufferSet& set, std::uint64_t align) override {
    const std::size_t S = plan_.scalar_bytes;
    const auto dim = static_cast<std::uint64_t>(plan_.dim);
    const std::uint32_t local = backend_.limits().local_size;
    std::uint32_t mask_base = 0;  // always 0: the mask's binding starts at its buffer's start
    std::vector<std::vector<Dispatch>> levels;
    for (std::size_t l = 1; l < plan_.levels.size(); ++l) {
      const MaskLevelPlan& lp = plan_.levels[l];
      if (!lp.stored) continue;  // made with a later level, by a fused step's dispatch
      std::vector<Dispatch> level;
      for (const MaskDispatch& c : lp.dispatches) {
        gpu::MaskLevelParams p{};
        Dispatch d;
        d.bindings = {
            bind_elements(set, points_[static_cast<std::size_t>(lp.from)], c.in_first * dim,
                          c.in_count * dim, S, align, &p.in_base),
            bind_elements(set, points_[l], c.out_first * dim, c.out_count * dim, S, align,
                          &p.out_base),
            bind_elements(set, masks_[l], 0, mask_data_[l].size(), 4, align, &mask_base),
            bind_elements(set, starts_[l], c.block_first, c.block_count, 8, align, &p.starts_base),
        };
        p.block_first = c.block_first;
        p.block_count = c.block_count;
        // A dispatch within one curve takes its first block's positions from push constants
        // and reads no block starts.
        const bool batch = c.last_curve != c.first_curve;
        d.kernel = &pipeline(lp.step, batch);
        if (!batch) {
          const MaskBlockGeometry g =
              mask_block_geometry(plan_, static_cast<int>(l), c.first_curve);
          const std::uint32_t q = c.block_first - lp.blocks[c.first_curve];
          p.first_window = static_cast<std::uint32_t>(g.window(q));
          p.first_output = static_cast<std::uint32_t>(g.output(q));
        }
        d.push = as_push(p);
        d.groups = groups_for(c.block_count, local);
        level.push_back(std::move(d));
      }
      levels.push_back(std::move(level));
    }
    return levels;
  }

  // Any pipeline already created (a job of fused steps alone never creates the one-level
  // step's), else one.
  const Kernel& any_kernel() override {
    for (const auto& step : pipelines_)
      for (const Kernel* k : step)
        if (k) return *k;
    return pipeline(0, true);
  }

 private:
  const Kernel& pipeline(int step, bool batch) {
    const Kernel*& k = pipelines_[static_cast<std::size_t>(step)][batch];
    if (!k)
      k = &backend_.kernel(
          name_, 4, sizeof(gpu::MaskLevelParams),
          mask_specialization(plan_, plan_.steps[static_cast<std::size_t>(step)], batch));
    return *k;
  }

  VulkanBackend& backend_;
  const MaskPlan& plan_;
  const CurveBatch& input_;
  bool all_levels_;
  std::string name_;
  std::vector<std::array<const Kernel*, 2>> pipelines_;
  std::vector<std::size_t> points_, masks_, starts_;  // per level, its buffers
  std::vector<std::vector<std::uint32_t>> mask_data_;
};

template <typename T>
void load_curves(const T* device, const MaskLevelPlan& level, std::size_t dim, double* out) {
  for (std::size_t c = 0; c + 1 < level.offsets.size(); ++c) {
    const T* curve = device + level.starts[c] * dim;
    double* target = out + level.offsets[c] * dim;
    for (std::size_t i = 0; i < level.count(c) * dim; ++i)
      target[i] = static_cast<double>(curve[i]);
  }
}

}  // namespace

std::unique_ptr<DeviceJob> VulkanBackend::prepare(std::shared_ptr<const MaskPlan> plan,
                                                  const CurveBatch& input, bool all_levels) {
  CurveRecipe recipe(*this, *plan, input, all_levels);
  std::unique_ptr<DeviceJob> job = build(recipe);
  job->scalar_bytes_ = plan->scalar_bytes;
  job->dim_ = plan->dim;
  job->closed_ = input.closed;
  job->mask_plan_ = std::move(plan);
  return job;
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

CurveResult DeviceJob::curves() const {
  CurveResult result;
  for (const Output& o : outputs_) load_curves_into(o, result.levels.emplace_back());
  return result;
}

void DeviceJob::last_curves(CurveBatch& out) const { load_curves_into(outputs_.back(), out); }

}  // namespace subdiv::vk
