#include "vulkan/wisdom.hpp"

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "subdiv/error.hpp"

namespace subdiv::vk {

namespace {

std::string trim(const std::string& text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  return text.substr(begin, end - begin);
}

// One line of a key = value file: no newline inside a value.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

}  // namespace

std::string host_processor() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, name, family, model;
  while (std::getline(cpuinfo, line) && !line.empty()) {  // the first processor's block
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = trim(line.substr(0, colon)), value = trim(line.substr(colon + 1));
    if (key == "model name") name = value;
    if (key == "cpu family") family = value;
    if (key == "model") model = value;
  }
  if (name.empty()) name = "unknown processor";
  return family.empty() ? name : name + " (family " + family + ", model " + model + ")";
}

std::string wisdom_path(const std::string& cache_dir, const DeviceInfo& device) {
  // One file a device, driver and host: a hash of the three keeps the name short and safe.
  const std::size_t key =
      std::hash<std::string>{}(device.name + '\n' + device.driver + '\n' + host_processor());
  char name[48];
  std::snprintf(name, sizeof name, "wisdom-%016zx.txt", key);
  return (std::filesystem::path(cache_dir) / name).string();
}

std::optional<Wisdom> load_wisdom(const std::string& cache_dir, const DeviceInfo& device) {
  if (cache_dir.empty()) return std::nullopt;
  std::ifstream in(wisdom_path(cache_dir, device));
  if (!in) return std::nullopt;
  std::map<std::string, std::string> fields;
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t eq = line.find('=');
    if (line.empty() || line[0] == '#' || eq == std::string::npos) continue;
    fields[trim(line.substr(0, eq))] = trim(line.substr(eq + 1));
  }
  Wisdom w;
  w.device = fields["device"];
  w.driver = fields["driver"];
  w.host = fields["host"];
  // Wisdom of another device, driver or host (a hash collision, a driver upgrade) is none.
  if (w.device != trim(device.name) || w.driver != trim(one_line(device.driver)) ||
      w.host != host_processor())
    return std::nullopt;
  const auto flag = [&](const char* key, bool& value) {
    if (fields[key] != "0" && fields[key] != "1") return false;
    value = fields[key] == "1";
    return true;
  };
  if (!flag("words64", w.words64) || !flag("texel_input", w.texel_input)) return std::nullopt;
  w.measured = fields["measured"];
  const auto size = [&](const char* key, std::optional<std::uint64_t>& value) {
    const std::string& text = fields[key];
    if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return;
    value = std::strtoull(text.c_str(), nullptr, 10);
  };
  size("unroll_from", w.unroll_from);
  size("fuse_masks_from", w.fuse_masks_from);
  return w;
}

void save_wisdom(const std::string& cache_dir, const Wisdom& wisdom, const DeviceInfo& device) {
  const std::string path = wisdom_path(cache_dir, device);
  std::error_code error;
  std::filesystem::create_directories(cache_dir, error);
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary);
    out << "# subdiv wisdom: the kernel variants `subdiv tune` measured fastest here\n"
        << "device = " << trim(device.name) << "\n"
        << "driver = " << trim(one_line(device.driver)) << "\n"
        << "host = " << host_processor() << "\n"
        << "words64 = " << (wisdom.words64 ? 1 : 0) << "\n"
        << "texel_input = " << (wisdom.texel_input ? 1 : 0) << "\n"
        << "measured = " << one_line(wisdom.measured) << "\n";
    if (wisdom.unroll_from) out << "unroll_from = " << *wisdom.unroll_from << "\n";
    if (wisdom.fuse_masks_from) out << "fuse_masks_from = " << *wisdom.fuse_masks_from << "\n";
    if (!out.flush()) throw DeviceError("wisdom: cannot write " + temporary);
  }
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw DeviceError("wisdom: cannot write " + path);
  }
}

}  // namespace subdiv::vk
