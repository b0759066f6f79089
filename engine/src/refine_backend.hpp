// A backend as the refiner sees it: where a family's plans run. Two implement it, the CPU
// reference (cpu_backend.hpp) and Vulkan (vulkan/backend.hpp); the refiner chooses one and
// drives every family through this interface alone.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "kernel_policy.hpp"
#include "plan.hpp"
#include "settings.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/scheme.hpp"
#include "subdiv/types.hpp"

namespace subdiv {

// A job set up on a backend, to be run once or many times and read back.
class PreparedRun {
 public:
  virtual ~PreparedRun() = default;
  virtual RunTiming run() = 0;
  // After run(): the returned levels, the last level into `out` (reusing its storage), the last
  // level as an indexed mesh (pieces prepared as one).
  virtual void read(CurveResult& result) const = 0;
  virtual void read(PieceResult& result) const = 0;
  virtual void read_last(CurveBatch& out) const = 0;
  virtual void read_last(PieceBatch& out) const = 0;
  virtual IndexedPieces indexed() const = 0;
  virtual std::uint64_t device_bytes() const = 0;  // what the job holds on its device
};

class RefineBackend {
 public:
  virtual ~RefineBackend() = default;

  virtual bool on_device() const = 0;            // false: the CPU reference, which compiles nothing
  virtual const DeviceInfo* device() const = 0;  // the Vulkan device, or none
  virtual std::string device_name() const = 0;
  // What creating the backend added to the process's resident memory (the Vulkan driver).
  virtual std::uint64_t driver_bytes() const = 0;
  virtual const KernelPolicy& policy() const = 0;
  // The limits plans are made within, before a job's own memory limit.
  virtual PlanLimits limits() const = 0;
  // The precision its levels are held in for a job that asks for `asked`; InputError naming the
  // device when it cannot hold them.
  virtual Precision level_precision(Precision asked) const = 0;
  // The kernel a plan's levels run ("mask_level_f32w", ...), "" where nothing is compiled.
  virtual std::string kernel_name(const MaskPlan& plan) const = 0;
  virtual std::string kernel_name(const IfsPlan& plan) const = 0;
  // While on, the jobs of one stream reuse their memory.
  virtual void reuse_memory(bool on) = 0;

  // A family's job set up to run. The scheme, the batch and the plan must outlive it.
  virtual std::unique_ptr<PreparedRun> prepare(const MaskScheme& scheme,
                                               std::shared_ptr<const MaskPlan> plan,
                                               const CurveBatch& input, bool all_levels) = 0;
  virtual std::unique_ptr<PreparedRun> prepare(const IfsScheme& scheme,
                                               std::shared_ptr<const IfsPlan> plan,
                                               const PieceBatch& input, bool all_levels) = 0;
};

}  // namespace subdiv
