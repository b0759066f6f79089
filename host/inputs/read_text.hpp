// Reading a whole input file, with a one-line error that says why it could not be read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace subdiv::host {

// The most a text input (a spec, a points file) may hold. Files, pipes and devices are read up
// to it and no further, so that an endless input (/dev/zero) is refused instead of filling the
// memory; bigger data belongs in .npy files.
inline constexpr std::uint64_t kMaxTextBytes = std::uint64_t{256} << 20;

// The file's bytes, read as a stream (so FIFOs and process substitutions work). Throws
// InputError "PATH: cannot read WHAT: REASON" when it cannot be read or holds more than
// `max_bytes`.
std::string read_text_file(const std::filesystem::path& path, const std::string& what,
                           std::uint64_t max_bytes = kMaxTextBytes);

}  // namespace subdiv::host
