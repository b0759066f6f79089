// The host's memory ceilings for `subdiv bench`: memcpy on one thread and on every core.
#pragma once

#include <cstdint>

namespace subdiv::host {

struct HostCeilings {
  double memcpy_gbps = 0;            // one thread
  double memcpy_all_cores_gbps = 0;  // `threads` threads, each copying its slice
  unsigned threads = 1;
  std::uint64_t bytes = 0;  // the size of the source (and of the destination)
};

// Copies a buffer of `bytes` into another, a warm-up and then `runs` times, first on one thread
// and then on std::thread::hardware_concurrency() threads. GB/s count bytes read + written
// (2 * bytes per copy), from the median run. Use buffers well beyond the last-level cache.
HostCeilings measure_host_memcpy(std::uint64_t bytes, int runs);

}  // namespace subdiv::host
