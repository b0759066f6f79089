// subdiv devices: every Vulkan device with the facts the planner uses.
#include <cstdio>

#include "commands/commands.hpp"
#include "inputs/sizes.hpp"
#include "subdiv/device.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

std::string bytes_text(std::uint64_t bytes) {
  return format_bytes(static_cast<double>(bytes)) + " (" + std::to_string(bytes) + " bytes)";
}

}  // namespace

int run_devices(std::FILE* out) {
  std::vector<DeviceInfo> devices;
  try {
    devices = list_devices();
  } catch (const DeviceError& e) {
    throw DeviceError(std::string("no Vulkan devices found: ") + e.what());
  }
  for (const DeviceInfo& d : devices) {
    std::fprintf(out, "device %d: %s\n", d.index, d.name.c_str());
    std::fprintf(out, "  type:                     %s\n", d.type.c_str());
    std::fprintf(out, "  driver:                   %s\n", d.driver.c_str());
    std::fprintf(out, "  api version:              %s\n", d.api_version.c_str());
    std::fprintf(out, "  float64:                  %s\n", d.float64 ? "yes" : "no");
    std::fprintf(out, "  int64:                    %s\n", d.int64 ? "yes" : "no");
    std::fprintf(out, "  host-visible memory:      %s\n", d.host_visible ? "yes" : "no");
    std::fprintf(out, "  subgroup size:            %u\n", d.subgroup_size);
    std::fprintf(out, "  max storage buffer range: %s\n",
                 bytes_text(d.max_storage_buffer_range).c_str());
    std::fprintf(
        out, "  texel input:              %s\n",
        d.texel_input
            ? ("yes, up to " + bytes_text(d.max_texel_buffer_elements * 16) + " a binding").c_str()
            : "no");
    std::fprintf(out, "  max workgroup count x:    %u\n", d.max_workgroup_count_x);
    std::fprintf(out, "  max workgroup size x:     %u\n", d.max_workgroup_size_x);
    std::fprintf(out, "  max allocation:           %s\n",
                 bytes_text(d.max_allocation_size).c_str());
    std::fprintf(out, "  device memory:            %s\n", bytes_text(d.device_memory).c_str());
    if (d.timestamp_period_ns > 0)
      std::fprintf(out, "  timestamps:               %g ns per tick\n", d.timestamp_period_ns);
    else
      std::fprintf(out, "  timestamps:               none\n");
  }
  // Which one a job would run on (honours SUBDIV_DEVICE).
  const DeviceSelection selection = DeviceSelector().select();
  if (selection.chosen)
    std::fprintf(out, "default: device %d (%s)\n", selection.chosen->index,
                 selection.chosen->name.c_str());
  else
    std::fprintf(out, "default: none (%s)\n", selection.explain().c_str());
  return 0;
}

}  // namespace subdiv::host
