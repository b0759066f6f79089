// The curve family's device plan: slots, windows, blocks and their dispatches (plan.hpp).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "kernel_params.h"
#include "plan.hpp"
#include "plan_checks.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

using namespace plan_detail;

namespace {

// Points of one curve after a step: A*N closed, A*N - K + A open (may be <= 0).
std::int64_t next_size(std::int64_t n, const MaskStep& step, bool closed) {
  return closed ? step.arity * n : step.arity * n - step.shrink();
}

std::uint64_t curve_of_block(const std::vector<std::uint32_t>& blocks, std::uint64_t b) {
  return static_cast<std::uint64_t>(
      std::upper_bound(blocks.begin(), blocks.end(), static_cast<std::uint32_t>(b)) -
      blocks.begin() - 1);
}

MaskBlockGeometry geometry(const MaskLevelPlan& in, const MaskLevelPlan& out, std::size_t c,
                           bool closed, const MaskStep& step) {
  const std::int64_t shift = closed ? 0 : step.shrink();
  return {in.starts[c], out.starts[c] - shift, out.block_base[c], step.arity, step.pre, step.block};
}

// Cuts the making of `out` from `in` into dispatches of whole blocks, each as long as the
// binding range and the group-count limit allow; refused when not even one block fits.
std::optional<PlanRefusal> mask_dispatches(const MaskLevelPlan& in, MaskLevelPlan& out,
                                           const std::vector<std::uint32_t>& closed,
                                           const MaskStep& step, std::uint64_t point_bytes,
                                           const PlanLimits& limits) {
  const std::int64_t B = step.block;
  const auto per_binding = static_cast<std::int64_t>(points_per_binding(limits, point_bytes));
  const std::uint64_t max_blocks = std::uint64_t{limits.max_groups} * limits.local_size;
  const std::size_t curves = closed.size();

  std::size_t c = 0;
  std::uint64_t q = 0;  // the next block to place: block q of curve c
  while (c < curves) {
    MaskDispatch dispatch;
    dispatch.block_first = out.blocks[c] + static_cast<std::uint32_t>(q);
    const MaskBlockGeometry first = geometry(in, out, c, closed[c] != 0, step);
    const std::int64_t in_first = first.window(q), out_first = first.output(q);
    std::uint64_t blocks = 0;
    // Whole curves while they fit, then as many blocks of the next curve as fit.
    while (c < curves) {
      const MaskBlockGeometry g = geometry(in, out, c, closed[c] != 0, step);
      const std::uint64_t n = out.blocks[c + 1] - out.blocks[c];
      // The last block q_end - 1 fits if its window and its outputs stay within one binding.
      auto fits = [&](std::uint64_t q_end) {
        return g.window(q_end - 1) + step.load - in_first <= per_binding &&
               g.output(q_end - 1) + B - out_first <= per_binding &&
               blocks + (q_end - q) <= max_blocks;
      };
      if (fits(n)) {
        blocks += n - q;
        ++c;
        q = 0;
        continue;
      }
      std::uint64_t lo = q, hi = n;  // largest q_end in (q, n) that fits, by bisection
      while (hi - lo > 1) {
        const std::uint64_t mid = (lo + hi) / 2;
        (fits(mid) ? lo : hi) = mid;
      }
      if (lo > q) {
        blocks += lo - q;
        q = lo;
      }
      break;
    }
    if (blocks == 0)
      return PlanRefusal{"the device limits leave no room for one dispatch of this mask", 0};
    dispatch.block_count = static_cast<std::uint32_t>(blocks);
    // The dispatch's last block and its extents.
    const std::uint64_t last = dispatch.block_first + blocks - 1;
    const std::uint64_t c_last = curve_of_block(out.blocks, last);
    const MaskBlockGeometry g = geometry(in, out, c_last, closed[c_last] != 0, step);
    const std::uint64_t q_last = last - out.blocks[c_last];
    dispatch.in_first = static_cast<std::uint64_t>(in_first);
    dispatch.in_count = static_cast<std::uint64_t>(g.window(q_last) + step.load - in_first);
    dispatch.out_first = static_cast<std::uint64_t>(out_first);
    dispatch.out_count = static_cast<std::uint64_t>(g.output(q_last) + B - out_first);
    dispatch.first_curve =
        static_cast<std::uint32_t>(curve_of_block(out.blocks, dispatch.block_first));
    dispatch.last_curve = static_cast<std::uint32_t>(c_last);
    out.dispatches.push_back(dispatch);
  }
  return std::nullopt;
}

}  // namespace

MaskBlockGeometry mask_block_geometry(const MaskPlan& plan, int level, std::size_t c) {
  const MaskLevelPlan& out = plan.levels[static_cast<std::size_t>(level)];
  return geometry(plan.levels[static_cast<std::size_t>(out.from)], out, c, plan.closed[c] != 0,
                  plan.steps[static_cast<std::size_t>(out.step)]);
}

