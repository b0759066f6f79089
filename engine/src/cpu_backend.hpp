// The CPU reference as a backend (refine_backend.hpp): every level in double precision, plain loops
// (engine/src/reference/). It plans too, within no limit but the job's memory, so that a job too
// large fails the same way as on a device.
#pragma once

#include "refine_backend.hpp"

namespace subdiv {

class CpuBackend : public RefineBackend {
 public:
  explicit CpuBackend(const Settings& settings) : policy_(KernelPolicy::from_settings(settings)) {}

  bool on_device() const override { return false; }
  const DeviceInfo* device() const override { return nullptr; }
  std::string device_name() const override { return "CPU reference"; }
  std::uint64_t driver_bytes() const override { return 0; }
  const KernelPolicy& policy() const override { return policy_; }
  PlanLimits limits() const override { return PlanLimits::unlimited(); }
  Precision level_precision(Precision) const override { return Precision::F64; }
  std::string kernel_name(const MaskPlan&) const override { return ""; }
  std::string kernel_name(const IfsPlan&) const override { return ""; }
  void reuse_memory(bool) override {}

  std::unique_ptr<PreparedRun> prepare(const MaskScheme& scheme,
                                       std::shared_ptr<const MaskPlan> plan,
                                       const CurveBatch& input, bool all_levels) override;
  std::unique_ptr<PreparedRun> prepare(const IfsScheme& scheme, std::shared_ptr<const IfsPlan> plan,
                                       const PieceBatch& input, bool all_levels) override;

 private:
  KernelPolicy policy_;
};

}  // namespace subdiv
