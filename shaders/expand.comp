#version 450
// Ceiling kernel with the shape of a refinement level: reads one VEC4 and writes it twice,
// PER per invocation as a contiguous chunk per lane (variants as in copy.comp).
#extension GL_GOOGLE_include_directive : require
#include "scalar.glsl"
#include "words.glsl"
#include "spec_constants.h"
layout(local_size_x_id = SUBDIV_SC_LOCAL_SIZE) in;
layout(constant_id = SUBDIV_SC_EXPAND_PER) const uint PER = 4;

layout(push_constant) uniform Push { uint count; } p;  // source VEC4s in this dispatch

void main() {
  const uint first = gl_GlobalInvocationID.x * PER;
  for (uint k = 0u; k < PER; ++k) {
    const uint i = first + k;
    if (i < p.count) {
      const VEC4 v = load_vec4(i);
      store_vec4_pair(2u * i, v, v);  // as the levels store, pairs at once where that is wider
    }
  }
}
