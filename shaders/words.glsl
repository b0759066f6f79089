// The kernels' level buffers (bindings 0 and 1) and how a VEC4 moves in and out of them.
//
// Every kernel reads and writes whole VEC4s. The float32 variant built with SUBDIV_WORDS64
// (kernels named *_f32w) moves each vec4 as two 64-bit words instead of four 32-bit ones:
// the bits and the addresses are the same, only the access is wider. On llvmpipe, which turns
// every component of a buffer access into a scalar load or store of its own for each lane,
// that halves the accesses (a copy shader: 11 -> 15 GB/s); GPUs coalesce either way, so the
// engine uses it on CPU devices (VulkanBackend::words64). It needs shaderInt64. Built with
// SUBDIV_TEXEL_IN (*_f32t: with 64-bit words out; *_f64t), a kernel reads its input as
// texels instead (below).
// Include it before any declaration: it may enable an extension.
#if defined(SUBDIV_WORDS64) && !defined(SUBDIV_F64)
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#define SUBDIV_WORDS64_ENABLED 1  // for kernels with other buffers to read as 64-bit words
#endif

// ---- input: binding 0 ----
#ifdef SUBDIV_TEXEL_IN
// The texel-input variants: binding 0 is a uniform texel buffer of R32G32B32A32_UINT texels,
// one vec4 or half a dvec4 each. llvmpipe fetches the texels of all lanes with one gather,
// where a storage-buffer load is a scalar load per lane and component whose value it then
// moves into the lane's slot through memory, a store-forwarding stall each time; a
// 1:2 expand shader ran 2.5x faster reading texels.
layout(set = 0, binding = 0) uniform usamplerBuffer in_texels;
#ifdef SUBDIV_F64
VEC4 load_vec4(uint i) {
  const uvec4 a = texelFetch(in_texels, int(2u * i)), b = texelFetch(in_texels, int(2u * i + 1u));
  return VEC4(packDouble2x32(a.xy), packDouble2x32(a.zw), packDouble2x32(b.xy),
              packDouble2x32(b.zw));
}

SCALAR load_scalar(uint i) {
  const uvec4 t = texelFetch(in_texels, int(i / 2u));
  return packDouble2x32(i % 2u == 0u ? t.xy : t.zw);
}
#else
VEC4 load_vec4(uint i) { return uintBitsToFloat(texelFetch(in_texels, int(i))); }

SCALAR load_scalar(uint i) { return uintBitsToFloat(texelFetch(in_texels, int(i / 4u))[i % 4u]); }
#endif
#else
#ifdef SUBDIV_WORDS64_ENABLED
layout(std430, set = 0, binding = 0) readonly buffer In { u64vec2 in_words[]; };

VEC4 load_vec4(uint i) {
  const u64vec2 w = in_words[i];
  return vec4(uintBitsToFloat(unpackUint2x32(w.x)), uintBitsToFloat(unpackUint2x32(w.y)));
}
#else
layout(std430, set = 0, binding = 0) readonly buffer In { VEC4 in_vecs[]; };

VEC4 load_vec4(uint i) { return in_vecs[i]; }
#endif
// Binding 0 seen as scalars, for kernels that read single coordinates.
layout(std430, set = 0, binding = 0) readonly buffer InScalars { SCALAR in_s[]; };

SCALAR load_scalar(uint i) { return in_s[i]; }
#endif

// ---- output: binding 1 ----
// store_vec4_pair(i, a, b) stores vec4s i (even) and i + 1: in 64-bit words as one store of
// four words, whose per-lane loop on llvmpipe costs less per word than two stores of two
// (the mask kernel 5-10 % faster). Binding 1 starts on 32 bytes
// (PlanLimits::binding_alignment), so an even i is a whole u64vec4.
#ifdef SUBDIV_WORDS64_ENABLED
layout(std430, set = 0, binding = 1) writeonly buffer Out { u64vec2 out_words[]; };
layout(std430, set = 0, binding = 1) writeonly buffer OutPairs { u64vec4 out_word_quads[]; };

uint64_t word(vec2 v) { return packUint2x32(floatBitsToUint(v)); }

void store_vec4(uint i, vec4 v) { out_words[i] = u64vec2(word(v.xy), word(v.zw)); }

void store_vec4_pair(uint i, vec4 a, vec4 b) {
  out_word_quads[i / 2u] = u64vec4(word(a.xy), word(a.zw), word(b.xy), word(b.zw));
}
#else
layout(std430, set = 0, binding = 1) writeonly buffer Out { VEC4 out_vecs[]; };

void store_vec4(uint i, VEC4 v) { out_vecs[i] = v; }

void store_vec4_pair(uint i, VEC4 a, VEC4 b) {
  out_vecs[i] = a;
  out_vecs[i + 1u] = b;
}
#endif
