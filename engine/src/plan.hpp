// The plan of a job: every level's size and layout, and the dispatches that make
// each level, cut so that no binding exceeds the storage-buffer range and no dispatch exceeds
// the workgroup-count limit. It is computed from the scheme, the batch and the limits alone,
// before anything is allocated; the Vulkan backend only carries it out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "kernel_params.h"
#include "kernel_policy.hpp"
#include "refusal.hpp"
#include "settings.hpp"
#include "subdiv/bytes.hpp"
#include "subdiv/device.hpp"
#include "subdiv/geometry.hpp"
#include "subdiv/scheme.hpp"
#include "subdiv/types.hpp"

namespace subdiv {

// The device limits the planner respects.
struct PlanLimits {
  std::uint64_t max_binding_bytes = 128u << 20;
  std::uint32_t max_groups = 65535;
  std::uint32_t local_size = 256;
  std::uint64_t binding_alignment = 16;
  std::uint64_t max_allocation = std::uint64_t{2} << 30;
  std::uint64_t memory = std::uint64_t{2} << 30;  // what the job may hold in all

  // `texel_input`: the level read is bound as a uniform texel buffer too, so its limits apply.
  static PlanLimits from_device(const DeviceInfo& device, bool texel_input = false);
  // No limit but `memory`: what the CPU reference plans with, for the same size checks.
  static PlanLimits unlimited(std::uint64_t memory = ~std::uint64_t{0} >> 2);
  // These limits lowered (never raised) by the settings' overrides, with which tests force
  // every split on small jobs.
  PlanLimits lowered(const Settings& settings) const;
};

// One step of the mask kernel (shaders/mask_level.comp): b_m = sum_n c_{m-An} a_n, g levels in
// one dispatch: one level (g = 1, A = 2, c the scheme's mask) or fused levels (A = 2^g, c the
// mask of g levels, MaskScheme::multi_level_mask), whose levels between are never written or
// read. Each invocation makes one block of `block` consecutive outputs m0 .. m0+block-1 (m0 a
// multiple of A) of one curve from a window of `load` input points starting at m0/A - pre,
// loaded as whole vec4s.
struct MaskStep {
  int levels = 1;                 // g
  int arity = 2;                  // A = 2^g
  int block = SUBDIV_MASK_BLOCK;  // max(min_block, A * alignment): whole vec4 windows
  std::vector<double> mask;       // c_0 .. c_{K-1}
  int pre = 0;                    // (K-1)/A rounded up to the alignment
  int load = 0;                   // pre + block/A rounded up to the alignment

