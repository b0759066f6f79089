// The Vulkan backend: carries out a plan on the device and returns the refined batches.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "plan.hpp"
#include "subdiv/refine.hpp"
#include "vulkan/context.hpp"
#include "vulkan/executor.hpp"
#include "vulkan/kernel.hpp"

namespace subdiv::vk {

class VulkanBackend {
 public:
  explicit VulkanBackend(const RefinerOptions& options);

  // The limits plans for this device are made with (environment overrides applied).
  PlanLimits limits() const;
  CurveResult run(const MaskPlan& plan, const MaskScheme& scheme, const CurveBatch& input,
                  bool all_levels, Precision precision);
  PieceResult run(const IfsPlan& plan, const IfsScheme& scheme, const PieceBatch& input,
                  bool all_levels, Precision precision);

  const DeviceInfo& device() const { return context_.info(); }
  ValidationReport validation_report() const { return context_.validation_report(); }
  const ExecutionTiming& last_timing() const { return last_timing_; }

 private:
  const Kernel& kernel(const std::string& name, std::uint32_t bindings, std::uint32_t push_bytes);

  Context context_;
  std::unique_ptr<PipelineCacheFile> cache_;
  std::map<std::string, Kernel> kernels_;
  ExecutionTiming last_timing_;
};

}  // namespace subdiv::vk
