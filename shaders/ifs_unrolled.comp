#version 450
// One IFS level, unrolled: each invocation refines GROUP consecutive parent pieces. It loads them
// as whole vec4s, computes each distinct new point of the stacked matrix (ROWS of them) once per
// parent, and stores the m children (child j of parent t is piece t*m + j, vertex v of it is
// row SLOT(j*R + v)) as whole vec4s; for an indexed mesh's last level it stores the distinct
// rows themselves. GROUP is chosen so that GROUP parents fill whole vec4s, in and out; the
// level buffers are padded to whole groups. The weights and the slots are specialization
// constants, so every index is a compile-time constant once the loops are unrolled and
// everything lives in registers; the matrix form of a scheme is the stacked form with
// ROWS = m*R. Schemes too large for this use ifs_level.comp.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "scalar.glsl"
#include "words.glsl"
#include "kernel_params.h"
#include "spec_constants.h"

layout(local_size_x_id = SUBDIV_SC_LOCAL_SIZE) in;
layout(constant_id = SUBDIV_SC_IFS_DIM) const int DIM = 2;     // coordinates per point
layout(constant_id = SUBDIV_SC_IFS_TUPLE) const int R = 3;     // points per piece
layout(constant_id = SUBDIV_SC_IFS_MAPS) const int M = 3;      // maps
layout(constant_id = SUBDIV_SC_IFS_ROWS) const int ROWS = 9;   // distinct new points per parent
layout(constant_id = SUBDIV_SC_IFS_GROUP) const int GROUP = 2; // parents per invocation
// Points stored per parent: its children's, M*R, each copied from its row SLOT(s); or, for an
// indexed mesh's last level, each distinct row once (OUTS = ROWS, SLOT(s) = s).
layout(constant_id = SUBDIV_SC_IFS_OUTS) const int OUTS = 9;
// Whether SLOT(s) = s for every s (an indexed mesh's last level; the matrix form): then the
// points stored are the rows in order, and each vec4 is stored as soon as its four scalars are
// computed, so that no row stays live until the end.
layout(constant_id = SUBDIV_SC_IFS_DIRECT) const bool DIRECT = false;
// Whether every group's output starts on a 64-byte line whatever OUT_SCALARS: a last level
// (out_stride whole lines) in a pipeline no other level shares, an indexed mesh's or a large
// one's of groups of an odd number of vec4s (VulkanBackend::prepare).
layout(constant_id = SUBDIV_SC_IFS_WHOLE_LINES) const bool WHOLE_LINES = false;
#define W(n) layout(constant_id = SUBDIV_SC_IFS_WEIGHT_BASE + n) const SCALAR W##n = SCALAR(0);
#define SLOT(n) layout(constant_id = SUBDIV_SC_IFS_SLOT_BASE + n) const int SLOT##n = 0;
W(0)
W(1)
W(2)
W(3)
W(4)
W(5)
W(6)
W(7)
W(8)
W(9)
W(10)
W(11)
W(12)
W(13)
W(14)
W(15)
W(16)
W(17)
W(18)
W(19)
W(20)
W(21)
W(22)
W(23)
W(24)
W(25)
W(26)
W(27)
W(28)
W(29)
W(30)
W(31)
W(32)
W(33)
W(34)
W(35)
W(36)
W(37)
W(38)
W(39)
W(40)
W(41)
W(42)
W(43)
W(44)
W(45)
W(46)
W(47)
W(48)
W(49)
W(50)
W(51)
W(52)
W(53)
W(54)
W(55)
W(56)
W(57)
W(58)
W(59)
W(60)
W(61)
W(62)
W(63)
W(64)
W(65)
W(66)
W(67)
W(68)
W(69)
W(70)
W(71)
W(72)
W(73)
W(74)
W(75)
W(76)
W(77)
W(78)
W(79)
W(80)
W(81)
W(82)
W(83)
W(84)
W(85)
W(86)
W(87)
W(88)
W(89)
W(90)
W(91)
W(92)
W(93)
W(94)
W(95)
W(96)
W(97)
W(98)
W(99)
W(100)
W(101)
W(102)
W(103)
W(104)
W(105)
W(106)
W(107)
W(108)
W(109)
W(110)
W(111)
W(112)
W(113)
W(114)
W(115)
W(116)
W(117)
W(118)
W(119)
W(120)
W(121)
W(122)
W(123)
W(124)
W(125)
W(126)
W(127)
SLOT(0)
SLOT(1)
SLOT(2)
SLOT(3)
SLOT(4)
SLOT(5)
SLOT(6)
SLOT(7)
SLOT(8)
SLOT(9)
SLOT(10)
SLOT(11)
SLOT(12)
SLOT(13)
SLOT(14)
SLOT(15)
SLOT(16)
SLOT(17)
SLOT(18)
SLOT(19)
SLOT(20)
SLOT(21)
SLOT(22)
SLOT(23)
SLOT(24)
SLOT(25)
SLOT(26)
SLOT(27)
SLOT(28)
SLOT(29)
SLOT(30)
SLOT(31)
SLOT(32)
SLOT(33)
SLOT(34)
SLOT(35)
SLOT(36)
SLOT(37)
SLOT(38)
SLOT(39)
SLOT(40)
SLOT(41)
SLOT(42)
SLOT(43)
SLOT(44)
SLOT(45)
SLOT(46)
SLOT(47)
SLOT(48)
SLOT(49)
SLOT(50)
SLOT(51)
SLOT(52)
SLOT(53)
SLOT(54)
SLOT(55)
SLOT(56)
SLOT(57)
SLOT(58)
SLOT(59)
SLOT(60)
SLOT(61)
SLOT(62)
SLOT(63)

