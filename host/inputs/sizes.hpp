// Byte sizes: the --memory-limit syntax, readable sizes for messages, the default limit.
#pragma once

#include <cstdint>
#include <string>

namespace subdiv::host {

// "1048576", "512K", "64M", "1.5G", "2T" (powers of 1024; an optional trailing "B" or "iB").
// Throws InputError naming `option` when the text is not such a size or is zero.
std::uint64_t parse_size(const std::string& text, const std::string& option = "--memory-limit");

// "12.0 MiB", "3.20 GiB", "512 B": for messages. Takes a double so that estimates beyond 2^64
// can still be printed.
std::string format_bytes(double bytes);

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
