// The Vulkan backend: turns a plan into a job on the device (buffers, one recorded command
// buffer) that can be run once, or many times for benchmarks, and read back.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "plan.hpp"
#include "subdiv/refine.hpp"
#include "vulkan/buffers.hpp"
#include "vulkan/context.hpp"
#include "vulkan/executor.hpp"
#include "vulkan/kernel.hpp"

namespace subdiv::vk {

// A job set up on the device: its buffers hold the input, its command buffer every level.
class DeviceJob {
 public:
  ExecutionTiming run() { return recorded_->submit(); }
  // The returned levels, read back from the device (valid after run()).
  CurveResult curves() const;
  PieceResult pieces() const;
  // The last level into `out`, reusing its storage (a stream's chunks alternate two batches).
  // The last level of a job prepared as an indexed mesh.
  IndexedPieces indexed() const;
  void last_curves(CurveBatch& out) const;
  void last_pieces(PieceBatch& out) const;
  // The bytes of its buffers (staging twins included).
  std::uint64_t device_bytes() const;

 private:
  friend class VulkanBackend;
  DeviceJob(const Context& context, const PlanLimits& limits, MemoryPool* pool)
      : buffers_(context, limits.max_allocation, pool) {}

  struct Output {
    std::size_t buffer = 0;
    const MaskLevelPlan* curves = nullptr;  // the level's layouts (mask jobs)
    // IFS jobs: the level's scalars, in runs of `run` every `stride` (IfsLevelPlan::group_*).
    std::uint64_t scalars = 0, run = 0, stride = 0;
  };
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

class VulkanBackend {
 public:
  explicit VulkanBackend(const RefinerOptions& options);

  // The limits plans for this device are made with (environment overrides applied).
  PlanLimits limits() const;
  std::unique_ptr<DeviceJob> prepare(std::shared_ptr<const MaskPlan> plan, const CurveBatch& input,
                                     bool all_levels);
  std::unique_ptr<DeviceJob> prepare(const IfsPlan& plan, const IfsScheme& scheme,
                                     const PieceBatch& input, bool all_levels);
  // A ceiling shader (ceilings.hpp) by name, over a source of `bytes`, as a job of its own.
  std::unique_ptr<DeviceJob> prepare_ceiling(const std::string& name, std::uint64_t bytes);

  const Context& context() const { return context_; }
  const DeviceInfo& device() const { return context_.info(); }
  ValidationReport validation_report() const { return context_.validation_report(); }
  // While on, jobs take their memory from a pool and give it back when they end, so that the
  // chunks of a stream reuse it; turning it off frees what the pool keeps.
  void reuse_memory(bool on) {
    reuse_ = on;
    if (!on) pool_.clear();
  }

  // A kernel by embedded name, created on first use through the pipeline cache.
  const Kernel& kernel(const std::string& name, std::uint32_t bindings, std::uint32_t push_bytes,
                       const Specialization& constants = {});
  // Whether float32 jobs use the kernels that move 64-bit words (shaders/words.glsl): on CPU
  // devices with shaderInt64, where that halves llvmpipe's per-component accesses;
  // SUBDIV_WORDS64=0 or 1 overrides (1 still needs shaderInt64).
  bool words64() const { return words64_; }
  // Whether those kernels, and the float64 ones, read their input as uniform texel buffers (the
  // *_f32t and *_f64t variants): with words64 where the device has the texel format;
  // SUBDIV_TEXEL_INPUT=0 turns it off.
  bool texel_input() const { return texel_input_; }
  // The embedded kernel a plan's levels run, e.g. "mask_level_f32w" (f32w: float32 in 64-bit
  // words, f32t: that reading texels, f32, f64, f64t), "ifs_unrolled_f32t", "ifs_level_f64".
  std::string kernel_name(const MaskPlan& plan) const;
  std::string kernel_name(const IfsPlan& plan) const;

 private:
  Context context_;
  std::unique_ptr<PipelineCacheFile> cache_;
  std::map<std::string, Kernel> kernels_;
  MemoryPool pool_;  // after the kernels: destroyed before them, with the device still there
  bool reuse_ = false;
  bool words64_ = false;
  bool texel_input_ = false;
};

}  // namespace subdiv::vk