  int support() const { return static_cast<int>(mask.size()); }  // K
  // An open curve of N points becomes one of A*N - shrink, its output 0 being m = shrink.
  int shrink() const { return support() - arity; }
};
// The fewest outputs a block makes at `dim` coordinates: SUBDIV_MASK_BLOCK, half that in 4-D, so
// that a block of 2-D or 4-D float32 points is 128 bytes.
int min_mask_block(int dim);
// The fewest outputs a block of the one-level step makes: min_mask_block, or half as many again
// (192 bytes) for float32 masks of 7 to 10 taps in 2-D and 4-D.
int one_level_block(int support, int dim, Precision precision);
// The step that makes `levels` levels of `scheme` at once, for points of `dim` coordinates, in
// blocks of at least `min_block` outputs (min_mask_block(dim) when not given).
MaskStep mask_step(const MaskScheme& scheme, int levels, int dim, int min_block = 0);

// Where each curve of a level lies, so that every block is alike: no block needs a bounds
// check, a modulo or a partial store. Curves lie in slots, back to back:
// - level 0 holds the data, and a closed curve's ghost points around it: its wrapped points,
//   `ghost_before` before its data and `ghost_after` after it;
// - a level made by a step holds each curve's blocks: a closed curve's make its ghosts too, as
//   more outputs of the periodic curve (m = -ghost_before .. O + ghost_after - 1), an open
//   curve's first block starts up to arity * alignment outputs before its output 0 (early
//   outputs) and its last block may end past its last output (overhang).
// A window may read past its curve's slot, into its neighbours' slots or the slack at the
// buffer's ends (`lead_in` before the first curve, `read_after` after the last), but only
// outputs outside the result (early outputs, overhang, or a closed curve's outputs past the
// ghosts it needs) use what it reads there: the result depends on the curve's own data
// alone. A closed curve's ghosts serve the widest of the job's steps. Closed curves' data
// starts vec4-aligned, open curves' where their first block's window and outputs are
// (MaskLevelPlan::open_offset); every block of a level made by a step starts on a 64-byte line.
struct MaskWindow {
  int alignment = 1;              // 4 / gcd(dim, 4): points per vec4-aligned step
  int block = SUBDIV_MASK_BLOCK;  // the longest block of the job's steps
  int ghost_before = 0;  // 2 max(pre), a multiple of A*alignment: the next window's reach back
  int ghost_after = 0;   // block: how far past a closed curve the next level's outputs need
  int lead_in = 16;      // >= alignment + max(pre): the first curve's first window's reach back
  int read_after = 8;    // max(load): how far the last curve's last window reads past its slot
};
MaskWindow mask_window(const std::vector<MaskStep>& steps, int dim);
// The ghost points level 0 (the input, which the upload writes) keeps before and after a
// curve's data: a closed curve's wrapped points; none for an open curve.
int input_room_before(const MaskWindow& w, bool closed);
int input_room_after(const MaskWindow& w, bool closed);

// One dispatch of a mask level: a run of output blocks. Positions index the level buffers.
struct MaskDispatch {
  std::uint32_t block_first = 0, block_count = 0;
  std::uint32_t first_curve = 0, last_curve = 0;  // the curves its blocks belong to
  std::uint64_t in_first = 0, in_count = 0;       // input positions the dispatch reads
  std::uint64_t out_first = 0, out_count = 0;     // output positions it writes
};

struct MaskLevelPlan {
  std::vector<std::uint32_t>
      offsets;  // the result's layout: curve c is offsets[c] .. offsets[c+1]-1
  std::vector<std::uint32_t>
      starts;                       // the device layout: curve c's point 0 is at position starts[c]
  std::uint64_t points = 0;         // logical points (the result)
  std::uint64_t device_points = 0;  // positions in the level buffer, slots and ghosts included
  bool stored = true;   // false: a level within a fused step, never held (nothing below is set)
  int open_offset = 0;  // open curves' data lies this far (mod alignment) past aligned positions
  // How this level is made (all empty for level 0):
  int from = -1;  // the level it is made from: the one before, or g before when fused
  int step = 0;   // MaskPlan::steps[step] makes it
  std::vector<std::int32_t> block_base;  // per curve, m0 of its block 0 (-G closed)
  std::vector<std::uint32_t> blocks;     // curve c's output blocks: blocks[c] .. blocks[c+1]-1
  std::vector<MaskDispatch> dispatches;

