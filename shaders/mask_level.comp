#version 450
// One level of mask refinement for a batch of curves: b_m = sum_n s_{m-2n} a_n.
// Each invocation computes one block of SUBDIV_MASK_BLOCK consecutive outputs of one curve
// (output i of a curve is m = i + K - 2 when open, m = i when closed).
//
// Fast path (full blocks whose inputs lie inside the curve, masks up to 16 long): the block's
// input window is loaded as whole vec4s, every output is an unrolled weighted sum with the mask
// as specialization constants, and the block is stored as whole vec4s. Curves start at
// positions aligned so that these vec4s never straddle a block (see plan.cpp).
// Slow path (the first and last blocks of a curve, wrapping closed curves, long masks): one
// output at a time, coefficients from the table, true modulo on closed curves.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "scalar.glsl"
#include "kernel_params.h"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int DIM = 2;         // coordinates per point
layout(constant_id = 2) const int K = 4;           // mask length
layout(constant_id = 3) const int PRE = 2;         // window points before i0/2
layout(constant_id = 4) const int LOAD = 8;        // window points loaded (whole vec4s)
layout(constant_id = 5) const bool FAST = true;    // K <= SUBDIV_MASK_MAX_FAST_SUPPORT
layout(constant_id = 10) const SCALAR S0 = SCALAR(0);
layout(constant_id = 11) const SCALAR S1 = SCALAR(0);
layout(constant_id = 12) const SCALAR S2 = SCALAR(0);
layout(constant_id = 13) const SCALAR S3 = SCALAR(0);
layout(constant_id = 14) const SCALAR S4 = SCALAR(0);
layout(constant_id = 15) const SCALAR S5 = SCALAR(0);
layout(constant_id = 16) const SCALAR S6 = SCALAR(0);
layout(constant_id = 17) const SCALAR S7 = SCALAR(0);
layout(constant_id = 18) const SCALAR S8 = SCALAR(0);
layout(constant_id = 19) const SCALAR S9 = SCALAR(0);
layout(constant_id = 20) const SCALAR S10 = SCALAR(0);
layout(constant_id = 21) const SCALAR S11 = SCALAR(0);
layout(constant_id = 22) const SCALAR S12 = SCALAR(0);
layout(constant_id = 23) const SCALAR S13 = SCALAR(0);
layout(constant_id = 24) const SCALAR S14 = SCALAR(0);
layout(constant_id = 25) const SCALAR S15 = SCALAR(0);

const int BLOCK = SUBDIV_MASK_BLOCK;
const int WINDOW_VECS = LOAD * DIM / 4;
const int BLOCK_VECS = BLOCK * DIM / 4;

layout(push_constant) uniform Push { MaskLevelParams p; };

layout(std430, set = 0, binding = 0) readonly buffer InMain { VEC4 in_main[]; };
layout(std430, set = 0, binding = 1) readonly buffer InTail { SCALAR in_tail[]; };
layout(std430, set = 0, binding = 2) writeonly buffer Out { VEC4 out_vecs[]; };
layout(std430, set = 0, binding = 3) readonly buffer Table { uint table[]; };
// The same bindings seen as scalars, for the slow path.
layout(std430, set = 0, binding = 0) readonly buffer InMainScalars { SCALAR in_main_s[]; };
layout(std430, set = 0, binding = 2) writeonly buffer OutScalars { SCALAR out_s[]; };

SCALAR coefficient(int e) {
#ifdef SUBDIV_F64
  const uint at = p.mask_at + 2u * uint(e);
  return packDouble2x32(uvec2(table[at], table[at + 1u]));
#else
  return uintBitsToFloat(table[p.mask_at + uint(e)]);
#endif
}

// The fast path's coefficient: e is a compile-time constant after unrolling.
SCALAR s(int e) {
  switch (e) {
    case 0: return S0;   case 1: return S1;   case 2: return S2;   case 3: return S3;
    case 4: return S4;   case 5: return S5;   case 6: return S6;   case 7: return S7;
    case 8: return S8;   case 9: return S9;   case 10: return S10; case 11: return S11;
    case 12: return S12; case 13: return S13; case 14: return S14; default: return S15;
  }
}

