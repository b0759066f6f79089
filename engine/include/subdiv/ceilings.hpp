// What the device reaches on trivial kernels: the bar benchmarks compare kernels with.
#pragma once

#include <cstdint>
#include <string>

namespace subdiv {

// One measured ceiling of the device: what a trivial kernel or a copy reaches, counting the
// bytes read plus the bytes written.
struct DeviceCeiling {
  std::string name;     // "copy_shader_4_vec4_contiguous", "expand_shader", "copy_buffer", ...
  std::string access;   // of a shader: "vec4", "u64x2" (vec4s as 64-bit words), "dvec4"
  double gbps = 0;      // from the median wall time of the runs
  double gpu_gbps = 0;  // from the median timestamp interval (0 without timestamps)
  std::uint64_t bytes_moved = 0;  // by one run
};

}  // namespace subdiv