  std::uint32_t count(std::size_t c) const { return offsets[c + 1] - offsets[c]; }
};

struct MaskPlan {
  int dim = 2;
  int support = 0;  // the scheme's K
  // steps[0] is one level. When levels are fused, groups of `step_levels` levels counted from the
  // last (L-G+1 .. L, L-2G+1 .. L-G, ...) are each made by one dispatch of the step of G
  // levels, and the first L mod G levels, if any, by the step of that many; the levels within a
  // group are never written or read. Chunks of a stream group the same levels
  // (plan_curve_stream sees to it by splitting a multiple of G levels from the last).
  std::vector<MaskStep> steps;
  int step_levels = 1;  // G: the levels one step (one dispatch) makes (1: none fused)
  MaskWindow window;
  std::size_t scalar_bytes = 4;
  std::vector<MaskLevelPlan> levels;  // levels[0] is the input
  std::vector<std::uint32_t> closed;  // one flag per curve
  std::uint64_t device_bytes = 0;     // everything the job allocates on the device
  bool unrolled = false;              // the unrolled kernel (see unroll_mask_kernel)
  bool fused() const { return step_levels > 1; }
};

// Where the blocks of one curve of a level read and write, positions in the level buffers: the
// first input point of block q's window and its first output. Both grow by B/A and B per block
// (B the step's block; m0 = base + B q is a multiple of A), so a run of blocks of one curve is
// given by its first block's positions.
struct MaskBlockGeometry {
  std::int64_t in_start, out_origin, base;  // input point 0, output m = 0, m0 of block 0
  int arity, pre, block;
  std::int64_t window(std::uint64_t q) const {
    return in_start + (base + block * static_cast<std::int64_t>(q)) / arity - pre;
  }
  std::int64_t output(std::uint64_t q) const {
    return out_origin + base + block * static_cast<std::int64_t>(q);
  }
};
// Curve c's blocks in level `level` (>= 1, stored) of the plan.
MaskBlockGeometry mask_block_geometry(const MaskPlan& plan, int level, std::size_t c);

// Whether a mask job gets the unrolled kernel: for masks short enough (MaskStep::support() <=
// SUBDIV_MASK_MAX_FAST_SUPPORT) when the job's outputs over all its levels reach
// policy.unroll_from. Unrolling pays for itself on large jobs only: on lavapipe, which keeps no
// compiled code in its pipeline cache, every process compiles its pipelines again, and the
// unrolled one takes over 100 ms where the plain one takes a few. The chunks of a streamed job
// take the whole job's choice, so that they compute what it would.
bool unroll_mask_kernel(int support, std::uint64_t outputs_over_levels,
                        const KernelPolicy& policy = {});

// How many levels of this mask one dispatch may make for points of `dim` coordinates: the
// largest G <= policy.most_fused_levels whose mask of G levels is short enough for the unrolled
// kernel (SUBDIV_MASK_MAX_FAST_SUPPORT) and whose blocks (2^G * alignment outputs at least) are
// at most SUBDIV_MASK_MAX_BLOCK; 1 when pairs cannot be fused.
int mask_fusion_levels(const MaskScheme& scheme, int dim, const KernelPolicy& policy = {});

// Throws InputError for an open curve of the batch too short to be refined `levels` times.
void check_open_curves(const MaskScheme& scheme, const CurveBatch& batch, int levels);

struct IfsDispatch {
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
  // What one group of parents (IfsPlan::group of them, or one) writes into the level, in
  // scalars, and how far apart the groups' outputs lie in the level buffer: packed, except in
  // the last level, whose groups start on 64-byte lines, read back packed (llvmpipe stored an
  // indexed mesh 1.2-1.3x faster so, and Sierpinski 1.08x).
  // Level 0 counts groups of its own pieces; ifs_level.comp (IfsPlan::group = 0) packs them.
  std::uint64_t group_scalars = 0, group_stride = 0;
  std::uint64_t device_scalars = 0;     // what the level buffer holds
  std::vector<IfsDispatch> dispatches;  // parents of the previous level, in whole groups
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

// The plans of both families. Each throws InputError for a batch the scheme cannot refine (an
// open curve too short); a job beyond the limits gets a PlanRefusal from try_plan_*, and
// CapacityError, with the bytes needed, from plan_*.
// With `fuse` (and a fusable mask, two levels or more), groups of mask_fusion_levels levels are
// fused.
PlanOutcome<MaskPlan> try_plan_mask(const MaskScheme& scheme, const CurveBatch& batch, int levels,
                                    Precision precision, const PlanLimits& limits,
                                    bool fuse = false, const KernelPolicy& policy = {});
inline MaskPlan plan_mask(const MaskScheme& scheme, const CurveBatch& batch, int levels,
                          Precision precision, const PlanLimits& limits, bool fuse = false,
                          const KernelPolicy& policy = {}) {
  return plan_or_throw(try_plan_mask(scheme, batch, levels, precision, limits, fuse, policy));
}
// The scheme's two-level scheme when it could fit the unrolled kernel (m^2 r slots at most),
// for plan_ifs to fuse pairs of levels; none when the policy fuses no IFS levels.
std::optional<IfsScheme> fusable_two_levels(const IfsScheme& scheme,
                                            const KernelPolicy& policy = {});
// With `two_levels` (the scheme's IfsScheme::two_levels()), levels are fused in pairs where
// both schemes fit the unrolled kernel. Without `unroll`, ifs_level runs a scheme the unrolled
// kernel could take (its compile costs less memory: docs/memory.md).
PlanOutcome<IfsPlan> try_plan_ifs(const IfsScheme& scheme, const PieceBatch& batch, int levels,
                                  Precision precision, const PlanLimits& limits,
                                  bool indexed = false, const IfsScheme* two_levels = nullptr,
                                  bool unroll = true);
inline IfsPlan plan_ifs(const IfsScheme& scheme, const PieceBatch& batch, int levels,
                        Precision precision, const PlanLimits& limits, bool indexed = false,
                        const IfsScheme* two_levels = nullptr, bool unroll = true) {
  return plan_or_throw(
      try_plan_ifs(scheme, batch, levels, precision, limits, indexed, two_levels, unroll));
}

}  // namespace subdiv
