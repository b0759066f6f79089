#include "settings.hpp"

#include <strings.h>

#include <algorithm>
#include <cstdlib>

#include "subdiv/bytes.hpp"

namespace subdiv {

namespace {

const char* variable(const char* name) { return std::getenv(name); }

bool equals(const char* value, const char* text) { return value && std::string(value) == text; }

// A 0/1 switch: "0" and "1" force it off and on; unset or anything else leaves the default.
std::optional<bool> switch_value(const char* name) {
  const char* value = variable(name);
  if (equals(value, "0")) return false;
  if (equals(value, "1")) return true;
  return std::nullopt;
}

std::optional<std::uint64_t> size_value(const char* name) {
  if (const char* text = variable(name)) return parse_size(text, name);
  return std::nullopt;
}

// Mesa's booleans (util/u_debug.c): 1, y, yes, t, true in any case; anything else is false.
bool mesa_true(const char* name) {
  const char* value = variable(name);
  if (!value) return false;
  for (const char* yes : {"1", "y", "yes", "t", "true"})
    if (::strcasecmp(value, yes) == 0) return true;
  return false;
}

}  // namespace

std::string device_from_environment() {
  const char* device = variable("SUBDIV_DEVICE");
  return device ? device : "";
}

Settings Settings::from_environment() {
  Settings s;
  const char* validation = variable("SUBDIV_VALIDATION");
  s.validation = equals(validation, "1") || equals(validation, "sync");
  s.sync_validation = equals(validation, "sync");
  s.device = device_from_environment();
  s.force_staging = equals(variable("SUBDIV_FORCE_STAGING"), "1");

  s.max_storage_range = size_value("SUBDIV_MAX_STORAGE_RANGE");
  s.max_workgroup_count = size_value("SUBDIV_MAX_WORKGROUP_COUNT");
  s.max_allocation = size_value("SUBDIV_MAX_ALLOCATION");
  s.device_memory = size_value("SUBDIV_DEVICE_MEMORY");

  // Any non-empty value but "0" turns 64-bit words on (they still need shaderInt64).
  if (const char* words = variable("SUBDIV_WORDS64"); words && *words)
    s.words64 = std::string(words) != "0";
  if (equals(variable("SUBDIV_TEXEL_INPUT"), "0")) s.texel_input = false;
  s.fuse_masks = switch_value("SUBDIV_FUSE_MASKS");
  s.fuse_ifs = switch_value("SUBDIV_FUSE_IFS");
  if (const char* levels = variable("SUBDIV_FUSE_LEVELS"))
    s.fuse_levels = std::clamp(std::atoi(levels), 1, 4);
  s.tune = switch_value("SUBDIV_TUNE");
  if (const char* from = variable("SUBDIV_UNROLL_FROM"))
    s.unroll_from = std::strtoull(from, nullptr, 10);

  if (const char* xdg = variable("XDG_CACHE_HOME"); xdg && *xdg)
    s.cache_dir = std::string(xdg) + "/subdiv";
  else if (const char* home = variable("HOME"); home && *home)
    s.cache_dir = std::string(home) + "/.cache/subdiv";

  s.mesa_cache_disabled =
      mesa_true("MESA_SHADER_CACHE_DISABLE") || mesa_true("MESA_GLSL_CACHE_DISABLE");
  for (const char* name : {"MESA_SHADER_CACHE_DIR", "MESA_GLSL_CACHE_DIR", "XDG_CACHE_HOME"})
    if (const char* base = variable(name)) {
      s.mesa_cache_variable = name;
      s.mesa_cache_base = base;
      break;
    }
  return s;
}

}  // namespace subdiv