int min_mask_block(int dim) {
  // 16 outputs of 4 coordinates are 16 vec4s live in a lane until its stores, twice 2-D's 8:
  // on llvmpipe the 4-D single level of degrees 2 and 3 ran 1.1x slower so (degrees 1
  // and 5 ran as fast).
  return dim == 4 ? SUBDIV_MASK_BLOCK / 2 : SUBDIV_MASK_BLOCK;
}

int one_level_block(int support, int dim, Precision precision) {
  // A mask of 7 to 10 taps reads 6 vec4s of 2-D points for the 8 vec4s of a block of 16, 8
  // for 12 in a block of 24: on llvmpipe the single level of those masks ran 2-7 % faster in
  // blocks of 24 (12 in 4-D). Shorter masks gained nothing; longer ones, whose windows keep
  // more values live, and float64, twice the registers, ran slower.
  const bool wide = support >= 7 && support <= 10 && (dim == 2 || dim == 4);
  const int block = min_mask_block(dim);
  return wide && precision == Precision::F32 ? block + block / 2 : block;
}

MaskStep mask_step(const MaskScheme& scheme, int levels, int dim, int min_block) {
  const int A = alignment_for(dim);
  MaskStep step;
  step.levels = levels;
  step.arity = 1 << levels;
  // Consecutive blocks' windows start block/arity points apart: whole vec4s when that is a
  // multiple of the alignment.
  step.block = std::max(min_block > 0 ? min_block : min_mask_block(dim), step.arity * A);
  step.mask = scheme.multi_level_mask(levels);
  // Output m reads n from ceil((m - K + 1)/arity) to floor(m/arity): a block from m0 reads
  // m0/arity - (K-1)/arity .. m0/arity + block/arity - 1.
  step.pre = round_up_to((step.support() - 1) / step.arity, A);
  step.load = round_up_to(step.pre + step.block / step.arity, A);
  return step;
}

MaskWindow mask_window(const std::vector<MaskStep>& steps, int dim) {
  MaskWindow w;
  w.block = min_mask_block(dim);
  const int A = alignment_for(dim);
  int pre = 0, arity = 2;
  for (const MaskStep& step : steps) {
    pre = std::max(pre, step.pre);
    arity = std::max(arity, step.arity);
    w.block = std::max(w.block, step.block);
  }
  w.alignment = A;
  // A closed curve's blocks make outputs m = -P .. O+Q-1 (P = ghost_before, Q = ghost_after;
  // the last block may make a few more). The next step's blocks (arity a), from m0 = -P up to
  // aO + Q - 1, read inputs from -(P/a + pre) to O + (Q + B - 2)/a (B its block): those are
  // made when P >= 2 pre (a = 2; larger a need less) and Q >= B. P is a multiple of a*A so that
  // the first window starts aligned (m0/a a multiple of A).
  w.ghost_before = round_up_to(2 * pre, arity * A);
  w.ghost_after = w.block;
  w.lead_in = round_up_to(A + pre, 8);
  int load = 0;
  for (const MaskStep& step : steps) load = std::max(load, step.load);
  w.read_after = load;
  return w;
}

int input_room_before(const MaskWindow& w, bool closed) { return closed ? w.ghost_before : 0; }

int input_room_after(const MaskWindow& w, bool closed) { return closed ? w.ghost_after : 0; }

bool unroll_mask_kernel(int support, std::uint64_t outputs_over_levels,
                        const KernelPolicy& policy) {
  return support <= SUBDIV_MASK_MAX_FAST_SUPPORT && outputs_over_levels >= policy.unroll_from;
}

int mask_fusion_levels(const MaskScheme& scheme, int dim, const KernelPolicy& policy) {
  const int most = std::clamp(policy.most_fused_levels, 1, 4);
  // One more level while the step that would make them fits the unrolled kernel: its mask
  // within the tap constants, its block within the largest (mask_step sizes both).
  int g = 1;
  while (scheme.support() >= 1 && g < most) {
    const MaskStep next = mask_step(scheme, g + 1, dim);
    if (next.support() > SUBDIV_MASK_MAX_FAST_SUPPORT || next.block > SUBDIV_MASK_MAX_BLOCK) break;
    ++g;
  }
  return g;
}

