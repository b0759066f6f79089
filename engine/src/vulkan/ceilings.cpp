#include "vulkan/ceilings.hpp"

#include <algorithm>
#include <cstring>
#include <functional>

#include "spec_constants.h"
#include "subdiv/error.hpp"

namespace subdiv::vk {

namespace {

struct Median {
  double wall_ms = 0;
  double gpu_ms = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// A warm-up run of each job (first touch of the pages, caches), then `runs` rounds of one run
// of each, so that a drift of the machine's speed during the sweep affects every job alike and
// the best is the best of the same minutes.
std::vector<Median> medians_of_rounds(const std::vector<RecordedJob*>& jobs, int runs) {
  for (RecordedJob* job : jobs) job->submit();
  std::vector<std::vector<double>> wall(jobs.size()), gpu(jobs.size());
  for (int i = 0; i < runs; ++i)
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      const ExecutionTiming t = jobs[k]->submit();
      wall[k].push_back(t.wall_ms);
      gpu[k].push_back(t.gpu_ms);
    }
  std::vector<Median> medians;
  for (std::size_t k = 0; k < jobs.size(); ++k)
    medians.push_back({median(wall[k]), median(gpu[k])});
  return medians;
}

DeviceCeiling ceiling(const std::string& name, const std::string& access, std::uint64_t bytes_moved,
                      const Median& m) {
  DeviceCeiling c;
  c.name = name;
  c.access = access;
  c.gbps = static_cast<double>(bytes_moved) / (m.wall_ms * 1e6);
  c.gpu_gbps = m.gpu_ms > 0 ? static_cast<double>(bytes_moved) / (m.gpu_ms * 1e6) : 0;
  c.bytes_moved = bytes_moved;
  return c;
}

}  // namespace

PlanLimits ceiling_limits(const VulkanBackend& backend) {
  return PlanLimits::from_device(backend.info(), backend.info().texel_input)
      .lowered(backend.settings());
}

CeilingBuffers add_ceiling_buffers(StagedBuffers& buffers, std::uint64_t bytes,
                                   std::uint32_t dst_factor) {
  CeilingBuffers b;
  b.bytes = bytes / 32 * 32;
  b.src = buffers.add(b.bytes, false, false);  // contents do not matter, but are defined
  b.dst = buffers.add(b.bytes * dst_factor, false, false);
  buffers.allocate();
  if (void* p = buffers.host_pointer(b.src)) std::memset(p, 0x3c, b.bytes);
  return b;
}

std::vector<CeilingShader> ceiling_shaders(const DeviceInfo& info) {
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
  std::vector<CeilingShader> shaders;
  for (const Access& a : accesses) {
    if (!a.available) continue;
    const std::string access = a.name;
    for (std::uint32_t per : {1u, 4u, 16u})
      for (std::uint32_t contiguous : {0u, 1u}) {
        CeilingShader s;
        s.name = "copy_shader_" + std::to_string(per) + "_" + access + "_" +
                 (contiguous ? "contiguous" : "strided");
        s.access = access;
        s.kernel = std::string("copy") + a.variant;
        s.constants.set(SUBDIV_SC_COPY_PER, per).set(SUBDIV_SC_COPY_CONTIGUOUS, contiguous);
        s.element = a.element;
        s.per_invocation = per;
        shaders.push_back(std::move(s));
      }
    CeilingShader s;
    s.name = access == "vec4" ? "expand_shader_1to2" : "expand_shader_1to2_" + access;
    s.access = access;
    s.kernel = std::string("expand") + a.variant;
    s.constants.set(SUBDIV_SC_EXPAND_PER, 4u);
    s.element = a.element;
    s.per_invocation = 4;
    s.out_factor = 2;
    shaders.push_back(std::move(s));
  }
  return shaders;
}

std::unique_ptr<RecordedJob> record_ceiling(VulkanBackend& backend, const CeilingShader& shader,
                                            const BufferSet& buffers, std::size_t src,
                                            std::size_t dst, std::uint64_t bytes) {
  const Context& context = backend.context();
  const PlanLimits limits = ceiling_limits(backend);
  const Kernel& k = backend.kernel(shader.kernel, 2, 4, shader.constants);
  const std::uint64_t element = shader.element;
  const std::uint64_t elements = bytes / element;
  const std::uint64_t by_range = limits.max_binding_bytes / (element * shader.out_factor);
  const std::uint64_t by_groups =
      std::uint64_t{limits.max_groups} * k.local_size() * shader.per_invocation;
  const std::uint64_t chunk = std::max<std::uint64_t>(1, std::min(by_range, by_groups)) / 16 * 16;
  Recording recording{{}, {{}}, {}};
  std::uint32_t base = 0;
  for (std::uint64_t first = 0; first < elements; first += chunk) {
    const std::uint64_t count = std::min(chunk, elements - first);
    Dispatch d;
    d.bindings = {bind_elements(buffers, src, first, count, element, element, &base),
                  bind_elements(buffers, dst, first * shader.out_factor, count * shader.out_factor,
                                element, element, &base)};
    const auto n = static_cast<std::uint32_t>(count);
    d.push.resize(sizeof n);
    std::memcpy(d.push.data(), &n, sizeof n);
    const std::uint64_t per_group = std::uint64_t{k.local_size()} * shader.per_invocation;
    d.groups = static_cast<std::uint32_t>((count + per_group - 1) / per_group);
    recording.levels[0].push_back(std::move(d));
  }
  return std::make_unique<RecordedJob>(context, k, buffers, recording);
}

std::vector<DeviceCeiling> measure_ceilings(VulkanBackend& backend, std::uint64_t bytes, int runs) {
  const Context& context = backend.context();
  const DeviceInfo& info = context.info();
  StagedBuffers buffers(context, ceiling_limits(backend).max_allocation);
  // Twice the source: room for the expand shaders' output.
  const CeilingBuffers b = add_ceiling_buffers(buffers, bytes, 2);
  const std::vector<CeilingShader> shaders = ceiling_shaders(info);
  std::vector<std::unique_ptr<RecordedJob>> jobs;
  for (const CeilingShader& s : shaders)
    jobs.push_back(record_ceiling(backend, s, buffers.set(), b.src, b.dst, b.bytes));
  {
    Recording recording{{Copy{b.src, b.dst, b.bytes}}, {}, {}};
    const Kernel& k = backend.kernel("copy_f32", 2, 4);  // the job records no dispatch
    jobs.push_back(std::make_unique<RecordedJob>(context, k, buffers.set(), recording));
  }
  std::vector<RecordedJob*> order;
  for (const std::unique_ptr<RecordedJob>& job : jobs) order.push_back(job.get());
  const std::vector<Median> medians = medians_of_rounds(order, runs);

  std::vector<DeviceCeiling> results;
  for (std::size_t k = 0; k < shaders.size(); ++k)
    results.push_back(
        ceiling(shaders[k].name, shaders[k].access, shaders[k].moved(b.bytes), medians[k]));
  results.push_back(ceiling("copy_buffer", "", 2 * b.bytes, medians.back()));
  results.back().gpu_gbps = 0;  // the timestamps bracket the levels, not the copy
  return results;
}

std::unique_ptr<DeviceJob> prepare_ceiling(VulkanBackend& backend, const std::string& name,
                                           std::uint64_t bytes) {
  for (const CeilingShader& shader : ceiling_shaders(backend.info())) {
    if (shader.name != name) continue;
    std::unique_ptr<DeviceJob> job(
        new DeviceJob(backend.context(), ceiling_limits(backend), nullptr));
    const CeilingBuffers b = add_ceiling_buffers(job->buffers_, bytes, shader.out_factor);
    job->recorded_ = record_ceiling(backend, shader, job->buffers_.set(), b.src, b.dst, b.bytes);
    return job;
  }
  throw InputError("no ceiling shader is named '" + name + "' on this device");
}

}  // namespace subdiv::vk