const int IN_SCALARS = GROUP * R * DIM;
const int OUT_SCALARS = GROUP * OUTS * DIM;

layout(push_constant) uniform Push { IfsUnrolledParams p; };

SCALAR weight(int i) {
  switch (i) { case 0: return W0; case 1: return W1; case 2: return W2; case 3: return W3; case 4: return W4; case 5: return W5; case 6: return W6; case 7: return W7; case 8: return W8; case 9: return W9; case 10: return W10; case 11: return W11; case 12: return W12; case 13: return W13; case 14: return W14; case 15: return W15; case 16: return W16; case 17: return W17; case 18: return W18; case 19: return W19; case 20: return W20; case 21: return W21; case 22: return W22; case 23: return W23; case 24: return W24; case 25: return W25; case 26: return W26; case 27: return W27; case 28: return W28; case 29: return W29; case 30: return W30; case 31: return W31; case 32: return W32; case 33: return W33; case 34: return W34; case 35: return W35; case 36: return W36; case 37: return W37; case 38: return W38; case 39: return W39; case 40: return W40; case 41: return W41; case 42: return W42; case 43: return W43; case 44: return W44; case 45: return W45; case 46: return W46; case 47: return W47; case 48: return W48; case 49: return W49; case 50: return W50; case 51: return W51; case 52: return W52; case 53: return W53; case 54: return W54; case 55: return W55; case 56: return W56; case 57: return W57; case 58: return W58; case 59: return W59; case 60: return W60; case 61: return W61; case 62: return W62; case 63: return W63; case 64: return W64; case 65: return W65; case 66: return W66; case 67: return W67; case 68: return W68; case 69: return W69; case 70: return W70; case 71: return W71; case 72: return W72; case 73: return W73; case 74: return W74; case 75: return W75; case 76: return W76; case 77: return W77; case 78: return W78; case 79: return W79; case 80: return W80; case 81: return W81; case 82: return W82; case 83: return W83; case 84: return W84; case 85: return W85; case 86: return W86; case 87: return W87; case 88: return W88; case 89: return W89; case 90: return W90; case 91: return W91; case 92: return W92; case 93: return W93; case 94: return W94; case 95: return W95; case 96: return W96; case 97: return W97; case 98: return W98; case 99: return W99; case 100: return W100; case 101: return W101; case 102: return W102; case 103: return W103; case 104: return W104; case 105: return W105; case 106: return W106; case 107: return W107; case 108: return W108; case 109: return W109; case 110: return W110; case 111: return W111; case 112: return W112; case 113: return W113; case 114: return W114; case 115: return W115; case 116: return W116; case 117: return W117; case 118: return W118; case 119: return W119; case 120: return W120; case 121: return W121; case 122: return W122; case 123: return W123; case 124: return W124; case 125: return W125; case 126: return W126; default: return W127; }
}

