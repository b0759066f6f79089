// The scalar type of a kernel variant: the build compiles every kernel twice, once as float
// and once with SUBDIV_F64 defined as double (needs shaderFloat64 on the device); some once
// more as float moved in 64-bit words (words.glsl).
#ifdef SUBDIV_F64
#define SCALAR double
#else
#define SCALAR float
#endif
#ifdef SUBDIV_F64
#define VEC4 dvec4
#else
#define VEC4 vec4
#endif
