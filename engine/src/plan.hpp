// The plan of a job: every level's size and layout, and the dispatches ("chunks") that make
// each level, cut so that no binding exceeds the storage-buffer range and no dispatch exceeds
// the workgroup-count limit. It is computed from the scheme, the batch and the limits alone,
// before anything is allocated; the Vulkan backend only carries it out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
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

// The shape of the mask kernel's work (shaders/mask_level.comp). Each invocation makes one
// block of SUBDIV_MASK_BLOCK (16) consecutive outputs m0 .. m0+15 (m0 even) of one curve from a
// window of `load` input points starting at m0/2 - pre, loaded as whole vec4s. So that every
// block is alike, each curve of a level lies in a slot with room around its data:
// - a closed curve's slot holds ghost points, its wrapped points: `ghost_before` before its
//   data and `ghost_after` plus a block after, which the kernel computes as more outputs of
//   the periodic curve (its blocks make m = -ghost_before .. O + ghost_after - 1);
// - an open curve's slot has `open_before` points of slack before its data (its first block
//   starts up to 2A - 1 outputs early) and a block after (its last block's overhang).
// Windows never read outside their curve's slot except an open curve's, which may read a few
// points of the slot before (values no valid output uses); the buffer starts with `lead_in`
// points of slack for the first curve. Curve data starts at positions that keep every window
// and block vec4-aligned.
struct MaskWindow {
  int alignment = 1;     // A = 4 / gcd(dim, 4): points per vec4-aligned step
  int pre = 0;           // (K-1)/2 rounded up to A
  int load = 0;          // pre + BLOCK/2 rounded up to A
  int ghost_before = 0;  // 2 pre: what the next level's first window reads before m = 0
  int ghost_after = 0;   // BLOCK: what the next level's last window reads past the curve
  int open_before = 8;   // >= 2A: an open curve's first block's early outputs
  int lead_in = 16;      // >= A + pre: an open first curve's first window
  int open_base = 0;     // m0 of an open curve's block 0: 2(K-2) - 2A*ceil((K-2)/2A), even, <= K-2
  int open_offset = 0;   // an open curve's data lies this far (mod A) past an aligned position
  bool fast = true;      // K <= SUBDIV_MASK_MAX_FAST_SUPPORT: the unrolled kernel
};
MaskWindow mask_window(int support, int dim);

// One dispatch of a mask level: a run of output blocks. Positions index the level buffers.
struct MaskChunk {
  std::uint32_t block_first = 0, block_count = 0;
  std::uint32_t first_curve = 0, last_curve = 0;  // the curves its blocks belong to
  std::uint64_t in_first = 0, in_count = 0;       // input positions the chunk reads
  std::uint64_t out_first = 0, out_count = 0;     // output positions it writes
};

struct MaskLevelPlan {
  std::vector<std::uint32_t>
      offsets;  // the result's layout: curve c is offsets[c] .. offsets[c+1]-1
  std::vector<std::uint32_t>
      starts;                       // the device layout: curve c's point 0 is at position starts[c]
  std::uint64_t points = 0;         // logical points (the result)
  std::uint64_t device_points = 0;  // positions in the level buffer, slots and ghosts included
  // How this level is made from the previous one (all empty for level 0):
  std::vector<std::int32_t> block_base;  // per curve, m0 of its block 0 (-G closed, open_base open)
  std::vector<std::uint32_t> blocks;     // curve c's output blocks: blocks[c] .. blocks[c+1]-1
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
  bool unrolled = false;              // the unrolled kernel (see unroll_mask_kernel)
};

// Whether a mask job gets the unrolled kernel: for masks short enough (window.fast) when the
// job's outputs over all its levels reach 2^18 points (SUBDIV_UNROLL_FROM overrides that).
// Unrolling pays for itself on large jobs only: on lavapipe, which keeps no compiled code in its
// pipeline cache, every process compiles its pipelines again, and the unrolled one takes over
// 100 ms where the plain one takes a few. The chunks of a streamed job take the whole job's
// choice, so that they compute what it would.
bool unroll_mask_kernel(const MaskWindow& window, std::uint64_t outputs_over_levels);

// Throws InputError for an open curve of the batch too short to be refined `levels` times.
void check_open_curves(const MaskScheme& scheme, const CurveBatch& batch, int levels);

struct IfsChunk {
  std::uint64_t parent_first = 0, parent_count = 0;
};

struct IfsLevelPlan {
  std::uint64_t pieces = 0;         // logical pieces (the result: the first `pieces` of the buffer)
  std::uint64_t device_pieces = 0;  // pieces the level buffer holds: whole groups
  int tuple = 0;       // points per piece in the buffer: r, or for an indexed mesh's last level,
                       // whose "pieces" are those of the level it is made from, their distinct new
                       // points (p, or the two-level scheme's when fused)
  int from = -1;       // the level it is made from: the one before, or two before when fused
  bool stored = true;  // false: the first of a fused pair, never held (the next is made
                       // from the level before it in one dispatch)
  std::vector<IfsChunk> chunks;  // parents of the previous level, in whole groups
};

struct IfsPlan {
  int dim = 2;
  int tuple_size = 3;
  int map_count = 1;
  int row_count = 1;
  // Parents per invocation of the unrolled kernel (ifs_unrolled.comp), chosen so that they
  // fill whole vec4s; 0 when the scheme is too large to unroll (ifs_level.comp).
  int group = 0;
  std::size_t scalar_bytes = 4;
  std::vector<IfsLevelPlan> levels;
  std::vector<std::uint32_t> slots;  // row q's child slots: slots[slots[q] .. slots[q+1]-1]
  std::uint64_t device_bytes = 0;
  bool indexed = false;  // the last level is an indexed mesh (see IndexedPieces)
  // Level fusion: pairs of levels counted from the last (L-1 and L, L-3 and L-2, ...) are made
  // in one dispatch by the two-level scheme (IfsScheme::two_levels), so the level between is
  // never written or read; chunks of a stream pair the same levels when they cover an even
  // number of them (plan_piece_stream sees to it).
  std::optional<IfsScheme> two_levels;
};

// Both throw InputError for a batch the scheme cannot refine (an open curve too short) and
// CapacityError, with the bytes needed, for a job beyond the limits.
MaskPlan plan_mask(const MaskScheme& scheme, const CurveBatch& batch, int levels,
                   Precision precision, const PlanLimits& limits);
// The scheme's two-level scheme when it could fit the unrolled kernel (m^2 r slots at most),
// for plan_ifs to fuse pairs of levels; SUBDIV_FUSE_IFS=0 turns fusion off (for comparisons).
std::optional<IfsScheme> fusable_two_levels(const IfsScheme& scheme);
// With `two_levels` (the scheme's IfsScheme::two_levels()), levels are fused in pairs where
// both schemes fit the unrolled kernel.
IfsPlan plan_ifs(const IfsScheme& scheme, const PieceBatch& batch, int levels, Precision precision,
                 const PlanLimits& limits, bool indexed = false,
                 const IfsScheme* two_levels = nullptr);

// "1.5 GiB", "12.0 MiB", "512 B".
std::string format_bytes(std::uint64_t bytes);

}  // namespace subdiv
