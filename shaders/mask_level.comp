#version 450
// One step of mask refinement for a batch of curves: b_m = sum_n s_{m-An} a_n, one level
// (A = 2) or g fused levels (A = 2^g, s the mask of g levels). Each invocation computes one
// block of BLOCK consecutive outputs m0 .. m0+BLOCK-1 (m0 a multiple of A) of one curve from the
// window of input points m0/A - PRE .. m0/A - PRE + LOAD - 1: s_{m-An} for output m0 + k and
// window point j has index A*PRE + k - A*j, the same for every block. The level layout
// (engine/src/plan.hpp, MaskWindow) gives closed curves ghost points, their wrapped points,
// and lets windows read into the neighbouring curves' slots where only outputs outside the
// result use the values, so no block needs a bounds check, a modulo or a partial store, and
// every window and block is whole, aligned vec4s.
//
// Why this shape: llvmpipe runs both sides of a branch under lane masks, and the number of
// per-lane memory operations limits it more than bytes; so the kernel has no data-dependent
// branch, and uses few, wide loads and stores. Loads of positions count too: a block's curve
// and then the curve's record, two dependent loads, made a batch 1.3x slower than the one
// load of its block's positions (BENCHMARKS.md, entry 22).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "scalar.glsl"
#include "words.glsl"
#include "kernel_params.h"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int DIM = 2;       // coordinates per point
layout(constant_id = 2) const int K = 4;         // mask length
layout(constant_id = 3) const int PRE = 2;       // window points before m0/A
layout(constant_id = 4) const int LOAD = 8;      // window points (whole vec4s)
layout(constant_id = 5) const bool FAST = true;  // K <= 96: unrolled with the mask below
layout(constant_id = 6) const bool BATCH = true; // block starts from the buffer, else one curve
layout(constant_id = 7) const int ARITY = 2;     // outputs per input: 2^g for g levels
layout(constant_id = 8) const int BLOCK = SUBDIV_MASK_BLOCK;  // outputs per invocation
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
layout(constant_id = 26) const SCALAR S16 = SCALAR(0);
layout(constant_id = 27) const SCALAR S17 = SCALAR(0);
layout(constant_id = 28) const SCALAR S18 = SCALAR(0);
layout(constant_id = 29) const SCALAR S19 = SCALAR(0);
layout(constant_id = 30) const SCALAR S20 = SCALAR(0);
layout(constant_id = 31) const SCALAR S21 = SCALAR(0);
layout(constant_id = 32) const SCALAR S22 = SCALAR(0);
layout(constant_id = 33) const SCALAR S23 = SCALAR(0);
layout(constant_id = 34) const SCALAR S24 = SCALAR(0);
layout(constant_id = 35) const SCALAR S25 = SCALAR(0);
layout(constant_id = 36) const SCALAR S26 = SCALAR(0);
layout(constant_id = 37) const SCALAR S27 = SCALAR(0);
layout(constant_id = 38) const SCALAR S28 = SCALAR(0);
layout(constant_id = 39) const SCALAR S29 = SCALAR(0);
layout(constant_id = 40) const SCALAR S30 = SCALAR(0);
layout(constant_id = 41) const SCALAR S31 = SCALAR(0);
layout(constant_id = 42) const SCALAR S32 = SCALAR(0);
layout(constant_id = 43) const SCALAR S33 = SCALAR(0);
layout(constant_id = 44) const SCALAR S34 = SCALAR(0);
layout(constant_id = 45) const SCALAR S35 = SCALAR(0);
layout(constant_id = 46) const SCALAR S36 = SCALAR(0);
layout(constant_id = 47) const SCALAR S37 = SCALAR(0);
layout(constant_id = 48) const SCALAR S38 = SCALAR(0);
layout(constant_id = 49) const SCALAR S39 = SCALAR(0);
layout(constant_id = 50) const SCALAR S40 = SCALAR(0);
layout(constant_id = 51) const SCALAR S41 = SCALAR(0);
layout(constant_id = 52) const SCALAR S42 = SCALAR(0);
layout(constant_id = 53) const SCALAR S43 = SCALAR(0);
layout(constant_id = 54) const SCALAR S44 = SCALAR(0);
layout(constant_id = 55) const SCALAR S45 = SCALAR(0);
layout(constant_id = 56) const SCALAR S46 = SCALAR(0);
layout(constant_id = 57) const SCALAR S47 = SCALAR(0);
layout(constant_id = 58) const SCALAR S48 = SCALAR(0);
layout(constant_id = 59) const SCALAR S49 = SCALAR(0);
layout(constant_id = 60) const SCALAR S50 = SCALAR(0);
layout(constant_id = 61) const SCALAR S51 = SCALAR(0);
layout(constant_id = 62) const SCALAR S52 = SCALAR(0);
layout(constant_id = 63) const SCALAR S53 = SCALAR(0);
layout(constant_id = 64) const SCALAR S54 = SCALAR(0);
layout(constant_id = 65) const SCALAR S55 = SCALAR(0);
layout(constant_id = 66) const SCALAR S56 = SCALAR(0);
layout(constant_id = 67) const SCALAR S57 = SCALAR(0);
layout(constant_id = 68) const SCALAR S58 = SCALAR(0);
layout(constant_id = 69) const SCALAR S59 = SCALAR(0);
layout(constant_id = 70) const SCALAR S60 = SCALAR(0);
layout(constant_id = 71) const SCALAR S61 = SCALAR(0);
layout(constant_id = 72) const SCALAR S62 = SCALAR(0);
layout(constant_id = 73) const SCALAR S63 = SCALAR(0);
layout(constant_id = 74) const SCALAR S64 = SCALAR(0);
layout(constant_id = 75) const SCALAR S65 = SCALAR(0);
layout(constant_id = 76) const SCALAR S66 = SCALAR(0);
layout(constant_id = 77) const SCALAR S67 = SCALAR(0);
layout(constant_id = 78) const SCALAR S68 = SCALAR(0);
layout(constant_id = 79) const SCALAR S69 = SCALAR(0);
layout(constant_id = 80) const SCALAR S70 = SCALAR(0);
layout(constant_id = 81) const SCALAR S71 = SCALAR(0);
layout(constant_id = 82) const SCALAR S72 = SCALAR(0);
layout(constant_id = 83) const SCALAR S73 = SCALAR(0);
layout(constant_id = 84) const SCALAR S74 = SCALAR(0);
layout(constant_id = 85) const SCALAR S75 = SCALAR(0);
layout(constant_id = 86) const SCALAR S76 = SCALAR(0);
layout(constant_id = 87) const SCALAR S77 = SCALAR(0);
layout(constant_id = 88) const SCALAR S78 = SCALAR(0);
layout(constant_id = 89) const SCALAR S79 = SCALAR(0);
layout(constant_id = 90) const SCALAR S80 = SCALAR(0);
layout(constant_id = 91) const SCALAR S81 = SCALAR(0);
layout(constant_id = 92) const SCALAR S82 = SCALAR(0);
layout(constant_id = 93) const SCALAR S83 = SCALAR(0);
layout(constant_id = 94) const SCALAR S84 = SCALAR(0);
layout(constant_id = 95) const SCALAR S85 = SCALAR(0);
layout(constant_id = 96) const SCALAR S86 = SCALAR(0);
layout(constant_id = 97) const SCALAR S87 = SCALAR(0);
layout(constant_id = 98) const SCALAR S88 = SCALAR(0);
layout(constant_id = 99) const SCALAR S89 = SCALAR(0);
layout(constant_id = 100) const SCALAR S90 = SCALAR(0);
layout(constant_id = 101) const SCALAR S91 = SCALAR(0);
layout(constant_id = 102) const SCALAR S92 = SCALAR(0);
layout(constant_id = 103) const SCALAR S93 = SCALAR(0);
layout(constant_id = 104) const SCALAR S94 = SCALAR(0);
layout(constant_id = 105) const SCALAR S95 = SCALAR(0);

