#include "vulkan/ceilings.hpp"

#include <algorithm>
#include <cstring>
#include <functional>

namespace subdiv::vk {

namespace {

struct Median {
  double wall_ms = 0;
  double gpu_ms = 0;
};

Median median_of_runs(RecordedJob& job, int runs) {
  job.submit();  // warm-up: first touch of the pages, caches
  std::vector<double> wall, gpu;
  for (int i = 0; i < runs; ++i) {
    const ExecutionTiming t = job.submit();
    wall.push_back(t.wall_ms);
    gpu.push_back(t.gpu_ms);
  }
  std::sort(wall.begin(), wall.end());
  std::sort(gpu.begin(), gpu.end());
  return {wall[wall.size() / 2], gpu[gpu.size() / 2]};
}

DeviceCeiling ceiling(const std::string& name, const std::string& access, std::uint64_t bytes_moved,
                      const Median& m) {
  DeviceCeiling c;
  c.name = name;
  c.access = access;
  c.gbps = static_cast<double>(bytes_moved) / (m.wall_ms * 1e6);
  c.gpu_gbps = m.gpu_ms > 0 ? static_cast<double>(bytes_moved) / (m.gpu_ms * 1e6) : 0;
  return c;
}

}  // namespace

std::vector<DeviceCeiling> measure_ceilings(VulkanBackend& backend, std::uint64_t bytes, int runs) {
  const Context& context = backend.context();
  const DeviceInfo& info = context.info();
  // Within the texel limits too: the texel-input copy shaders read through views.
  const PlanLimits limits = PlanLimits::from_device(info, info.texel_input);
  bytes = bytes / 32 * 32;  // whole elements of every access below
  StagedBuffers buffers(context, limits.max_allocation);
  const std::size_t src = buffers.add(bytes, false, false);  // contents do not matter
  const std::size_t dst = buffers.add(2 * bytes, false, false);
  buffers.allocate();
  if (void* p = buffers.host_pointer(src)) std::memset(p, 0x3c, bytes);
  const BufferSet& set = buffers.set();
  std::vector<DeviceCeiling> results;

  // One level of dispatches of kernel `k` over chunks of the source, in elements of `element`
  // bytes, that respect the binding range and the group count; `out_factor` elements out per
  // element in.
  auto record = [&](const Kernel& k, std::uint64_t element, std::uint64_t per_invocation,
                    std::uint64_t out_factor) {
    const std::uint64_t elements = bytes / element;
    const std::uint64_t by_range = limits.max_binding_bytes / (element * out_factor);
    const std::uint64_t by_groups =
        std::uint64_t{limits.max_groups} * k.local_size() * per_invocation;
    const std::uint64_t chunk = std::max<std::uint64_t>(1, std::min(by_range, by_groups)) / 16 * 16;
    Recording recording{{}, {{}}, {}};
    std::uint32_t base = 0;
    for (std::uint64_t first = 0; first < elements; first += chunk) {
      const std::uint64_t count = std::min(chunk, elements - first);
      Dispatch d;
      d.bindings = {
          bind_elements(set, src, first, count, element, element, &base),
          bind_elements(set, dst, first * out_factor, count * out_factor, element, element, &base)};
      const auto n = static_cast<std::uint32_t>(count);
      d.push.resize(sizeof n);
      std::memcpy(d.push.data(), &n, sizeof n);
      d.groups = static_cast<std::uint32_t>((count + k.local_size() * per_invocation - 1) /
                                            (k.local_size() * per_invocation));
      recording.levels[0].push_back(std::move(d));
    }
    return RecordedJob(context, k, set, recording);
  };

  // The copy shaders move vec4s (the bar every kernel is held to), and where the device can,
  // vec4s as 64-bit words (what the float32 kernels do on CPU devices, words.glsl), vec4s read
  // as texels and written as 64-bit words (what they do where the device has the texel format),
  // and dvec4s, read from storage buffers and as texels: on llvmpipe a storage-buffer access costs
  // per component and lane, so wider components copy faster, and a texel fetch costs less than
  // either.
  struct Access {
    const char* name;     // in the ceiling's name
    const char* variant;  // of the embedded kernels
    std::uint64_t element;
    bool available;
  };
  const Access accesses[] = {{"vec4", "_f32", 16, true},
                             {"u64x2", "_f32w", 16, info.int64},
                             {"texel", "_f32t", 16, info.int64 && info.texel_input},
                             {"dvec4", "_f64", 32, info.float64},
                             {"dvec4_texel", "_f64t", 32, info.float64 && info.texel_input}};
  for (const Access& a : accesses) {
    if (!a.available) continue;
    const std::string access = a.name;
    for (std::uint32_t per : {1u, 4u, 16u})
      for (std::uint32_t contiguous : {0u, 1u}) {
        Specialization spec;
        spec.set(1, per).set(2, contiguous);
        const Kernel& k = backend.kernel(std::string("copy") + a.variant, 2, 4, spec);
        RecordedJob job = record(k, a.element, per, 1);
        results.push_back(ceiling("copy_shader_" + std::to_string(per) + "_" + access + "_" +
                                      (contiguous ? "contiguous" : "strided"),
                                  access, 2 * bytes, median_of_runs(job, runs)));
      }
    Specialization spec;
    spec.set(1, 4u);
    const Kernel& k = backend.kernel(std::string("expand") + a.variant, 2, 4, spec);
    RecordedJob job = record(k, a.element, 4, 2);
    results.push_back(
        ceiling(access == "vec4" ? "expand_shader_1to2" : "expand_shader_1to2_" + access, access,
                3 * bytes, median_of_runs(job, runs)));
  }
  {
    Recording recording{{Copy{src, dst, bytes}}, {}, {}};
    const Kernel& k = backend.kernel("copy_f32", 2, 4);  // the job records no dispatch
    RecordedJob job(context, k, set, recording);
    results.push_back(ceiling("copy_buffer", "", 2 * bytes, median_of_runs(job, runs)));
    results.back().gpu_gbps = 0;  // the timestamps bracket the levels, not the copy
  }
  return results;
}

}  // namespace subdiv::vk
