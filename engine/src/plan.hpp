// The plan of a job: every level's size and layout, and the dispatches ("chunks") that make
// each level, cut so that no binding exceeds the storage-buffer range and no dispatch exceeds
// the workgroup-count limit. It is computed from the scheme, the batch and the limits alone,
// before anything is allocated; the Vulkan backend only carries it out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "subdiv/device.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv {

// The device limits the planner respects. from_device() lowers them by the environment
// overrides SUBDIV_MAX_STORAGE_RANGE, SUBDIV_MAX_WORKGROUP_COUNT, SUBDIV_MAX_ALLOCATION and
// SUBDIV_DEVICE_MEMORY (bytes, K/M/G suffixes allowed), which let tests exercise every split.
struct PlanLimits {
  std::uint64_t max_binding_bytes = 128u << 20;
  std::uint32_t max_groups = 65535;
  std::uint32_t local_size = 256;
  std::uint64_t binding_alignment = 16;
  std::uint64_t max_allocation = std::uint64_t{2} << 30;
  std::uint64_t memory = std::uint64_t{2} << 30;  // what the job may hold in all

  static PlanLimits from_device(const DeviceInfo& device);
};

// Parses "512M", "4G", "1048576" (K, M, G are powers of 1024); throws InputError naming `what`.
std::uint64_t parse_size(const std::string& text, const std::string& what);

// The shape of the mask kernel's work (shaders/mask_level.comp): each invocation makes one
// block of SUBDIV_MASK_BLOCK (8) outputs of one curve from a window of input points that starts
// `pre` points before i0/2 and holds `load` points. Curves start at device positions that are
// multiples of `alignment` points, so that windows and blocks are whole vec4s.
struct MaskWindow {
  int alignment = 1;  // 4 / gcd(dim, 4) points
  int pre = 0;        // ceil((K-1)/2) rounded up to the alignment: the closed wrap's reach
  int load = 0;       // pre + (K+5)/2 + 1 rounded up to the alignment
  bool fast = true;   // K <= SUBDIV_MASK_MAX_FAST_SUPPORT
};
MaskWindow mask_window(int support, int dim);

// One dispatch of a mask level: a run of output blocks. Point indices are device positions.
struct MaskChunk {
  std::uint32_t block_first = 0, block_count = 0;
  std::uint32_t groups_at = 0;  // this chunk's entries in MaskLevelPlan::group_curves
  std::uint64_t in_first = 0, in_count = 0;      // input points of the main binding
  std::uint64_t tail_first = 0, tail_count = 0;  // input points of the tail binding (closed wrap)
  std::uint64_t out_first = 0, out_count = 0;    // output points the chunk writes
};

struct MaskLevelPlan {
  std::vector<std::uint32_t> offsets;  // the result's layout: curve c is offsets[c] .. offsets[c+1]-1
  std::vector<std::uint32_t> starts;   // the device layout: curve c begins at point starts[c]
  std::uint64_t points = 0;            // logical points (the result)
  std::uint64_t device_points = 0;     // with the alignment gaps between curves
  // How this level is made from the previous one (all empty for level 0):
  std::vector<std::uint32_t> blocks;        // curve c's output blocks: blocks[c] .. blocks[c+1]-1
  std::vector<std::uint32_t> group_curves;  // per dispatch group its first curve, + a sentinel per chunk
  std::vector<MaskChunk> chunks;

  std::uint32_t count(std::size_t c) const { return offsets[c + 1] - offsets[c]; }
};

struct MaskPlan {
  int dim = 2;
  int support = 0;
  MaskWindow window;
  std::size_t scalar_bytes = 4;
  std::vector<MaskLevelPlan> levels;  // levels[0] is the input
  std::vector<std::uint32_t> closed;  // one flag per curve
  std::uint64_t table_entries = 0;    // the largest level table, in uints (see backend.cpp)
  std::uint64_t device_bytes = 0;     // everything the job allocates on the device
};

struct IfsChunk {
  std::uint64_t parent_first = 0, parent_count = 0;
};

struct IfsLevelPlan {
  std::uint64_t pieces = 0;
  std::vector<IfsChunk> chunks;
};

struct IfsPlan {
  int dim = 2;
  int tuple_size = 3;
  int map_count = 1;
  int row_count = 1;
  std::size_t scalar_bytes = 4;
  std::vector<IfsLevelPlan> levels;
  std::vector<std::uint32_t> slots;  // row q's child slots: slots[slots[q] .. slots[q+1]-1]
  std::uint64_t device_bytes = 0;
};

// Both throw InputError for a batch the scheme cannot refine (an open curve too short) and
// CapacityError, with the bytes needed, for a job beyond the limits.
MaskPlan plan_mask(const MaskScheme& scheme, const CurveBatch& batch, int levels,
                   Precision precision, const PlanLimits& limits);
IfsPlan plan_ifs(const IfsScheme& scheme, const PieceBatch& batch, int levels,
                 Precision precision, const PlanLimits& limits);

// "1.5 GiB", "12.0 MiB", "512 B".
std::string format_bytes(std::uint64_t bytes);

}  // namespace subdiv