const int WINDOW_VECS = LOAD * DIM / 4;
const int BLOCK_VECS = BLOCK * DIM / 4;

layout(push_constant) uniform Push { MaskLevelParams p; };

// The mask's bits (float, or a double as two uints), for masks too long to unroll.
layout(std430, set = 0, binding = 2) readonly buffer Mask { uint mask_bits[]; };
// Per block of a batch: its window's first input position and its first output position; as
// a texel in the texel-input variants (R32G32_UINT; one gather for all lanes on llvmpipe), as
// one 64-bit word where the kernel moves 64-bit words (a load per lane fewer than two uints).
#if defined(SUBDIV_TEXEL_IN)
layout(set = 0, binding = 3) uniform usamplerBuffer block_starts;
uvec2 block_start(uint i) { return texelFetch(block_starts, int(i)).xy; }
#elif defined(SUBDIV_WORDS64_ENABLED)
layout(std430, set = 0, binding = 3) readonly buffer BlockStarts { uint64_t block_starts[]; };
uvec2 block_start(uint i) { return unpackUint2x32(block_starts[i]); }
#else
layout(std430, set = 0, binding = 3) readonly buffer BlockStarts { uvec2 block_starts[]; };
uvec2 block_start(uint i) { return block_starts[i]; }
#endif
// The output seen as scalars, for masks too long to unroll (the input: load_scalar).
layout(std430, set = 0, binding = 1) writeonly buffer OutScalars { SCALAR out_s[]; };

