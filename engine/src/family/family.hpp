// A family of refinement: what kind of thing is refined (curves by a mask, tuples of points by
// IFS matrices, ...) and everything about it that the shared machinery cannot know. Each level
// of every family is a linear operator on rows of points, b = S a: a banded convolution for
// curves, one block per tuple for pieces; the family says how big each level is, how the job
// is cut into chunks that reproduce it bit for bit, how it is planned on a device, and how its
// results are read and delivered.
//
// The shared machinery is written once over a family type F:
// - the streamer (streamer.hpp): chunk sizes within a memory limit, the split level, the
//   chunks run in turn while a writer thread delivers the previous one;
// - the refiner (refiner.cpp): checks, the whole-or-streamed decision, summaries;
// - the backends (refine_backend.hpp): the CPU reference and the Vulkan backend run a family's
// plans.
//
// A family type F provides (family/curves.hpp and family/pieces.hpp are the two today):
//   types     Scheme, Batch, Plan (the device plan), StreamPlan and Chunk (its cut), Result
//   unit      the name of what a stream counts ("points", "pieces")
//   check     check(scheme, batch, options), check_levels_fit(scheme, batch, levels)
//   sizes     outputs(scheme, batch, levels): units of the last level, in floating point
//             result_bytes(scheme, batch, levels): the last level in doubles
//             input_bytes(batch), unit_scalars(batch), smallest_chunk, chunk_cap(points, batch)
//   plan      plan(scheme, batch, levels, precision, limits, choice, policy) -> the Plan, or a
//             PlanRefusal (refusal.hpp); device_bytes(plan), plan_host_bytes(plan),
//             summary_level(plan, l)
//   stream    cut(scheme, batch, levels, chunk_units, step_levels) -> StreamPlan or refusal
//             split_shape, split_bytes, chunk_shape (sizes, for measuring), chunk_host_bytes,
//             same_cost (chunks measured once per distinct shape), chunk_input (with the data),
//             chunk_points, layout, deliver
//   reference refine_reference(scheme, batch, levels, all_levels)
#pragma once

#include <optional>

namespace subdiv {

// A job's kernel choice, made once for the whole job and taken by every chunk of it, so that
// the chunks compute exactly what the whole job would.
struct KernelChoice {
  bool fuse = false;  // levels fused where the plan can (groups of levels, pairs of levels)
  // The unrolled kernel where the scheme fits it; unset: as the plan of this job would choose.
  std::optional<bool> unroll;
  bool all_levels = false;  // every level returned (none may be fused away)
  bool indexed = false;     // pieces: the last level as an indexed mesh
};

}  // namespace subdiv
