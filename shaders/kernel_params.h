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

// Outputs per invocation of the mask kernel: one block of consecutive outputs of one curve. A
// step of A outputs per input (A = 2^g for g levels in one dispatch) takes blocks of
// max(B, A x alignment) outputs, B = SUBDIV_MASK_BLOCK (half of it in 4-D: min_mask_block in
// engine/src/plan.hpp; 1.5 B for one level of some masks: one_level_block), so that every block's
// window starts on a whole vec4 (alignment: points per vec4-aligned step, 4 / gcd(dim, 4)); a step
// whose blocks would be longer than SUBDIV_MASK_MAX_BLOCK is not planned.
#define SUBDIV_MASK_BLOCK 16
#define SUBDIV_MASK_MAX_BLOCK 32
// Masks up to this length get the unrolled fast path (coefficients as specialization constants,
// of which the kernel declares this many): 96 takes the four-level masks of B-splines up to
// degree 5 and of the 4-point scheme (91 taps), and the three-level masks up to degree 12.
#define SUBDIV_MASK_MAX_FAST_SUPPORT 96

// One dispatch of a mask level over a run of output blocks of a batch of curves (see
// engine/src/plan.hpp, MaskWindow, for the layout). Positions index the level buffers; *_base
// give the element at which each binding starts, since bindings begin at aligned offsets. A
// batch's dispatch reads each block's window and first output position from a buffer of
// uvec2s, one per block (one load, computed by the host from MaskBlockGeometry); a dispatch
// within one curve (long curves: the pipeline is specialised with BATCH = false) reads no
// buffer but the level's: its blocks' positions grow by BLOCK/A and BLOCK from the first's.
// The mask's coefficients, for masks too long to unroll, are a third buffer.
struct MaskLevelParams {
  uint block_first;   // first output block of this dispatch (index within the level)
  uint block_count;   // blocks, one per invocation
  uint in_base;       // scalar index at which the input binding starts
  uint out_base;      // scalar index at which the output binding starts
  uint starts_base;   // block index at which the block-start binding starts
  uint first_window;  // one curve: the first input position of block_first's window
  uint first_output;  // one curve: block_first's first output position
};

// One dispatch of an IFS level: every invocation computes one distinct new point (row q of
// the stacked matrix) of one parent piece and stores it into every child slot that uses it.
struct IfsLevelParams {
  uint parent_first;  // first parent piece of this dispatch
  uint parent_count;
  uint in_base;     // scalar index at which the input binding starts
  uint out_base;    // scalar index at which the output binding starts
  uint dim;         // 1..4
  uint tuple_size;  // r
  uint map_count;   // m
  uint row_count;   // p: distinct new points per parent
};

// Limits of the unrolled IFS kernel (ifs_unrolled.comp): weights (ROWS*R) and slots (M*R) are
// specialization constants, of which the shader declares this many.
#define SUBDIV_IFS_MAX_UNROLLED_WEIGHTS 128
#define SUBDIV_IFS_MAX_UNROLLED_SLOTS 64

// One dispatch of the unrolled IFS kernel over groups of parents.
struct IfsUnrolledParams {
  uint group_first;  // first group of GROUP parents
  uint group_count;
  uint in_base;     // scalar index at which the input binding starts
  uint out_base;    // scalar index at which the output binding starts
  uint out_stride;  // scalars from one group's output to the next's (IfsLevelPlan::group_stride)
};

#ifdef __cplusplus
}  // namespace subdiv::gpu
#endif

#endif