// The unrolled body's coefficient: e is a compile-time constant there.
SCALAR s(int e) {
  switch (e) {
    case 0: return S0; case 1: return S1; case 2: return S2; case 3: return S3;
    case 4: return S4; case 5: return S5; case 6: return S6; case 7: return S7;
    case 8: return S8; case 9: return S9; case 10: return S10; case 11: return S11;
    case 12: return S12; case 13: return S13; case 14: return S14; case 15: return S15;
    case 16: return S16; case 17: return S17; case 18: return S18; case 19: return S19;
    case 20: return S20; case 21: return S21; case 22: return S22; case 23: return S23;
    case 24: return S24; case 25: return S25; case 26: return S26; case 27: return S27;
    case 28: return S28; case 29: return S29; case 30: return S30; case 31: return S31;
    case 32: return S32; case 33: return S33; case 34: return S34; case 35: return S35;
    case 36: return S36; case 37: return S37; case 38: return S38; case 39: return S39;
    case 40: return S40; case 41: return S41; case 42: return S42; case 43: return S43;
    case 44: return S44; case 45: return S45; case 46: return S46; case 47: return S47;
    case 48: return S48; case 49: return S49; case 50: return S50; case 51: return S51;
    case 52: return S52; case 53: return S53; case 54: return S54; case 55: return S55;
    case 56: return S56; case 57: return S57; case 58: return S58; case 59: return S59;
    case 60: return S60; case 61: return S61; case 62: return S62; case 63: return S63;
    case 64: return S64; case 65: return S65; case 66: return S66; case 67: return S67;
    case 68: return S68; case 69: return S69; case 70: return S70; case 71: return S71;
    case 72: return S72; case 73: return S73; case 74: return S74; case 75: return S75;
    case 76: return S76; case 77: return S77; case 78: return S78; case 79: return S79;
    case 80: return S80; case 81: return S81; case 82: return S82; case 83: return S83;
    case 84: return S84; case 85: return S85; case 86: return S86; case 87: return S87;
    case 88: return S88; case 89: return S89; case 90: return S90; case 91: return S91;
    case 92: return S92; case 93: return S93; case 94: return S94;
    default: return S95;
  }
}

SCALAR coefficient(int e) {
#ifdef SUBDIV_F64
  return packDouble2x32(uvec2(mask_bits[2 * e], mask_bits[2 * e + 1]));
#else
  return uintBitsToFloat(mask_bits[e]);
#endif
}

// The block whose window starts at position `window` and whose outputs start at `out`.
// Every array index is a compile-time constant once the loops are unrolled, so window and
// result live in registers.
void unrolled_block(uint window, uint target) {
  VEC4 w[WINDOW_VECS];
  const uint first_in = (window * uint(DIM) - p.in_base) / 4u;
  [[unroll]] for (int v = 0; v < WINDOW_VECS; ++v) w[v] = load_vec4(first_in + uint(v));
  VEC4 r[BLOCK_VECS];
  [[unroll]] for (int v = 0; v < BLOCK_VECS; ++v) r[v] = VEC4(0);
  [[unroll]] for (int k = 0; k < BLOCK; ++k) {
    [[unroll]] for (int j = 0; j < LOAD; ++j) {
      const int e = ARITY * PRE + k - ARITY * j;
      if (e >= 0 && e < K) {
        [[unroll]] for (int d = 0; d < DIM; ++d) {
          const int o = k * DIM + d, i = j * DIM + d;
          r[o / 4][o % 4] += s(e) * w[i / 4][i % 4];
        }
      }
    }
  }
  // A block is an even number of vec4s (BLOCK * DIM / 4, BLOCK * DIM a multiple of 16) on a
  // 64-byte line (the plan's layout), so it is stored in pairs.
  const uint first_out = (target * uint(DIM) - p.out_base) / 4u;
  [[unroll]] for (int v = 0; v < BLOCK_VECS; v += 2)
    store_vec4_pair(first_out + uint(v), r[v], r[v + 1]);
}

// The same block one output and one coefficient at a time, for long masks.
void generic_block(uint window, uint target) {
  for (int k = 0; k < BLOCK; ++k) {
    SCALAR acc[4] = SCALAR[4](SCALAR(0), SCALAR(0), SCALAR(0), SCALAR(0));
    // j such that 0 <= ARITY*(PRE - j) + k < K (the first j rounded up)
    for (int j = max(0, (ARITY * PRE + k - K + ARITY) / ARITY); j <= (ARITY * PRE + k) / ARITY;
         ++j) {
      const SCALAR c = coefficient(ARITY * PRE + k - ARITY * j);
      for (int d = 0; d < DIM; ++d) acc[d] += c * load_scalar((window + uint(j)) * uint(DIM) + uint(d) - p.in_base);
    }
    for (int d = 0; d < DIM; ++d) out_s[(target + uint(k)) * uint(DIM) + uint(d) - p.out_base] = acc[d];
  }
}

void main() {
  const uint gid = gl_GlobalInvocationID.x;
  if (gid >= p.block_count) return;
  uint window, target;  // the block's first input position and first output position
  if (BATCH) {
    const uvec2 start = block_start(p.block_first + gid - p.starts_base);
    window = start.x;
    target = start.y;
  } else {
    window = p.first_window + gid * uint(BLOCK / ARITY);
    target = p.first_output + gid * uint(BLOCK);
  }
  if (FAST) unrolled_block(window, target);
  else generic_block(window, target);
}
