#include "read_text.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "subdiv/error.hpp"

namespace subdiv::host {

std::string read_text_file(const std::filesystem::path& path, const std::string& what) {
  const auto fail = [&](const std::string& reason) {
    return InputError(path.string() + ": cannot read " + what + ": " + reason);
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw fail("it is a folder");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) throw fail(std::strerror(errno));
  std::string text;
  char buffer[65536];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) text.append(buffer, n);
  if (std::ferror(file.get())) throw fail(std::strerror(errno));
  return text;
}

}  // namespace subdiv::host
