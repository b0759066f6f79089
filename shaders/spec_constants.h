// Specialization-constant ids, shared by the host (C++, which fills Specialization) and the
// shaders (GLSL, layout(constant_id = ...)): both include this file, so an id cannot drift
// between the two. Plain integer #defines, since GLSL needs constant expressions in layouts.
// The ranges of each kernel must not overlap; the host static_asserts that below.
#ifndef SUBDIV_SPEC_CONSTANTS_H
#define SUBDIV_SPEC_CONSTANTS_H

// Every kernel: the workgroup size (local_size_x_id), set by the host for each pipeline.
#define SUBDIV_SC_LOCAL_SIZE 0

// mask_level.comp
#define SUBDIV_SC_MASK_DIM 1      // coordinates per point
#define SUBDIV_SC_MASK_SUPPORT 2  // mask length K
#define SUBDIV_SC_MASK_PRE 3      // window points before m0/A
#define SUBDIV_SC_MASK_LOAD 4     // window points
#define SUBDIV_SC_MASK_FAST 5     // bool: unrolled, taps below
#define SUBDIV_SC_MASK_BATCH 6    // bool: block starts from a buffer, else one curve
#define SUBDIV_SC_MASK_ARITY 7    // outputs per input
#define SUBDIV_SC_MASK_BLOCK 8    // outputs per invocation
// Tap i of the mask is id TAP_BASE + i, i < SUBDIV_MASK_MAX_FAST_SUPPORT (kernel_params.h).
#define SUBDIV_SC_MASK_TAP_BASE 10

// ifs_unrolled.comp
#define SUBDIV_SC_IFS_DIM 1          // coordinates per point
#define SUBDIV_SC_IFS_TUPLE 2        // points per piece R
#define SUBDIV_SC_IFS_MAPS 3         // maps M
#define SUBDIV_SC_IFS_ROWS 4         // distinct new points per parent
#define SUBDIV_SC_IFS_GROUP 5        // parents per invocation
#define SUBDIV_SC_IFS_OUTS 6         // points stored per parent
#define SUBDIV_SC_IFS_DIRECT 7       // bool: rows stored as computed
#define SUBDIV_SC_IFS_WHOLE_LINES 8  // bool: every group's output starts on a 64-byte line
// Weight n of the stacked matrix is WEIGHT_BASE + n (n < SUBDIV_IFS_MAX_UNROLLED_WEIGHTS), the
// row of child slot n is SLOT_BASE + n (n < SUBDIV_IFS_MAX_UNROLLED_SLOTS).
#define SUBDIV_SC_IFS_WEIGHT_BASE 100
#define SUBDIV_SC_IFS_SLOT_BASE 300

// copy.comp and expand.comp (the ceiling kernels)
#define SUBDIV_SC_COPY_PER 1         // VEC4s per invocation
#define SUBDIV_SC_COPY_CONTIGUOUS 2  // bool as uint: a contiguous chunk per lane
#define SUBDIV_SC_EXPAND_PER 1       // outputs per input

#ifdef __cplusplus
#include "kernel_params.h"
static_assert(SUBDIV_SC_MASK_TAP_BASE > SUBDIV_SC_MASK_BLOCK, "taps after the sizes");
static_assert(SUBDIV_SC_IFS_WEIGHT_BASE > SUBDIV_SC_IFS_WHOLE_LINES, "weights after the sizes");
static_assert(SUBDIV_SC_IFS_WEIGHT_BASE + SUBDIV_IFS_MAX_UNROLLED_WEIGHTS <=
                  SUBDIV_SC_IFS_SLOT_BASE,
              "weights before the slots");
#endif

#endif
