// The piece family on the device: each level's children from their parents, a group of
// parents an invocation (shaders/ifs_unrolled.comp) or one parent and row (ifs_level.comp), and
// the levels read back packed.
#include <algorithm>
#include <array>
#include <map>

#include "kernel_params.h"
#include "spec_constants.h"
#include "subdiv/error.hpp"
#include "vulkan/job_recipe.hpp"

namespace subdiv::vk {

namespace {

// The unrolled IFS kernel's specialization: sizes, the stacked matrix and every child slot's row.
// With `rows_out` (an indexed mesh's last level), each parent stores its rows once, in order.
// `scheme` is the plan's scheme or its two-level scheme (a fused pair of levels). `direct`:
// where every slot takes its own row, store the rows as they are computed (DIRECT, id 7); it
// gained on llvmpipe in 64-bit words and lost in vec4s of floats.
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

// The kernel's pipelines, each created (compiled) only if a dispatch uses it: a level made from
// the one before (the scheme) or by a fused pair (its two-level scheme, the same kernel), an
// indexed mesh's last level (each parent's rows stored once), and a large last level whose
// groups of an odd number of vec4s, in 64-bit words, start on lines, so that it stores all but
// one of each group's vec4s in pairs (the levels before it store none so). Only from
// kOwnPipelineFrom points: the pipeline of its own costs a compile, 0.2 s on lavapipe.
class PieceRecipe : public JobRecipe {
 public:
  PieceRecipe(VulkanBackend& backend, const IfsPlan& plan, const IfsScheme& scheme,
              const PieceBatch& input, bool all_levels)
      : backend_(backend),
        plan_(plan),
        scheme_(scheme),
        input_(input),
        all_levels_(all_levels),
        unrolled_(plan.group > 0),
        direct_(backend.words64() && plan.scalar_bytes == 4),
        name_(backend.kernel_name(plan)),
        last_(static_cast<int>(plan.levels.size()) - 1),
        points_(plan.levels.size(), SIZE_MAX) {}

  void compile() override {
    for (int l = 1; l <= last_; ++l)
      if (plan_.levels[static_cast<std::size_t>(l)].stored) level_pipeline(l);
  }

  void add_buffers(StagedBuffers& buffers, std::vector<DeviceJob::Output>& outputs) override {
    const std::size_t S = plan_.scalar_bytes;
    const auto dim = static_cast<std::uint64_t>(plan_.dim);
    for (int l = 0; l <= last_; ++l) {  // none for unstored levels
      const IfsLevelPlan& lp = plan_.levels[static_cast<std::size_t>(l)];
      if (!lp.stored) continue;
      const bool returned = l == last_ || all_levels_;
      points_[l] = buffers.add(lp.device_scalars * S, l == 0, returned);
      if (returned)
        outputs.push_back({points_[l], nullptr,
                           lp.pieces * static_cast<std::uint64_t>(lp.tuple) * dim, lp.group_scalars,
                           lp.group_stride});
    }
    if (unrolled_) return;
    rows_ = buffers.add(scheme_.rows.size() * S, true, false);
    slots_ = buffers.add(plan_.slots.size() * 4, true, false);
  }

  void fill(StagedBuffers& buffers) override {
    const std::size_t S = plan_.scalar_bytes;
    const auto dim = static_cast<std::uint64_t>(plan_.dim);
    const auto r = static_cast<std::uint64_t>(plan_.tuple_size);
    std::vector<double> padded = input_.coords;  // the level's last group filled up with zeros
    padded.resize(plan_.levels[0].device_pieces * r * dim, 0.0);
    store(buffers.host_pointer(points_[0]), padded, S);
    if (unrolled_) return;
    store(buffers.host_pointer(rows_), scheme_.rows, S);
    store_u32(buffers.host_pointer(slots_), plan_.slots);
  }

