// The host as `subdiv bench` reports it: its processor, and its memory ceilings (memcpy on one
// thread and on every core).
#pragma once

#include <cstdint>
#include <istream>
#include <string>

namespace subdiv::host {

struct HostCeilings {
  double memcpy_gbps = 0;            // one thread
  double memcpy_all_cores_gbps = 0;  // `threads` threads, each copying its slice
  unsigned threads = 1;
  std::uint64_t bytes = 0;  // the size of the source (and of the destination)
};

// The processor the benchmark ran on. A CPU Vulkan driver's speed depends on it as much as on
// the driver: two hosts that report the same name can differ severalfold.
struct HostProcessor {
  std::string name = "unknown";  // /proc/cpuinfo's "model name", else "unknown"
  int family = -1;               // "cpu family", -1 where not reported
  int model = -1;                // "model", -1 where not reported
  unsigned threads = 1;          // std::thread::hardware_concurrency()
};

// Reads /proc/cpuinfo where there is one; fields it cannot read keep their defaults.
HostProcessor describe_host_processor();

// The fields of the first processor in a /proc/cpuinfo text (the part describe_host_processor
// parses; a VM's vCPUs are alike).
HostProcessor parse_cpuinfo(std::istream& cpuinfo, unsigned threads);

// One line for the bench header: "AMD EPYC (family 25, model 1), 2 threads".
std::string to_string(const HostProcessor& processor);

// Copies a buffer of `bytes` into another, a warm-up and then `runs` times, first on one thread
// and then on std::thread::hardware_concurrency() threads. GB/s count bytes read + written
// (2 * bytes per copy), from the median run. Use buffers well beyond the last-level cache.
HostCeilings measure_host_memcpy(std::uint64_t bytes, int runs);

}  // namespace subdiv::host