void check_open_curves(const MaskScheme& scheme, const CurveBatch& batch, int levels) {
  if (levels == 0) return;
  const int support = scheme.support();
  for (std::size_t c = 0; c < batch.curve_count(); ++c) {
    const auto n = static_cast<std::int64_t>(batch.curve_size(c));
    // An open curve needs N > K - 2 points to be refined: with fewer its valid domain [k, N]
    // is empty and its levels shrink away (docs/conventions.md).
    if (!batch.closed[c] && n <= support - 2)
      throw InputError("curves[" + std::to_string(c) + "]: an open curve of " + std::to_string(n) +
                       " points cannot be refined by " + scheme.name + "; it needs at least " +
                       std::to_string(support - 1) + " points");
  }
}

PlanOutcome<MaskPlan> try_plan_mask(const MaskScheme& scheme, const CurveBatch& batch, int levels,
                                    Precision precision, const PlanLimits& limits, bool fuse,
                                    const KernelPolicy& policy) {
  MaskPlan plan;
  plan.dim = batch.dim;
  plan.support = scheme.support();
  // The steps: one level, and when fused, groups of G levels from the last and the L mod G
  // levels before them (see MaskPlan::steps).
  plan.step_levels =
      fuse && levels >= 2 ? std::min(mask_fusion_levels(scheme, plan.dim, policy), levels) : 1;
  plan.steps.push_back(
      mask_step(scheme, 1, plan.dim, one_level_block(plan.support, plan.dim, precision)));
  if (levels % plan.step_levels > 1)
    plan.steps.push_back(mask_step(scheme, levels % plan.step_levels, plan.dim));
  if (plan.step_levels > 1) plan.steps.push_back(mask_step(scheme, plan.step_levels, plan.dim));
  const auto step_of = [&](int g) {
    for (std::size_t i = 0; i < plan.steps.size(); ++i)
      if (plan.steps[i].levels == g) return static_cast<int>(i);
    throw std::logic_error("try_plan_mask: no step of " + std::to_string(g) + " levels");
  };
  plan.window = mask_window(plan.steps, plan.dim);
  plan.scalar_bytes = precision == Precision::F32 ? 4 : 8;
  const std::size_t curves = batch.curve_count();
  plan.closed.assign(batch.closed.begin(), batch.closed.end());
  const std::uint64_t point_bytes = static_cast<std::uint64_t>(plan.dim) * plan.scalar_bytes;

  check_open_curves(scheme, batch, levels);
  std::vector<std::int64_t> sizes(curves);
  for (std::size_t c = 0; c < curves; ++c)
    sizes[c] = static_cast<std::int64_t>(batch.curve_size(c));
  {
    // What all levels hold, in floating point so that absurd level counts cannot overflow:
    // refused up front with the size the job would need.
    double total = 0;
    for (std::size_t c = 0; c < curves; ++c) {
      double n = static_cast<double>(sizes[c]);
      for (int level = 0; level <= levels; ++level) {
        total += n;
        n = batch.closed[c] ? 2 * n : 2 * n - plan.support + 2;
      }
    }
    if (auto refusal = total_estimate_refusal(total * static_cast<double>(point_bytes), limits))
      return *refusal;
  }
  const MaskWindow& w = plan.window;
  const auto align = static_cast<std::uint64_t>(w.alignment);
  // Every curve's first block starts on a 64-byte line, and so does every block after it (every
  // block of the plan is whole lines, block * dim float32s a multiple of 16): lanes that began
  // their stores mid-line made the fused steps 1.2x slower on llvmpipe.
  // `line` points are whole vec4s too, so windows stay aligned.
  const std::uint64_t line = std::lcm(align, 64 / std::gcd(point_bytes, std::uint64_t{64}));
  const MaskStep& one = plan.steps[0];
  for (int level = 0; level <= levels; ++level) {
    MaskLevelPlan lp;
    if (level > 0) {
      // Groups counted from the last level: L, L - G, ... are stored, each made from the level
      // G before it (the first from level 0). Their sizes are those of that many single levels
      // (A = 2^g and K' = (2^g - 1)(K - 1) + 1 agree).
      lp.stored = (levels - level) % plan.step_levels == 0;
      if (lp.stored) {
        lp.from = std::max(0, level - plan.step_levels);
        lp.step = step_of(level - lp.from);
      }
    }
    lp.offsets.resize(curves + 1, 0);
    std::uint64_t total = 0;
    for (std::size_t c = 0; c < curves; ++c) {
      total += static_cast<std::uint64_t>(sizes[c]);
      lp.offsets[c + 1] = static_cast<std::uint32_t>(total);
    }
    lp.points = total;
    if (lp.stored) {
      const MaskStep& step = plan.steps[static_cast<std::size_t>(lp.step)];
      std::int64_t early = 0;  // how far before its output 0 an open curve's first block starts
      if (level > 0) {
        // An open curve's first block starts at the largest m0 <= shrink (its output 0) whose
        // window is aligned (m0/A = -open_offset of the input, mod alignment); its outputs are
        // then aligned if the data lies (shrink - m0) mod alignment past an aligned position.
        const std::int64_t phase = step.shrink() + step.arity * plan.levels[lp.from].open_offset;
        early = modulo(phase, step.arity * w.alignment);
        lp.open_offset = static_cast<int>(modulo(early, w.alignment));
        lp.block_base.resize(curves);
        for (std::size_t c = 0; c < curves; ++c)
          lp.block_base[c] =
              static_cast<std::int32_t>(batch.closed[c] ? -w.ghost_before : step.shrink() - early);
      }
      // The slots, back to back (see MaskWindow): in level 0 the data, with a closed curve's
      // ghosts around it, on whole vec4s; in a level made by a step, the curve's blocks, the
      // first of them on a line (its early outputs or ghosts before the data). No room between
      // slots is left: the windows' reach past a curve's slot falls into its neighbours' (or the
      // slack at the buffer's ends), which only outputs outside the result read. Gaps between
      // slots made a batch of 16-point curves 1.3x slower on llvmpipe.
      const bool written = level > 0;
      const auto ghosts_before = static_cast<std::uint64_t>(w.ghost_before);
      const auto ghosts_after = static_cast<std::uint64_t>(w.ghost_after);
      lp.starts.resize(curves, 0);
      if (written) lp.blocks.resize(curves + 1, 0);
      std::uint64_t device = static_cast<std::uint64_t>(w.lead_in);
      for (std::size_t c = 0; c < curves; ++c) {
        const auto n = static_cast<std::uint64_t>(sizes[c]);
        const bool closed = batch.closed[c] != 0;
        if (!written) {
          const std::uint64_t slot = round_up(device, align);
          lp.starts[c] = static_cast<std::uint32_t>(slot + (closed ? ghosts_before : 0));
          device = lp.starts[c] + n + (closed ? ghosts_after : 0);
        } else {
          // Closed curves: blocks over m = -P .. O+Q-1 (the ghosts are outputs too). Open
          // curves: blocks from their base over the valid outputs m = shrink .. shrink + O - 1.
          const auto o = static_cast<std::int64_t>(n);
          const std::int64_t end = closed ? o + w.ghost_after : o + step.shrink();
          const auto blocks =
              static_cast<std::uint32_t>((end - lp.block_base[c] + step.block - 1) / step.block);
          lp.blocks[c + 1] = lp.blocks[c] + blocks;
          const std::uint64_t slot = round_up(device, line);
          lp.starts[c] = static_cast<std::uint32_t>(
              slot + (closed ? ghosts_before : static_cast<std::uint64_t>(early)));
          device = slot + std::uint64_t{blocks} * static_cast<std::uint64_t>(step.block);
        }
        if (device * static_cast<std::uint64_t>(plan.dim) > kMaxScalarsPerLevel)
          return *level_capacity_refusal(level, device, plan.dim, plan.scalar_bytes, limits);
      }
      device = round_up(device + static_cast<std::uint64_t>(w.read_after),
                        static_cast<std::uint64_t>(w.block));
      lp.device_points = device;
      if (auto refusal = level_capacity_refusal(level, device, plan.dim, plan.scalar_bytes, limits))
        return *refusal;
    }
    plan.levels.push_back(std::move(lp));
    if (level < levels)
      for (std::size_t c = 0; c < curves; ++c)
        sizes[c] = next_size(sizes[c], one, batch.closed[c] != 0);
  }

  std::uint64_t bytes = 0;
  for (int level = 1; level <= levels; ++level) {
    MaskLevelPlan& lp = plan.levels[level];
    if (!lp.stored) continue;
    const MaskStep& step = plan.steps[static_cast<std::size_t>(lp.step)];
    if (auto refusal =
            mask_dispatches(plan.levels[lp.from], lp, plan.closed, step, point_bytes, limits))
      return *refusal;
    // The mask's bits, and where each block's window and outputs start (two uints; see
    // backend.cpp).
    bytes +=
        round_up(step.support() * plan.scalar_bytes, 256) + round_up(lp.blocks.back() * 8, 256);
  }
  for (const MaskLevelPlan& lp : plan.levels)
    bytes += round_up(lp.device_points * point_bytes, 256);
  plan.device_bytes = bytes;
  if (auto refusal = total_refusal(bytes, limits)) return *refusal;
  // Every level counts, stored or not, as in the choice the chunks of a stream take; a fused
  // step is there only if it is short enough to unroll (mask_fusion_levels), so the scheme's
  // support decides.
  std::uint64_t outputs = 0;
  for (std::size_t l = 1; l < plan.levels.size(); ++l) outputs += plan.levels[l].points;
  plan.unrolled = unroll_mask_kernel(plan.support, outputs, policy);
  return plan;
}

}  // namespace subdiv
