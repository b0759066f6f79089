// What a process holds besides a job's data: the Vulkan driver, and the peak that compiling the
// job's pipelines adds. A memory limit that bounds the whole process (RefineOptions::
// limit_covers_process, the CLI's --memory-limit) counts these before the job's data; the
// figures and how they were measured are in docs/memory.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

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

// The kernels a job runs and what compiling them costs the process.
struct Kernels {
  bool unroll = false;  // the unrolled kernel (masks: unroll_mask_kernel; IFS: plan.group > 0)
  bool fuse = false;    // levels fused (fuse_levels)
  FixedCost cost;
};

// The kernels a job may run, the fastest first: those it prefers (`unroll`, `fuse`), then
// without fusion, then the plain kernel. `unrolled`, `fused`: the classes of its unrolled
// kernel, alone and with fused levels; `pipelines`: how many each of the plain, the unrolled
// and the fused kernel compiles.
struct PipelineCounts {
  int plain = 1, unrolled = 1, fused = 1;
};
std::vector<Kernels> kernel_candidates(std::uint64_t driver, bool unroll, bool fuse,
                                       KernelClass unrolled, KernelClass fused,
                                       PipelineCounts pipelines);

// What a memory limit keeps free for the working memory its accounting does not see: 1/8 of
// itself and 4 MiB, at most half of it (measured on lavapipe, docs/memory.md).
std::uint64_t limit_reserve(std::uint64_t limit);

// The first of `candidates` whose fixed cost leaves, within `limit` less its reserve, `least`
// bytes for the data besides `held`; else the last, the cheapest, where it leaves an eighth of
// that; else CapacityError with the figures and the smallest limit that would do.
Kernels pick_kernels(const std::vector<Kernels>& candidates, std::uint64_t limit,
                     std::uint64_t held, std::uint64_t least, const std::string& device);

// "the unrolled mask kernel", for messages and --dry-run.
std::string kernel_class_name(KernelClass kernel);

// "the Vulkan driver 62.1 MiB and compiling the plain kernel 24.0 MiB", for messages.
std::string describe(const FixedCost& cost);

}  // namespace subdiv
