#version 450
// Ceiling kernel with the shape of a refinement level: reads one vec4 and writes it twice,
// PER per invocation as a contiguous chunk per lane.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint PER = 4;

layout(push_constant) uniform Push { uint count; } p;  // source vec4s in this dispatch
layout(std430, set = 0, binding = 0) readonly buffer Src { vec4 src[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Dst { vec4 dst[]; };

void main() {
  const uint first = gl_GlobalInvocationID.x * PER;
  for (uint k = 0u; k < PER; ++k) {
    const uint i = first + k;
    if (i < p.count) {
      const vec4 v = src[i];
      dst[2u * i] = v;
      dst[2u * i + 1u] = v;
    }
  }
}
