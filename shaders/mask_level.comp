#version 450
// One level of mask refinement for a batch of curves: b_m = sum_n s_{m-2n} a_n.
// One invocation computes one output point. Closed curves wrap with a true modulo; open
// curves keep outputs m = K-2 .. 2N-1, so output i of a curve is m = i + K - 2.
#extension GL_GOOGLE_include_directive : require
#include "scalar.glsl"
#include "kernel_params.h"

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Push { MaskLevelParams p; };

layout(std430, set = 0, binding = 0) readonly buffer InMain { SCALAR in_main[]; };
layout(std430, set = 0, binding = 1) readonly buffer InTail { SCALAR in_tail[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Out { SCALAR out_points[]; };
layout(std430, set = 0, binding = 3) readonly buffer InOffsets { uint in_offsets[]; };
layout(std430, set = 0, binding = 4) readonly buffer OutOffsets { uint out_offsets[]; };
layout(std430, set = 0, binding = 5) readonly buffer Flags { uint closed_flags[]; };
layout(std430, set = 0, binding = 6) readonly buffer Mask { SCALAR mask[]; };

// Coordinate d of input point g (global index in the input level).
SCALAR fetch(uint g, uint d) {
  const uint e = g * p.dim + d;
  return g - p.in_first < p.in_count ? in_main[e - p.in_base] : in_tail[e - p.tail_base];
}

void main() {
  const uint gid = gl_GlobalInvocationID.x;
  if (gid >= p.out_count) return;
  const uint o = p.out_first + gid;

  // The curve c whose output range holds o: binary search over the output offsets.
  uint lo = p.item_first;
  uint hi = p.item_first + p.item_count;
  while (hi - lo > 1) {
    const uint mid = (lo + hi) / 2;
    if (out_offsets[mid - p.out_offsets_base] <= o) lo = mid; else hi = mid;
  }
  const uint c = lo;
  const uint in_start = in_offsets[c - p.in_offsets_base];
  const int n_points = int(in_offsets[c + 1 - p.in_offsets_base] - in_start);
  const bool closed = closed_flags[c - p.flags_base] != 0u;
  const int K = int(p.support);
  const int m = int(o - out_offsets[c - p.out_offsets_base]) + (closed ? 0 : K - 2);

  // The n with 0 <= m - 2n <= K - 1: ceil((m-K+1)/2) .. floor(m/2) (>> rounds towards -inf).
  const int n_lo = (m - K + 2) >> 1;
  const int n_hi = m >> 1;
  SCALAR acc[4] = SCALAR[4](SCALAR(0), SCALAR(0), SCALAR(0), SCALAR(0));
  for (int n = n_lo; n <= n_hi; ++n) {
    const SCALAR s = mask[m - 2 * n];
    const int wrapped = closed ? ((n % n_points) + n_points) % n_points : n;
    const uint g = in_start + uint(wrapped);
    for (uint d = 0u; d < p.dim; ++d) acc[d] += s * fetch(g, d);
  }
  for (uint d = 0u; d < p.dim; ++d) out_points[o * p.dim + d - p.out_base] = acc[d];
}
