#include "cli/host_settings.hpp"

#include <cstdlib>
#include <string>

namespace subdiv::host {

HostSettings HostSettings::from_environment() {
  HostSettings settings;
  if (const char* env = std::getenv("SUBDIV_NAMED_TEMP"))
    settings.named_temp = std::string(env) == "1";
  if (const char* env = std::getenv("SUBDIV_PROGRESS_AFTER"))
    settings.progress_after_s = std::atof(env);
  return settings;
}

}  // namespace subdiv::host
