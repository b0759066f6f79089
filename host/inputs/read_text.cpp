#include "inputs/read_text.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "inputs/sizes.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

std::string read_text_file(const std::filesystem::path& path, const std::string& what,
                           std::uint64_t max_bytes) {
  const auto fail = [&](const std::string& reason) {
    return InputError(path.string() + ": cannot read " + what + ": " + reason);
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw fail("it is a folder");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) throw fail(std::strerror(errno));
  const auto too_big = [&] {
    return fail("it holds more than " + format_bytes(static_cast<double>(max_bytes)) +
                ", the most a text input may hold (give big data in .npy files)");
  };
  std::string text;
  // A regular file says its size: refused without reading, or read into one allocation.
  // Pipes and devices say nothing and are read as streams, up to the bound.
  struct stat info {};
  if (::fstat(::fileno(file.get()), &info) == 0 && S_ISREG(info.st_mode)) {
    if (static_cast<std::uint64_t>(info.st_size) > max_bytes) throw too_big();
    text.reserve(static_cast<std::size_t>(info.st_size));
  }
  char buffer[65536];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) {
    if (n > max_bytes - text.size()) throw too_big();
    text.append(buffer, n);
  }
  if (std::ferror(file.get())) throw fail(std::strerror(errno));
  return text;
}

}  // namespace subdiv::host