// Coordinate d of input point g (device position in the input level).
SCALAR fetch(uint g, int d) {
  const uint e = g * uint(DIM) + uint(d);
  return g - p.in_first < p.in_count ? in_main_s[e - p.in_base] : in_tail[e - p.tail_base];
}

// Outputs i0 .. i0+BLOCK-1 from the window that starts at input point i0/2 - PRE. Every index
// below is a compile-time constant once the loops are unrolled, so window and result live in
// registers.
void fast_block(const int shift, uint in_start, uint out_start, uint i0) {
  VEC4 window[WINDOW_VECS];
  const uint first_vec = ((in_start + i0 / 2u - uint(PRE)) * uint(DIM) - p.in_base) / 4u;
  [[unroll]] for (int v = 0; v < WINDOW_VECS; ++v) window[v] = in_main[first_vec + uint(v)];
  VEC4 result[BLOCK_VECS];
  [[unroll]] for (int v = 0; v < BLOCK_VECS; ++v) result[v] = VEC4(0);
  [[unroll]] for (int k = 0; k < BLOCK; ++k) {
    // Window point j is input n = i0/2 - PRE + j, so s_{m-2n} has index 2*PRE + k + shift - 2j.
    [[unroll]] for (int j = 0; j < LOAD; ++j) {
      const int e = 2 * PRE + k + shift - 2 * j;
      if (e >= 0 && e < K) {
        [[unroll]] for (int d = 0; d < DIM; ++d) {
          const int o = k * DIM + d, w = j * DIM + d;
          result[o / 4][o % 4] += s(e) * window[w / 4][w % 4];
        }
      }
    }
  }
  const uint first_out = ((out_start + i0) * uint(DIM) - p.out_base) / 4u;
  [[unroll]] for (int v = 0; v < BLOCK_VECS; ++v) out_vecs[first_out + uint(v)] = result[v];
}

void slow_block(bool closed, uint in_start, int n_points, uint out_start, uint i0, uint outputs) {
  const int shift = closed ? 0 : K - 2;
  for (uint i = i0; i < min(i0 + uint(BLOCK), outputs); ++i) {
    const int m = int(i) + shift;
    SCALAR acc[4] = SCALAR[4](SCALAR(0), SCALAR(0), SCALAR(0), SCALAR(0));
    // The n with 0 <= m - 2n <= K - 1: ceil((m-K+1)/2) .. floor(m/2) (>> rounds to -inf).
    for (int n = (m - K + 2) >> 1; n <= (m >> 1); ++n) {
      const SCALAR c = coefficient(m - 2 * n);
      const int wrapped = closed ? ((n % n_points) + n_points) % n_points : n;
      for (int d = 0; d < DIM; ++d) acc[d] += c * fetch(in_start + uint(wrapped), d);
    }
    for (int d = 0; d < DIM; ++d) out_s[(out_start + i) * uint(DIM) + uint(d) - p.out_base] = acc[d];
  }
}

void main() {
  const uint gid = gl_GlobalInvocationID.x;
  if (gid >= p.block_count) return;
  const uint b = p.block_first + gid;

  // The curve c holding block b, searched between the first curves of this group and the next.
  const uint group = gl_WorkGroupID.x;
  uint lo = table[p.groups_at + group];
  uint hi = table[p.groups_at + group + 1u] + 1u;
  while (hi - lo > 1u) {
    const uint mid = (lo + hi) / 2u;
    if (table[p.blocks_at + mid] <= b) lo = mid; else hi = mid;
  }
  const uint c = lo;
  const uint in_start = table[p.in_curves_at + 2u * c];
  const int n_points = int(table[p.in_curves_at + 2u * c + 1u]);
  const uint out_start = table[p.out_curves_at + 2u * c];
  const uint outputs = table[p.out_curves_at + 2u * c + 1u];
  const bool closed = table[p.flags_at + c] != 0u;
  const uint i0 = (b - table[p.blocks_at + c]) * uint(BLOCK);

  const int window_first = int(i0 / 2u) - PRE;
  const bool inside = window_first >= 0 && window_first + LOAD <= n_points &&
                      i0 + uint(BLOCK) <= outputs;
  if (FAST && inside) {
    if (closed) fast_block(0, in_start, out_start, i0);
    else fast_block(K - 2, in_start, out_start, i0);
  } else {
    slow_block(closed, in_start, n_points, out_start, i0, outputs);
  }
}
