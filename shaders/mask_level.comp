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
// load of its block's positions.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "scalar.glsl"
#include "words.glsl"
#include "kernel_params.h"
#include "spec_constants.h"

layout(local_size_x_id = SUBDIV_SC_LOCAL_SIZE) in;
layout(constant_id = SUBDIV_SC_MASK_DIM) const int DIM = 2;        // coordinates per point
layout(constant_id = SUBDIV_SC_MASK_SUPPORT) const int K = 4;      // mask length
layout(constant_id = SUBDIV_SC_MASK_PRE) const int PRE = 2;        // window points before m0/A
layout(constant_id = SUBDIV_SC_MASK_LOAD) const int LOAD = 8;      // window points (whole vec4s)
layout(constant_id = SUBDIV_SC_MASK_FAST) const bool FAST = true;  // K <= 96: unrolled with the mask below
layout(constant_id = SUBDIV_SC_MASK_BATCH) const bool BATCH = true; // block starts from the buffer, else one curve
layout(constant_id = SUBDIV_SC_MASK_ARITY) const int ARITY = 2;    // outputs per input: 2^g for g levels
layout(constant_id = SUBDIV_SC_MASK_BLOCK) const int BLOCK = SUBDIV_MASK_BLOCK;  // outputs per invocation
#define S(n) layout(constant_id = SUBDIV_SC_MASK_TAP_BASE + n) const SCALAR S##n = SCALAR(0);
S(0)
S(1)
S(2)
S(3)
S(4)
S(5)
S(6)
S(7)
S(8)
S(9)
S(10)
S(11)
S(12)
S(13)
S(14)
S(15)
S(16)
S(17)
S(18)
S(19)
S(20)
S(21)
S(22)
S(23)
S(24)
S(25)
S(26)
S(27)
S(28)
S(29)
S(30)
S(31)
S(32)
S(33)
S(34)
S(35)
S(36)
S(37)
S(38)
S(39)
S(40)
S(41)
S(42)
S(43)
S(44)
S(45)
S(46)
S(47)
S(48)
S(49)
S(50)
S(51)
S(52)
S(53)
S(54)
S(55)
S(56)
S(57)
S(58)
S(59)
S(60)
S(61)
S(62)
S(63)
S(64)
S(65)
S(66)
S(67)
S(68)
S(69)
S(70)
S(71)
S(72)
S(73)
S(74)
S(75)
S(76)
S(77)
S(78)
S(79)
S(80)
S(81)
S(82)
S(83)
S(84)
S(85)
S(86)
S(87)
S(88)
S(89)
S(90)
S(91)
S(92)
S(93)
S(94)
S(95)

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
