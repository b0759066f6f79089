// The Vulkan backend: turns a plan into a job on the device (buffers, one recorded command
// buffer) that can be run once, or many times for benchmarks, and read back.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "plan.hpp"
#include "process_memory.hpp"
#include "refine_backend.hpp"
#include "subdiv/types.hpp"
#include "vulkan/buffers.hpp"
#include "vulkan/context.hpp"
#include "vulkan/executor.hpp"
#include "vulkan/kernel.hpp"
#include "vulkan/wisdom.hpp"

namespace subdiv::vk {
class VulkanBackend;

// A job set up on the device: its buffers hold the input, its command buffer every level.
class DeviceJob : public PreparedRun {
 public:
  RunTiming run() override {
    const ExecutionTiming t = recorded_->submit();
    return {t.wall_ms, t.gpu_ms};
  }
  void read(CurveResult& result) const override { result = curves(); }
  void read(PieceResult& result) const override { result = pieces(); }
  void read_last(CurveBatch& out) const override { last_curves(out); }
  void read_last(PieceBatch& out) const override { last_pieces(out); }
  // The returned levels, read back from the device (valid after run()).
  CurveResult curves() const;
  PieceResult pieces() const;
  // The last level into `out`, reusing its storage (a stream's chunks alternate two batches).
  // The last level of a job prepared as an indexed mesh.
  IndexedPieces indexed() const override;
  void last_curves(CurveBatch& out) const;
  void last_pieces(PieceBatch& out) const;
  // The bytes of its buffers (staging twins included).
  std::uint64_t device_bytes() const override;

  // A level read back: its buffer and its layout.
  struct Output {
    std::size_t buffer = 0;
    const MaskLevelPlan* curves = nullptr;  // the level's layouts (mask jobs)
    // IFS jobs: the level's scalars, in runs of `run` every `stride` (IfsLevelPlan::group_*).
    std::uint64_t scalars = 0, run = 0, stride = 0;
  };

 private:
  friend class VulkanBackend;
  // A ceiling shader's job (ceilings.hpp): buffers and a recording of its own, no plan.
  friend std::unique_ptr<DeviceJob> prepare_ceiling(VulkanBackend& backend, const std::string& name,
                                                    std::uint64_t bytes);
  DeviceJob(const Context& context, const PlanLimits& limits, MemoryPool* pool)
      : buffers_(context, limits.max_allocation, pool) {}

  void load_curves_into(const Output& o, CurveBatch& batch) const;
  void load_pieces_into(const Output& o, PieceBatch& batch) const;

  StagedBuffers buffers_;
  std::unique_ptr<RecordedJob> recorded_;
  std::vector<Output> outputs_;
  std::size_t scalar_bytes_ = 4;
  int dim_ = 2;
  int tuple_size_ = 0;
  std::vector<std::uint8_t> closed_;
  std::optional<IndexedPieces> indexed_;       // the mesh's shape, for an indexed IFS job
  std::shared_ptr<const MaskPlan> mask_plan_;  // keeps the layouts that outputs_ point into
};

class VulkanBackend : public RefineBackend {
 public:
  // `resident_before`: the process's resident memory before the device was made, for
  // driver_bytes() (evaluated before the constructor runs).
  VulkanBackend(const RefinerOptions& options, const Settings& settings,
                std::uint64_t resident_before = resident_bytes());

  // The limits plans for this device are made with (environment overrides applied).
  PlanLimits limits() const override;
  std::unique_ptr<DeviceJob> prepare(std::shared_ptr<const MaskPlan> plan, const CurveBatch& input,
                                     bool all_levels);
  std::unique_ptr<DeviceJob> prepare(const IfsPlan& plan, const IfsScheme& scheme,
                                     const PieceBatch& input, bool all_levels);

  // The refiner's interface (refine_backend.hpp).
  bool on_device() const override { return true; }
  const DeviceInfo* device() const override { return &context_.info(); }
  std::string device_name() const override { return context_.info().name; }
  std::uint64_t driver_bytes() const override { return driver_bytes_; }
  Precision level_precision(Precision asked) const override;
  std::unique_ptr<PreparedRun> prepare(const MaskScheme& scheme,
                                       std::shared_ptr<const MaskPlan> plan,
                                       const CurveBatch& input, bool all_levels) override;
  std::unique_ptr<PreparedRun> prepare(const IfsScheme& scheme, std::shared_ptr<const IfsPlan> plan,
                                       const PieceBatch& input, bool all_levels) override;
  void reuse_memory(bool on) override {
    reuse_ = on;
    if (!on) pool_.clear();
  }

  const Context& context() const { return context_; }
  const DeviceInfo& info() const { return context_.info(); }
  // A job made by a family's recipe (vulkan/job_recipe.hpp), its steps in order.
  std::unique_ptr<DeviceJob> build(class JobRecipe& recipe);
  ValidationReport validation_report() const { return context_.validation_report(); }
  // While on, jobs take their memory from a pool and give it back when they end, so that the
  // chunks of a stream reuse it; turning it off frees what the pool keeps.

  // A kernel by embedded name, created on first use through the pipeline cache.
  const Kernel& kernel(const std::string& name, std::uint32_t bindings, std::uint32_t push_bytes,
                       const Specialization& constants = {});
  const Settings& settings() const { return settings_; }
  // The kernel variants and thresholds for this device (vulkan/policy.hpp).
  const KernelPolicy& policy() const override { return policy_; }
  // The variants in one line, and where they came from: wisdom (its file) or the defaults.
  std::string describe_policy() const;
  bool has_wisdom() const { return wisdom_.has_value(); }
  // The folder of the pipeline cache and the wisdom ("" for none).
  const std::string& cache_dir() const { return cache_dir_; }
  // Whether float32 jobs use the kernels that move 64-bit words, and whether those and the
  // float64 ones read their input as texels (the policy's choices).
  bool words64() const { return policy_.words64; }
  bool texel_input() const { return policy_.texel_input; }
  // The embedded kernel a plan's levels run, e.g. "mask_level_f32w" (f32w: float32 in 64-bit
  // words, f32t: that reading texels, f32, f64, f64t), "ifs_unrolled_f32t", "ifs_level_f64".
  std::string kernel_name(const MaskPlan& plan) const override;
  std::string kernel_name(const IfsPlan& plan) const override;

 private:
  Context context_;
  std::unique_ptr<PipelineCacheFile> cache_;
  std::map<std::string, Kernel> kernels_;
  MemoryPool pool_;  // after the kernels: destroyed before them, with the device still there
  bool reuse_ = false;
  std::uint64_t driver_bytes_ = 0;
  std::string cache_dir_;
  std::optional<Wisdom> wisdom_;
  Settings settings_;
  KernelPolicy policy_;
  PlanLimits limits_;
};

}  // namespace subdiv::vk
