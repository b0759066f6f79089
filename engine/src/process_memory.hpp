// What a process holds besides a job's data: the Vulkan driver, and the peak that compiling the
// job's pipelines adds. A memory limit that bounds the whole process (RefineOptions::
// limit_covers_process, the CLI's --memory-limit) counts these before the job's data; the
// figures and how they were measured are in docs/memory.md.
#pragma once

#include <cstdint>
#include <string>

namespace subdiv {

// The resident memory of this process now (VmRSS), in bytes; 0 where /proc cannot tell.
std::uint64_t resident_bytes();

// The kernels a job compiles, from the cheapest to compile to the dearest.
enum class KernelClass {
  None,          // the CPU reference: nothing to compile
  Plain,         // mask_level without unrolling, ifs_level
  MaskUnrolled,  // one level of a mask, unrolled, blocks of up to 16 outputs
  MaskWide,      // one level of a float32 mask of 7 to 10 taps in 2-D, blocks of 24
  MaskFused,     // several levels of a mask in one dispatch
  IfsUnrolled,   // ifs_unrolled, one level
  IfsFused,      // ifs_unrolled, two levels in one dispatch
};

// The most one compile of a pipeline of this class added to the peak resident memory of a
// process on lavapipe, over everything measured (docs/memory.md).
std::uint64_t compile_peak_bytes(KernelClass kernel);

// What a job costs the process before its data: the driver (measured when the Refiner made its
// device), and compiling `pipelines` pipelines whose dearest is of class `kernel`. Compiles run
// one after another and return most of their memory to the allocator, which the next one
// reuses: the dearest counts whole and each further one kResidue.
struct FixedCost {
  std::uint64_t driver = 0;
  std::uint64_t kernels = 0;
  KernelClass kernel = KernelClass::None;
  std::uint64_t total() const { return driver + kernels; }
};
inline constexpr std::uint64_t kPipelineResidue = std::uint64_t{16} << 20;
FixedCost fixed_cost(std::uint64_t driver, KernelClass kernel, int pipelines);

// "the unrolled mask kernel", for messages and --dry-run.
std::string kernel_class_name(KernelClass kernel);

// "the Vulkan driver 62.1 MiB and compiling the plain kernel 24.0 MiB", for messages.
std::string describe(const FixedCost& cost);

}  // namespace subdiv
