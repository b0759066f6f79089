// What a job will do, planned before it runs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace subdiv {

// What a job will do, planned without running it (for `subdiv refine --dry-run`).
struct JobSummary {
  struct Level {
    std::uint64_t points = 0;  // output points (curves) or vertices (pieces x r)
    std::uint64_t pieces = 0;  // IFS only
    std::uint64_t bytes = 0;   // the level's buffer on the device, ghosts and padding
                               // included (on the CPU: the reference's array of doubles)
    // Compute dispatches that make it (0 for the input and on the CPU); when streamed, those
    // of one chunk (the first, the largest) for the levels past the split.
    std::uint64_t dispatches = 0;
    std::uint64_t chunks = 1;  // chunks that make it, one after another (streamed levels)
    bool fused = false;        // made in one dispatch with a later level: never held
  };
  std::vector<Level> levels;       // the input first
  std::uint64_t device_bytes = 0;  // everything the job allocates on the device (CPU: in memory)
  std::string device;              // the device it would run on ("CPU reference" on the CPU)
  // The kernel its levels run on the device, e.g. "mask_level_f32w" (f32w: float32 moved in
  // 64-bit words, on CPU devices), "ifs_unrolled_f32", "ifs_level_f64"; empty on the CPU and
  // for streamed jobs.
  std::string kernel;
  // Streaming (Refiner::stream): how the job is cut, and the memory it holds at its peak. When
  // streamed, levels past the split list their logical bytes (points x dim x scalar) and
  // device_bytes is the largest of the split level's and the chunks' device jobs.
  std::uint64_t chunks = 1;             // 1: the job runs whole
  int split_level = 0;                  // levels refined whole before the chunks
  std::uint64_t chunk_points = 0;       // the most output points one chunk computes
  std::uint64_t stream_peak_bytes = 0;  // device and host bytes held at once, results included
  // The whole process at its peak: the job's data at once (stream_peak_bytes, or for a job held
  // whole its device memory, its result in doubles and its input) plus the fixed costs: the
  // Vulkan driver (measured when the Refiner made its device) and compiling the kernels
  // `kernels` names (figures measured on lavapipe, docs/memory.md).
  std::uint64_t driver_bytes = 0;
  std::uint64_t compile_bytes = 0;
  std::string kernels;  // "the plain kernel", "the unrolled mask kernel", ...; empty on the CPU
  std::uint64_t process_peak_bytes = 0;
};

}  // namespace subdiv
