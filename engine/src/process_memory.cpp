#include "process_memory.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "plan.hpp"
#include "subdiv/error.hpp"

namespace subdiv {

std::uint64_t resident_bytes() {
  std::FILE* status = std::fopen("/proc/self/status", "r");
  if (!status) return 0;
  char line[256];
  unsigned long long kib = 0;
  while (std::fgets(line, sizeof line, status))
    if (std::strncmp(line, "VmRSS:", 6) == 0 && std::sscanf(line + 6, "%llu", &kib) == 1) break;
  std::fclose(status);
  return static_cast<std::uint64_t>(kib) * 1024;
}

std::uint64_t compile_peak_bytes(KernelClass kernel) {
  constexpr std::uint64_t MiB = std::uint64_t{1} << 20;
  // The largest peak over the driver's base of a tiny job of each class, with an empty shader
  // cache, on lavapipe (LLVM 15, Debian 12), rounded up: docs/memory.md has the table.
  switch (kernel) {
    case KernelClass::None:
      return 0;
    case KernelClass::Plain:
      return 28 * MiB;
    case KernelClass::MaskUnrolled:
      return 176 * MiB;
    case KernelClass::MaskWide:
      return 264 * MiB;
    case KernelClass::MaskFused:
      return 336 * MiB;
    case KernelClass::IfsUnrolled:
      return 168 * MiB;
    case KernelClass::IfsFused:
      return 368 * MiB;
  }
  return 0;
}

FixedCost fixed_cost(std::uint64_t driver, KernelClass kernel, int pipelines) {
  FixedCost cost;
  cost.driver = driver;
  cost.kernel = kernel;
  if (kernel != KernelClass::None)
    cost.kernels = compile_peak_bytes(kernel) +
                   static_cast<std::uint64_t>(std::max(pipelines - 1, 0)) * kPipelineResidue;
  return cost;
}

std::vector<Kernels> kernel_candidates(std::uint64_t driver, bool unroll, bool fuse,
                                       KernelClass unrolled, KernelClass fused,
                                       PipelineCounts pipelines) {
  std::vector<Kernels> candidates;
  const auto add = [&](bool u, bool f) {
    const KernelClass k = !u ? KernelClass::Plain : (f ? fused : unrolled);
    const int count = !u ? pipelines.plain : (f ? pipelines.fused : pipelines.unrolled);
    candidates.push_back({u, f, fixed_cost(driver, k, count)});
  };
  add(unroll, fuse);
  if (fuse && unroll) add(true, false);
  if (unroll) add(false, false);
  return candidates;
}

std::uint64_t limit_reserve(std::uint64_t limit) {
  return std::min(limit / 2, limit / 8 + (std::uint64_t{4} << 20));
}

Kernels pick_kernels(const std::vector<Kernels>& candidates, std::uint64_t limit,
                     std::uint64_t held, std::uint64_t least, const std::string& device) {
  const std::uint64_t budget = limit - limit_reserve(limit);
  const std::uint64_t room = budget > held ? budget - held : 0;
  for (const Kernels& k : candidates)
    if (k.cost.total() + least <= room) return k;
  const Kernels& cheapest = candidates.back();
  if (cheapest.cost.total() + least / 8 <= room) return cheapest;
  // From 64 MiB on the limit L keeps L/8 + 4 MiB: L * 7/8 - 4 MiB must hold the rest.
  const std::uint64_t need = cheapest.cost.total() + held + least;
  const std::uint64_t smallest = (((need + (std::uint64_t{4} << 20)) / 7 * 8 >> 20) + 1) << 20;
  throw CapacityError("the memory limit of " + format_bytes(limit) +
                          " does not hold the process: before any data it needs " +
                          format_bytes(cheapest.cost.total()) + " on " + device + " (" +
                          describe(cheapest.cost) + "), and the job's data " +
                          format_bytes(held + least) + " more; the limit must be " +
                          format_bytes(smallest) + " at least",
                      smallest);
}

std::string kernel_class_name(KernelClass kernel) {
  switch (kernel) {
    case KernelClass::None:
      return "no kernel";
    case KernelClass::Plain:
      return "the plain kernel";
    case KernelClass::MaskUnrolled:
      return "the unrolled mask kernel";
    case KernelClass::MaskWide:
      return "the unrolled mask kernel (blocks of 24)";
    case KernelClass::MaskFused:
      return "the unrolled mask kernel with fused levels";
    case KernelClass::IfsUnrolled:
      return "the unrolled IFS kernel";
    case KernelClass::IfsFused:
      return "the unrolled IFS kernel with fused levels";
  }
  return "?";
}

std::string describe(const FixedCost& cost) {
  if (cost.kernel == KernelClass::None) return "the process itself";
  return "the Vulkan driver " + format_bytes(cost.driver) + " and compiling " +
         kernel_class_name(cost.kernel) + " " + format_bytes(cost.kernels);
}

}  // namespace subdiv
