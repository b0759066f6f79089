#include "inputs/sizes.hpp"

#include <unistd.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv::host {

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
