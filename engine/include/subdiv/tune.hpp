// Tuning: which kernel variants are fastest on this device and host, measured once and kept as
// wisdom beside the pipeline cache, where every later Refiner on the same device, driver and
// host processor takes it (SUBDIV_TUNE=0 ignores it). Every variant computes the same bits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "subdiv/types.hpp"

namespace subdiv {

struct TuneResult {
  struct Variant {
    std::string name;  // "vec4", "u64x2" (64-bit words), "u64x2_texel" (and texel input)
    bool words64 = false, texel_input = false;
    double mask_ms = 0;  // median of a float32 cubic level over 2^20 points
    double ifs_ms = 0;   // median of a float32 Sierpinski level of 2^16 triangles
  };
  std::string device, host;
  std::vector<Variant> variants;  // those the device has, in the order measured
  std::string chosen;             // the fastest over both jobs
  // With the chosen variant: what compiling the unrolled and the fused mask kernels cost, what
  // they save a point, and the job sizes (output points over all levels) from which they pay.
  struct Threshold {
    double compile_ms = 0, saved_ns_per_point = 0;
    std::uint64_t from = 0;  // kept in the wisdom; 2^62 when it never pays
  };
  Threshold unroll, fuse;
  std::string wisdom_file;  // where it was kept; "" when there is no cache folder
};

// Measures every variant the device offers (a few seconds on lavapipe, most of it compiling)
// and keeps the fastest as wisdom. Vulkan only.
TuneResult tune(const RefinerOptions& options = {});

}  // namespace subdiv
