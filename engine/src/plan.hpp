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

// One dispatch of a mask level. Point indices are global within their level.
struct MaskChunk {
  std::uint32_t item_first = 0, item_count = 0;  // curves touched
  std::uint64_t out_first = 0, out_count = 0;    // output points written
  std::uint64_t in_first = 0, in_count = 0;      // input points of the main input binding
  std::uint64_t tail_first = 0, tail_count = 0;  // input points of the tail binding (closed wrap)
};

struct MaskLevelPlan {
  std::vector<std::uint32_t> offsets;  // curve c is points offsets[c] .. offsets[c+1]-1
  std::uint64_t points = 0;
  std::vector<MaskChunk> chunks;  // the dispatches that make this level (none for level 0)
};

struct MaskPlan {
  int dim = 2;
  int support = 0;
  std::size_t scalar_bytes = 4;
  std::vector<MaskLevelPlan> levels;  // levels[0] is the input
  std::vector<std::uint32_t> closed;  // one flag per curve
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
