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

// One dispatch of a mask level over a batch of curves (or a piece of one long curve).
// Point indices are global within their level; *_base fields give the element (scalar or
// table entry) at which each binding starts, since bindings begin at aligned offsets.
struct MaskLevelParams {
  uint item_first;      // first curve of this dispatch
  uint item_count;      // curves it touches
  uint out_first;       // first output point (global index in the new level)
  uint out_count;       // output points computed by this dispatch
  uint in_first;        // first input point held by the main input binding
  uint in_count;        // input points held by it
  uint in_base;         // scalar index at which the main input binding starts
  uint tail_base;       // scalar index at which the tail input binding starts (closed wrap)
  uint out_base;        // scalar index at which the output binding starts
  uint in_offsets_base;   // entry of the input level's offsets table where its binding starts
  uint out_offsets_base;  // the same for the output level's table
  uint flags_base;        // the same for the closed flags
  uint dim;             // coordinates per point, 1..4
  uint support;         // K, the mask's length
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