  std::vector<std::vector<Dispatch>> record(const BufferSet& set, std::uint64_t align) override {
    const std::size_t S = plan_.scalar_bytes;
    const auto dim = static_cast<std::uint64_t>(plan_.dim);
    const auto r = static_cast<std::uint64_t>(plan_.tuple_size);
    std::uint32_t unused = 0;
    std::vector<std::vector<Dispatch>> levels;
    for (int l = 1; l <= last_; ++l) {
      const IfsLevelPlan& lp = plan_.levels[static_cast<std::size_t>(l)];
      if (!lp.stored) continue;  // made with a later level, by a fused step's dispatch
      std::vector<Dispatch> level;
      const Kernel& kernel = level_pipeline(l);
      const auto group = static_cast<std::uint64_t>(std::max(plan_.group, 1));
      for (const IfsDispatch& c : lp.dispatches) {
        Dispatch d;
        std::uint32_t in_base = 0, out_base = 0;
        d.bindings = {
            bind_elements(set, points_[static_cast<std::size_t>(lp.from)], c.parent_first * r * dim,
                          c.parent_count * r * dim, S, align, &in_base),
            bind_elements(set, points_[static_cast<std::size_t>(l)],
                          c.parent_first / group * lp.group_stride,
                          c.parent_count / group * lp.group_stride, S, align, &out_base),
        };
        d.kernel = &kernel;
        if (unrolled_) {
          gpu::IfsUnrolledParams p{};
          p.group_first = static_cast<std::uint32_t>(c.parent_first / group);
          p.group_count = static_cast<std::uint32_t>(c.parent_count / group);
          p.in_base = in_base;
          p.out_base = out_base;
          p.out_stride = static_cast<std::uint32_t>(lp.group_stride);
          d.push = as_push(p);
          d.groups = groups_for(p.group_count, kernel.local_size());
        } else {
          d.bindings.push_back(
              bind_elements(set, rows_, 0, scheme_.rows.size(), S, align, &unused));
          d.bindings.push_back(
              bind_elements(set, slots_, 0, plan_.slots.size(), 4, align, &unused));
          gpu::IfsLevelParams p{};
          p.parent_first = static_cast<std::uint32_t>(c.parent_first);
          p.parent_count = static_cast<std::uint32_t>(c.parent_count);
          p.in_base = in_base;
          p.out_base = out_base;
          p.dim = static_cast<std::uint32_t>(plan_.dim);
          p.tuple_size = static_cast<std::uint32_t>(plan_.tuple_size);
          p.map_count = static_cast<std::uint32_t>(plan_.map_count);
          p.row_count = static_cast<std::uint32_t>(plan_.row_count);
          d.push = as_push(p);
          d.groups = groups_for(c.parent_count * static_cast<std::uint64_t>(plan_.row_count),
                                kernel.local_size());
        }
        level.push_back(std::move(d));
      }
      levels.push_back(std::move(level));
    }
    return levels;
  }

  const Kernel& any_kernel() override {
    return pipelines_.empty() ? pipeline(false, false, false) : *pipelines_.begin()->second;
  }

 private:
  const Kernel& pipeline(bool pair, bool rows_out, bool whole_lines) {
    const Kernel*& k = pipelines_[{pair, rows_out, whole_lines}];
    const std::uint32_t bindings = unrolled_ ? 2 : 4;
    const std::uint32_t push =
        unrolled_ ? sizeof(gpu::IfsUnrolledParams) : sizeof(gpu::IfsLevelParams);
    if (!k)
      k = unrolled_ ? &backend_.kernel(name_, bindings, push,
                                       ifs_specialization(plan_, pair ? *plan_.two_levels : scheme_,
                                                          rows_out, direct_, whole_lines))
                    : &backend_.kernel(name_, bindings, push);
    return *k;
  }

  const Kernel& level_pipeline(int l) {
    const IfsLevelPlan& lp = plan_.levels[static_cast<std::size_t>(l)];
    const bool rows_out = plan_.indexed && l == last_;
    const bool large = lp.pieces * static_cast<std::uint64_t>(lp.tuple) >= kOwnPipelineFrom;
    const bool whole_lines =
        l == last_ && (rows_out || (direct_ && large && lp.group_scalars % 8 != 0));
    return pipeline(l - lp.from == 2, rows_out, whole_lines);
  }

  VulkanBackend& backend_;
  const IfsPlan& plan_;
  const IfsScheme& scheme_;
  const PieceBatch& input_;
  bool all_levels_, unrolled_, direct_;
  std::string name_;
  int last_;
  std::map<std::array<bool, 3>, const Kernel*> pipelines_;
  std::vector<std::size_t> points_;   // per level, its buffer
  std::size_t rows_ = 0, slots_ = 0;  // ifs_level's stacked matrix and child slots
};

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

}  // namespace

std::unique_ptr<DeviceJob> VulkanBackend::prepare(const IfsPlan& plan, const IfsScheme& scheme,
                                                  const PieceBatch& input, bool all_levels) {
  PieceRecipe recipe(*this, plan, scheme, input, all_levels);
  std::unique_ptr<DeviceJob> job = build(recipe);
  job->scalar_bytes_ = plan.scalar_bytes;
  job->dim_ = plan.dim;
  job->tuple_size_ = plan.tuple_size;
  if (plan.indexed) {
    // The rows are those of the scheme that makes the last level: the two-level one if fused.
    const int last = static_cast<int>(plan.levels.size()) - 1;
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

void DeviceJob::last_pieces(PieceBatch& out) const { load_pieces_into(outputs_.back(), out); }

}  // namespace subdiv::vk
