// Byte sizes: the --memory-limit syntax, readable sizes for messages, the default limit.
#pragma once

#include <cstdint>
#include <string>

#include "subdiv/bytes.hpp"

namespace subdiv::host {

// The library's size syntax (subdiv/bytes.hpp), an error naming --memory-limit by default.
inline std::uint64_t parse_size(const std::string& text,
                                const std::string& option = "--memory-limit") {
  return subdiv::parse_size(text, option);
}

// "12.0 MiB", "3.20 GiB", "512 B", as the CLI prints sizes (subdiv::format_size).
inline std::string format_bytes(double bytes) { return subdiv::format_size(bytes); }

// The limit a job gets when --memory-limit is not given: half of the physical memory.
std::uint64_t default_memory_limit();

}  // namespace subdiv::host

namespace subdiv::host {

// The memory limit of a job and where it came from, for messages.
struct MemoryLimit {
  std::uint64_t bytes = 0;
  std::string source;  // "--memory-limit 64M" or "the default: half of the 23.4 GiB of RAM"
};

// From --memory-limit's text, or the default when it is empty.
MemoryLimit resolve_memory_limit(const std::string& option_text);

}  // namespace subdiv::host
