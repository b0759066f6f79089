// Kernel parameters, one struct per kernel, shared by the host (C++) and the shaders (GLSL):
// both include this file, so the layout cannot drift. The host static_asserts the layout
// (engine/src/vulkan/kernel_params.cpp); the shaders receive it as push constants.
// Every field is a 32-bit uint so std430/scalar and C++ layouts agree without padding rules.
#ifndef SUBDIV_KERNEL_PARAMS_H
#define SUBDIV_KERNEL_PARAMS_H

#ifdef __cplusplus
#include <cstdint>
namespace subdiv::gpu {
using uint = std::uint32_t;
#endif

// Outputs per invocation of the mask kernel: one block of consecutive outputs of one curve.
#define SUBDIV_MASK_BLOCK 8
// Masks up to this length get the unrolled fast path (coefficients as specialization constants).
#define SUBDIV_MASK_MAX_FAST_SUPPORT 16

// One dispatch of a mask level over a run of output blocks of a batch of curves. Point indices
// are device positions in their level buffer (curves start at aligned positions); *_base fields
// give the element at which each binding starts, since bindings begin at aligned offsets. The
// level's table (one uint buffer) holds, at the *_at entries: per curve (start, count) of the
// input and of the output level, the block offsets (C+1), the closed flags, each dispatch
// group's first curve, and the mask's bits.
struct MaskLevelParams {
  uint block_first;    // first output block of this dispatch (index within the level)
  uint block_count;    // blocks, one per invocation
  uint groups_at;      // table entry of this dispatch's first group's first curve
  uint in_first;       // first input point held by the main input binding
  uint in_count;       // input points held by it
  uint in_base;        // scalar index at which the main input binding starts
  uint tail_base;      // scalar index at which the tail input binding starts (closed wrap)
  uint out_base;       // scalar index at which the output binding starts
  uint in_curves_at;   // table entry of the input level's (start, count) pairs
  uint out_curves_at;  // table entry of the output level's (start, count) pairs
  uint blocks_at;      // table entry of the block offsets
  uint flags_at;       // table entry of the closed flags
  uint mask_at;        // table entry of the mask (float bits, or double as two uints)
};

// One dispatch of an IFS level: every invocation computes one distinct new point (row q of
// the stacked matrix) of one parent piece and stores it into every child slot that uses it.
struct IfsLevelParams {
  uint parent_first;  // first parent piece of this dispatch
  uint parent_count;
  uint in_base;       // scalar index at which the input binding starts
  uint out_base;      // scalar index at which the output binding starts
  uint dim;           // 1..4
  uint tuple_size;    // r
  uint map_count;     // m
  uint row_count;     // p: distinct new points per parent
};

#ifdef __cplusplus
}  // namespace subdiv::gpu
#endif

#endif
