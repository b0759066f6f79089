#version 450
// Ceiling kernel for benchmarks: copies VEC4s (vec4, vec4 as 64-bit words, or dvec4 in the
// f32, f32w and f64 variants), PER per invocation, either strided by the workgroup (lanes
// touch neighbouring VEC4s) or as a contiguous chunk per lane.
#extension GL_GOOGLE_include_directive : require
#include "scalar.glsl"
#include "words.glsl"
#include "spec_constants.h"
layout(local_size_x_id = SUBDIV_SC_LOCAL_SIZE) in;
layout(constant_id = SUBDIV_SC_COPY_PER) const uint PER = 1;
layout(constant_id = SUBDIV_SC_COPY_CONTIGUOUS) const uint CONTIGUOUS = 0;

layout(push_constant) uniform Push { uint count; } p;  // VEC4s in this dispatch

void main() {
  const uint lanes = gl_WorkGroupSize.x;
  const uint group_base = gl_WorkGroupID.x * lanes * PER;
  for (uint k = 0u; k < PER; ++k) {
    const uint i = CONTIGUOUS != 0u ? group_base + gl_LocalInvocationID.x * PER + k
                                    : group_base + k * lanes + gl_LocalInvocationID.x;
    if (i < p.count) store_vec4(i, load_vec4(i));
  }
}