int slot(int i) {
  switch (i) { case 0: return SLOT0; case 1: return SLOT1; case 2: return SLOT2; case 3: return SLOT3; case 4: return SLOT4; case 5: return SLOT5; case 6: return SLOT6; case 7: return SLOT7; case 8: return SLOT8; case 9: return SLOT9; case 10: return SLOT10; case 11: return SLOT11; case 12: return SLOT12; case 13: return SLOT13; case 14: return SLOT14; case 15: return SLOT15; case 16: return SLOT16; case 17: return SLOT17; case 18: return SLOT18; case 19: return SLOT19; case 20: return SLOT20; case 21: return SLOT21; case 22: return SLOT22; case 23: return SLOT23; case 24: return SLOT24; case 25: return SLOT25; case 26: return SLOT26; case 27: return SLOT27; case 28: return SLOT28; case 29: return SLOT29; case 30: return SLOT30; case 31: return SLOT31; case 32: return SLOT32; case 33: return SLOT33; case 34: return SLOT34; case 35: return SLOT35; case 36: return SLOT36; case 37: return SLOT37; case 38: return SLOT38; case 39: return SLOT39; case 40: return SLOT40; case 41: return SLOT41; case 42: return SLOT42; case 43: return SLOT43; case 44: return SLOT44; case 45: return SLOT45; case 46: return SLOT46; case 47: return SLOT47; case 48: return SLOT48; case 49: return SLOT49; case 50: return SLOT50; case 51: return SLOT51; case 52: return SLOT52; case 53: return SLOT53; case 54: return SLOT54; case 55: return SLOT55; case 56: return SLOT56; case 57: return SLOT57; case 58: return SLOT58; case 59: return SLOT59; case 60: return SLOT60; case 61: return SLOT61; case 62: return SLOT62; default: return SLOT63; }
}

VEC4 parents[IN_SCALARS / 4];  // the invocation's parents (module scope: read by row_scalar)

// Scalar o of the invocation's rows, o = (t * ROWS + q) * DIM + d: coordinate d of row q of
// parent t. Where DIRECT, the rows are the points stored, in order.
SCALAR row_scalar(int o) {
  const int t = o / (ROWS * DIM), q = (o / DIM) % ROWS, d = o % DIM;
  SCALAR acc = SCALAR(0);
  [[unroll]] for (int j = 0; j < R; ++j) {
    const int i = (t * R + j) * DIM + d;
    acc += weight(q * R + j) * parents[i / 4][i % 4];
  }
  return acc;
}

const int OUT_VECS = OUT_SCALARS / 4;
// The vec4s stored in pairs (store_vec4_pair), which must start on 32 bytes: all of them where
// a group is an even number of vec4s, since out_stride is then OUT_SCALARS or whole lines; all
// but the last of an odd number on whole lines; none otherwise (Sierpinski's groups of 9 or
// 27 vec4s, packed in the levels before the last).
const int PAIRED = OUT_SCALARS % 8 == 0 ? OUT_VECS : WHOLE_LINES ? OUT_VECS / 2 * 2 : 0;

void main() {
  const uint gid = gl_GlobalInvocationID.x;
  if (gid >= p.group_count) return;
  const uint first = p.group_first + gid;  // in groups of GROUP parents

  const uint in_at = (first * uint(IN_SCALARS) - p.in_base) / 4u;
  [[unroll]] for (int v = 0; v < IN_SCALARS / 4; ++v) parents[v] = load_vec4(in_at + uint(v));

  // p.out_stride: GROUP*OUTS*DIM (packed), or more, to whole 64-byte lines, in a last level.
  const uint out_at = (first * p.out_stride - p.out_base) / 4u;
  if (DIRECT) {
    [[unroll]] for (int v = 0; v < PAIRED; v += 2) {
      VEC4 c[2];
      [[unroll]] for (int k = 0; k < 8; ++k) c[k / 4][k % 4] = row_scalar(4 * v + k);
      store_vec4_pair(out_at + uint(v), c[0], c[1]);
    }
    [[unroll]] for (int v = PAIRED; v < OUT_VECS; ++v) {
      VEC4 c;
      [[unroll]] for (int k = 0; k < 4; ++k) c[k] = row_scalar(4 * v + k);
      store_vec4(out_at + uint(v), c);
    }
    return;
  }

  SCALAR rows[GROUP * ROWS * DIM];
  [[unroll]] for (int o = 0; o < GROUP * ROWS * DIM; ++o) rows[o] = row_scalar(o);

  VEC4 children[OUT_VECS];
  [[unroll]] for (int t = 0; t < GROUP; ++t)
    [[unroll]] for (int s = 0; s < OUTS; ++s)
      [[unroll]] for (int d = 0; d < DIM; ++d) {
        const int o = (t * OUTS + s) * DIM + d;
        children[o / 4][o % 4] = rows[(t * ROWS + slot(s)) * DIM + d];
      }
  [[unroll]] for (int v = 0; v < PAIRED; v += 2)
    store_vec4_pair(out_at + uint(v), children[v], children[v + 1]);
  [[unroll]] for (int v = PAIRED; v < OUT_VECS; ++v) store_vec4(out_at + uint(v), children[v]);
}
