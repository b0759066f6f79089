#include "inputs/sizes.hpp"

#include <unistd.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv::host {

std::uint64_t parse_size(const std::string& text, const std::string& option) {
  const auto bad = [&] {
    return InputError(option + ": expected a size such as 1048576, 512K, 64M or 2G (powers of " +
                      "1024), got '" + text + "'");
  };
  double value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  const auto [next, error] = std::from_chars(begin, end, value);
  if (error != std::errc() || next == begin || !std::isfinite(value) || value <= 0) throw bad();
  std::string suffix(next, end);
  for (char& ch : suffix) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (suffix.size() >= 2 && suffix.substr(suffix.size() - 2) == "IB")
    suffix.resize(suffix.size() - 2);
  else if (suffix.size() >= 2 && suffix.back() == 'B')
    suffix.pop_back();
  double scale = 1;
  if (suffix.empty() || suffix == "B") {
    scale = 1;
  } else if (suffix == "K") {
    scale = 1024.0;
  } else if (suffix == "M") {
    scale = 1024.0 * 1024;
  } else if (suffix == "G") {
    scale = 1024.0 * 1024 * 1024;
  } else if (suffix == "T") {
    scale = 1024.0 * 1024 * 1024 * 1024;
  } else {
    throw bad();
  }
  const double bytes = std::floor(value * scale);
  if (bytes < 1 || bytes >= 0x1p64) throw bad();  // 2^64: the first size a uint64 cannot hold
  return saturating_u64(bytes);
}

std::string format_bytes(double bytes) {
  static const char* const units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int unit = 0;
  double value = bytes;
  while (value >= 1024 && unit < 6) {
    value /= 1024;
    ++unit;
  }
  char buffer[64];
  if (unit == 0)
    std::snprintf(buffer, sizeof buffer, "%.0f B", value);
  else if (value >= 1024)
    std::snprintf(buffer, sizeof buffer, "%.3g %s", value, units[unit]);
  else
    std::snprintf(buffer, sizeof buffer, "%.*f %s", value < 10 ? 2 : 1, value, units[unit]);
  return buffer;
}

std::uint64_t default_memory_limit() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return std::uint64_t{4} << 30;  // unknown: 4 GiB
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page_size) / 2;
}

}  // namespace subdiv::host

namespace subdiv::host {

MemoryLimit resolve_memory_limit(const std::string& option_text) {
  MemoryLimit limit;
  if (!option_text.empty()) {
    limit.bytes = parse_size(option_text);
    limit.source = "--memory-limit " + option_text;
  } else {
    limit.bytes = default_memory_limit();
    limit.source = "the default, half of the RAM; set it with --memory-limit";
  }
  return limit;
}

}  // namespace subdiv::host
