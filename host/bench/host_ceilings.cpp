#include "bench/host_ceilings.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace subdiv::host {

namespace {

// A byte of every copy is read back into it, so that no copy can be optimised away.
volatile unsigned char sink = 0;

// One copy of src into dst on `threads` threads; returns its wall time in ms.
double timed_copy(unsigned char* dst, const unsigned char* src, std::uint64_t bytes,
                  unsigned threads) {
  const auto start = std::chrono::steady_clock::now();
  if (threads <= 1) {
    std::memcpy(dst, src, bytes);
  } else {
    const std::uint64_t slice = (bytes / threads + 63) / 64 * 64;
    std::vector<std::thread> workers;
    workers.reserve(threads);
    for (unsigned t = 0; t < threads; ++t) {
      const std::uint64_t first = std::min<std::uint64_t>(bytes, t * slice);
      const std::uint64_t count = std::min<std::uint64_t>(bytes - first, slice);
      workers.emplace_back([=] { std::memcpy(dst + first, src + first, count); });
    }
    for (std::thread& w : workers) w.join();
  }
  const auto stop = std::chrono::steady_clock::now();
  return std::chrono::duration<double, std::milli>(stop - start).count();
}

double median_gbps(unsigned char* dst, const unsigned char* src, std::uint64_t bytes, int runs,
                   unsigned threads) {
  timed_copy(dst, src, bytes, threads);  // warm-up
  std::vector<double> ms;
  for (int i = 0; i < runs; ++i) {
    ms.push_back(timed_copy(dst, src, bytes, threads));
    sink = dst[(bytes / 2 + static_cast<std::uint64_t>(i)) % bytes];  // the copy is used
  }
  std::sort(ms.begin(), ms.end());
  const double median = ms[ms.size() / 2];
  return 2.0 * static_cast<double>(bytes) / (median * 1e6);
}

}  // namespace

HostProcessor describe_host_processor() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  return parse_cpuinfo(cpuinfo, std::max(1u, std::thread::hardware_concurrency()));
}

HostProcessor parse_cpuinfo(std::istream& cpuinfo, unsigned threads) {
  HostProcessor p;
  p.threads = threads;
  std::string line;
  while (std::getline(cpuinfo, line) && !line.empty()) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    std::string value = line.substr(colon + 1);
    value.erase(0, value.find_first_not_of(" \t"));
    try {
      if (key == "model name" && !value.empty()) p.name = value;
      if (key == "cpu family") p.family = std::stoi(value);
      if (key == "model") p.model = std::stoi(value);
    } catch (const std::exception&) {  // an odd field keeps its default
    }
  }
  return p;
}

std::string to_string(const HostProcessor& p) {
  std::string s = p.name;
  if (p.family >= 0 && p.model >= 0)
    s += " (family " + std::to_string(p.family) + ", model " + std::to_string(p.model) + ")";
  return s + ", " + std::to_string(p.threads) + (p.threads == 1 ? " thread" : " threads");
}

HostCeilings measure_host_memcpy(std::uint64_t bytes, int runs) {
  HostCeilings result;
  result.bytes = bytes = std::max<std::uint64_t>(bytes, 64);
  result.threads = std::max(1u, std::thread::hardware_concurrency());
  runs = std::max(runs, 1);
  auto src = std::make_unique_for_overwrite<unsigned char[]>(bytes);
  auto dst = std::make_unique_for_overwrite<unsigned char[]>(bytes);
  std::memset(src.get(), 0x5a, bytes);  // first touch of every page, outside the timing
  std::memset(dst.get(), 0, bytes);
  result.memcpy_gbps = median_gbps(dst.get(), src.get(), bytes, runs, 1);
  result.memcpy_all_cores_gbps = median_gbps(dst.get(), src.get(), bytes, runs, result.threads);
  return result;
}

}  // namespace subdiv::host
