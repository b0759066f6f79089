#version 450
// Ceiling kernel for benchmarks: copies vec4s, PER per invocation, either strided by the
// workgroup (lanes touch neighbouring vec4s) or as a contiguous chunk per lane.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint PER = 1;
layout(constant_id = 2) const uint CONTIGUOUS = 0;

layout(push_constant) uniform Push { uint count; } p;  // vec4s in this dispatch
layout(std430, set = 0, binding = 0) readonly buffer Src { vec4 src[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Dst { vec4 dst[]; };

void main() {
  const uint lanes = gl_WorkGroupSize.x;
  const uint group_base = gl_WorkGroupID.x * lanes * PER;
  for (uint k = 0u; k < PER; ++k) {
    const uint i = CONTIGUOUS != 0u ? group_base + gl_LocalInvocationID.x * PER + k
                                    : group_base + k * lanes + gl_LocalInvocationID.x;
    if (i < p.count) dst[i] = src[i];
  }
}
