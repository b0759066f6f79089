#version 450
// One IFS level in stacked form: each invocation computes one distinct new point q of one
// parent piece (q = sum_j rows[q][j] * parent_j) once, and stores it into every child slot
// j*r + v whose map uses row q. Child j of parent t is piece t*m + j.
#extension GL_GOOGLE_include_directive : require
#include "scalar.glsl"
#include "kernel_params.h"
#include "spec_constants.h"

layout(local_size_x_id = SUBDIV_SC_LOCAL_SIZE) in;

layout(push_constant) uniform Push { IfsLevelParams p; };

layout(std430, set = 0, binding = 0) readonly buffer In { SCALAR in_points[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Out { SCALAR out_points[]; };
layout(std430, set = 0, binding = 2) readonly buffer Rows { SCALAR rows[]; };
// slots[q] .. slots[q+1]-1 index slots[] itself (after the p+1 starts): the slots of row q.
layout(std430, set = 0, binding = 3) readonly buffer Slots { uint slots[]; };

void main() {
  const uint gid = gl_GlobalInvocationID.x;
  if (gid >= p.parent_count * p.row_count) return;
  const uint t = p.parent_first + gid / p.row_count;
  const uint q = gid % p.row_count;
  const uint r = p.tuple_size;

  SCALAR acc[4] = SCALAR[4](SCALAR(0), SCALAR(0), SCALAR(0), SCALAR(0));
  for (uint j = 0u; j < r; ++j) {
    const SCALAR w = rows[q * r + j];
    const uint e = (t * r + j) * p.dim;
    for (uint d = 0u; d < p.dim; ++d) acc[d] += w * in_points[e + d - p.in_base];
  }
  const uint first_child_vertex = t * p.map_count * r;
  for (uint k = slots[q]; k < slots[q + 1u]; ++k) {
    const uint e = (first_child_vertex + slots[k]) * p.dim;
    for (uint d = 0u; d < p.dim; ++d) out_points[e + d - p.out_base] = acc[d];
  }
}
