// Device choice as a small builder: every device not chosen is reported with its reason.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <string>

#include "settings.hpp"
#include "subdiv/device.hpp"
#include "vulkan/context.hpp"

namespace subdiv {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool is_index(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Lower is better: discrete GPUs first, CPU devices such as lavapipe last.
int type_rank(const std::string& type) {
  if (type == "discrete") return 0;
  if (type == "integrated") return 1;
  if (type == "virtual") return 2;
  if (type == "cpu") return 3;
  return 4;
}

}  // namespace

std::string DeviceSelection::explain() const {
  if (chosen) return "chose device " + std::to_string(chosen->index) + ": " + chosen->name;
  std::string text = "no suitable Vulkan device";
  for (std::size_t i = 0; i < rejected.size(); ++i) {
    text += i == 0 ? ": " : "; ";
    text += std::to_string(rejected[i].device.index) + " '" + rejected[i].device.name + "' (" +
            rejected[i].reason + ")";
  }
  return text;
}

DeviceSelector& DeviceSelector::prefer(std::string index_or_name) {
  wanted_ = std::move(index_or_name);
  return *this;
}

DeviceSelector& DeviceSelector::require_float64(bool required) {
  float64_ = required;
  return *this;
}

DeviceSelection DeviceSelector::choose(const std::vector<DeviceInfo>& devices) const {
  std::string wanted = wanted_;
  if (wanted.empty()) wanted = device_from_environment();

  DeviceSelection selection;
  std::vector<DeviceInfo> candidates;
  for (const DeviceInfo& d : devices) {
    std::string reason;
    if (is_index(wanted) && std::to_string(d.index) != wanted)
      reason = "not device " + wanted;
    else if (!wanted.empty() && !is_index(wanted) &&
             lower(d.name).find(lower(wanted)) == std::string::npos)
      reason = "name does not contain '" + wanted + "'";
    else if (!d.compute)
      reason = "no compute queue";
    else if (float64_ && !d.float64)
      reason = "no shaderFloat64";
    if (reason.empty())
      candidates.push_back(d);
    else
      selection.rejected.push_back({d, reason});
  }
  if (is_index(wanted) && std::stoull(wanted) >= devices.size() && selection.rejected.empty())
    return selection;
  auto best = std::min_element(candidates.begin(), candidates.end(),
                               [](const DeviceInfo& a, const DeviceInfo& b) {
                                 return type_rank(a.type) < type_rank(b.type);
                               });
  if (best != candidates.end()) {
    selection.chosen = *best;
    for (const DeviceInfo& d : candidates)
      if (d.index != best->index) selection.rejected.push_back({d, "a better device was chosen"});
  }
  return selection;
}

DeviceSelection DeviceSelector::select() const { return choose(list_devices()); }

std::vector<DeviceInfo> list_devices() {
  vk::Instance instance = vk::make_plain_instance();
  std::vector<DeviceInfo> infos;
  const auto devices = vk::physical_devices(instance.get());
  for (std::size_t i = 0; i < devices.size(); ++i)
    infos.push_back(vk::describe(devices[i], static_cast<int>(i)));
  return infos;
}

}  // namespace subdiv
