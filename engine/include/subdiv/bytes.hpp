// Byte sizes as people write and read them: "512M" in, "12.0 MiB" out.
#pragma once

#include <cstdint>
#include <string>

namespace subdiv {

// "1048576", "512K", "64M", "1.5G", "2T" (powers of 1024, any case, an optional trailing "B" or
// "iB"). Throws InputError naming `what` (an option or variable) when the text is not such a
// size or is zero.
std::uint64_t parse_size(const std::string& text, const std::string& what);

// "12.0 MiB", "1.0 GiB", "512 B": one decimal, as the library's messages give sizes.
std::string format_bytes(std::uint64_t bytes);

// "3.20 GiB", "12.0 MiB", "512 B": three significant digits, as plans and estimates are printed.
// A double, so that estimates beyond 2^64 print too.
std::string format_size(double bytes);

}  // namespace subdiv
