// Every environment variable the library reads, read in one place when a Refiner is made and
// passed down from there (docs/settings.md lists them). Nothing below the Refiner reads the
// environment.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace subdiv {

struct Settings {
  // SUBDIV_VALIDATION=1 (or =sync): every Refiner of the process validated, so that whole
  // programs (the CLI in its tests) run under the Khronos layer.
  bool validation = false;
  bool sync_validation = false;
  std::string device;          // SUBDIV_DEVICE: a device index or name substring
  bool force_staging = false;  // SUBDIV_FORCE_STAGING=1: staging even on host-visible memory

  // Device limits lowered (never raised), so that tests force every split on small jobs:
  // SUBDIV_MAX_STORAGE_RANGE, SUBDIV_MAX_WORKGROUP_COUNT, SUBDIV_MAX_ALLOCATION,
  // SUBDIV_DEVICE_MEMORY (sizes such as 64K, 512M).
  std::optional<std::uint64_t> max_storage_range, max_workgroup_count, max_allocation,
      device_memory;

  // Kernel choices forced, for comparisons and for tests that cover every variant (unset: the
  // backend's policy decides).
  std::optional<bool> words64;               // SUBDIV_WORDS64=0|1
  std::optional<bool> texel_input;           // SUBDIV_TEXEL_INPUT=0 turns texel reads off
  std::optional<bool> fuse_masks;            // SUBDIV_FUSE_MASKS=0|1
  std::optional<bool> fuse_ifs;              // SUBDIV_FUSE_IFS=0|1
  std::optional<int> fuse_levels;            // SUBDIV_FUSE_LEVELS=n: at most n mask levels fused
  std::optional<std::uint64_t> unroll_from;  // SUBDIV_UNROLL_FROM: outputs for the unrolled mask
  // SUBDIV_TUNE: 0 ignores wisdom (the built-in defaults); 1 measures it on first use where
  // none is kept for the device; unset: wisdom where kept, else the defaults.
  std::optional<bool> tune;

  // Where subdiv keeps its pipeline cache: $XDG_CACHE_HOME/subdiv, else $HOME/.cache/subdiv.
  std::string cache_dir;
  // Where Mesa keeps its shader cache, as Mesa finds it (MESA_SHADER_CACHE_DIR,
  // MESA_GLSL_CACHE_DIR, XDG_CACHE_HOME): the variable that named it, and its value; empty
  // when none is set (Mesa then uses the home folder of the password database).
  std::string mesa_cache_variable, mesa_cache_base;
  bool mesa_cache_disabled = false;  // MESA_SHADER_CACHE_DISABLE (Mesa's boolean)

  // Reads the variables above; throws InputError naming a variable whose value is not valid.
  static Settings from_environment();
};

// SUBDIV_DEVICE alone, for a DeviceSelector used on its own ("" when unset).
std::string device_from_environment();

}  // namespace subdiv
