#include "plan.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "kernel_params.h"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

namespace {

constexpr std::uint64_t kMaxScalarsPerLevel = std::numeric_limits<std::uint32_t>::max();

std::uint64_t round_up(std::uint64_t value, std::uint64_t alignment) {
  return (value + alignment - 1) / alignment * alignment;
}

void lower(std::uint64_t& limit, const std::optional<std::uint64_t>& to) {
  if (to) limit = std::min(limit, *to);
}

// Points of one curve after a step: A*N closed, A*N - K + A open (may be <= 0).
std::int64_t next_size(std::int64_t n, const MaskStep& step, bool closed) {
  return closed ? step.arity * n : step.arity * n - step.shrink();
}

int round_up_to(int v, int a) { return (v + a - 1) / a * a; }
int alignment_for(int dim) { return 4 / std::gcd(dim, 4); }

// x mod m in 0 .. m-1 for x of either sign.
std::int64_t modulo(std::int64_t x, std::int64_t m) { return ((x % m) + m) % m; }

// The points a binding of `max_bytes` holds once its start is aligned down.
std::uint64_t points_per_binding(const PlanLimits& limits, std::uint64_t point_bytes) {
  const std::uint64_t usable = limits.max_binding_bytes > 2 * limits.binding_alignment
                                   ? limits.max_binding_bytes - 2 * limits.binding_alignment
                                   : 0;
  return usable / point_bytes;
}

void check_level_capacity(int level, std::uint64_t points, int dim, std::size_t scalar_bytes,
                          const PlanLimits& limits) {
  const std::uint64_t scalars = points * static_cast<std::uint64_t>(dim);
  const std::uint64_t bytes = scalars * scalar_bytes;
  if (scalars > kMaxScalarsPerLevel)
    throw CapacityError("level " + std::to_string(level) + " has " + std::to_string(points) +
                            " points (" + format_bytes(bytes) +
                            "); one level holds at most 2^32 coordinates",
                        bytes);
  if (bytes > limits.max_allocation)
    throw CapacityError("level " + std::to_string(level) + " needs " + format_bytes(bytes) +
                            " in one buffer; the device allows " +
                            format_bytes(limits.max_allocation) + " per allocation",
                        bytes);
}

void check_total(std::uint64_t bytes, const PlanLimits& limits) {
  if (bytes > limits.memory)
    throw CapacityError("the job needs " + format_bytes(bytes) + " of memory; it may hold " +
                            format_bytes(limits.memory) + " (device memory or memory_limit)",
                        bytes);
}

void check_total_estimate(double bytes, const PlanLimits& limits) {
  if (bytes > static_cast<double>(limits.memory)) check_total(saturating_u64(bytes), limits);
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
// binding range and the group-count limit allow.
void mask_dispatches(const MaskLevelPlan& in, MaskLevelPlan& out,
                     const std::vector<std::uint32_t>& closed, const MaskStep& step,
                     std::uint64_t point_bytes, const PlanLimits& limits) {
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
      throw CapacityError("the device limits leave no room for one dispatch of this mask", 0);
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
}

}  // namespace

MaskBlockGeometry mask_block_geometry(const MaskPlan& plan, int level, std::size_t c) {
  const MaskLevelPlan& out = plan.levels[static_cast<std::size_t>(level)];
  return geometry(plan.levels[static_cast<std::size_t>(out.from)], out, c, plan.closed[c] != 0,
                  plan.steps[static_cast<std::size_t>(out.step)]);
}

PlanLimits PlanLimits::from_device(const DeviceInfo& device, bool texel_input) {
  PlanLimits limits;
  limits.max_binding_bytes = device.max_storage_buffer_range;
  limits.max_groups = device.max_workgroup_count_x;
  // At least 32 bytes: the kernels index bindings as (d)vec4 arrays from their start.
  limits.binding_alignment = std::max<std::uint64_t>(device.min_storage_offset_alignment, 32);
  if (texel_input) {  // 16-byte texels
    limits.max_binding_bytes =
        std::min(limits.max_binding_bytes, device.max_texel_buffer_elements * 16);
    limits.binding_alignment =
        std::max(limits.binding_alignment, device.min_texel_offset_alignment);
  }
  limits.max_allocation =
      device.max_allocation_size ? device.max_allocation_size : limits.max_allocation;
  limits.memory = device.device_memory;
  limits.local_size = std::min<std::uint32_t>(256, device.max_workgroup_size_x);
  return limits;
}

PlanLimits PlanLimits::unlimited(std::uint64_t memory) {
  PlanLimits limits;
  limits.max_binding_bytes = ~std::uint64_t{0} >> 2;
  limits.max_allocation = ~std::uint64_t{0} >> 2;
  limits.max_groups = ~std::uint32_t{0};
  limits.memory = memory;
  return limits;
}

PlanLimits PlanLimits::lowered(const Settings& settings) const {
  PlanLimits limits = *this;
  lower(limits.max_binding_bytes, settings.max_storage_range);
  std::uint64_t groups = limits.max_groups;
  lower(groups, settings.max_workgroup_count);
  limits.max_groups = static_cast<std::uint32_t>(groups);
  lower(limits.max_allocation, settings.max_allocation);
  lower(limits.memory, settings.device_memory);
  return limits;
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

MaskPlan plan_mask(const MaskScheme& scheme, const CurveBatch& batch, int levels,
                   Precision precision, const PlanLimits& limits, bool fuse,
                   const KernelPolicy& policy) {
  MaskPlan plan;
  plan.dim = batch.dim;
  plan.support = scheme.support();
  // The steps: one level, and when fused, groups of G levels from the last and the L mod G
  // levels before them (see MaskPlan::steps).
  plan.group =
      fuse && levels >= 2 ? std::min(mask_fusion_levels(scheme, plan.dim, policy), levels) : 1;
  plan.steps.push_back(
      mask_step(scheme, 1, plan.dim, one_level_block(plan.support, plan.dim, precision)));
  if (levels % plan.group > 1)
    plan.steps.push_back(mask_step(scheme, levels % plan.group, plan.dim));
  if (plan.group > 1) plan.steps.push_back(mask_step(scheme, plan.group, plan.dim));
  const auto step_of = [&](int g) {
    for (std::size_t i = 0; i < plan.steps.size(); ++i)
      if (plan.steps[i].levels == g) return static_cast<int>(i);
    throw std::logic_error("plan_mask: no step of " + std::to_string(g) + " levels");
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
    check_total_estimate(total * static_cast<double>(point_bytes), limits);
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
      lp.stored = (levels - level) % plan.group == 0;
      if (lp.stored) {
        lp.from = std::max(0, level - plan.group);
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
          check_level_capacity(level, device, plan.dim, plan.scalar_bytes, limits);
      }
      device = round_up(device + static_cast<std::uint64_t>(w.read_after),
                        static_cast<std::uint64_t>(w.block));
      lp.device_points = device;
      check_level_capacity(level, device, plan.dim, plan.scalar_bytes, limits);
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
    mask_dispatches(plan.levels[lp.from], lp, plan.closed, step, point_bytes, limits);
    // The mask's bits, and where each block's window and outputs start (two uints; see
    // backend.cpp).
    bytes +=
        round_up(step.support() * plan.scalar_bytes, 256) + round_up(lp.blocks.back() * 8, 256);
  }
  for (const MaskLevelPlan& lp : plan.levels)
    bytes += round_up(lp.device_points * point_bytes, 256);
  plan.device_bytes = bytes;
  check_total(bytes, limits);
  // Every level counts, stored or not, as in the choice the chunks of a stream take; a fused
  // step is there only if it is short enough to unroll (mask_fusion_levels), so the scheme's
  // support decides.
  std::uint64_t outputs = 0;
  for (std::size_t l = 1; l < plan.levels.size(); ++l) outputs += plan.levels[l].points;
  plan.unrolled = unroll_mask_kernel(plan.support, outputs, policy);
  return plan;
}

std::optional<IfsScheme> fusable_two_levels(const IfsScheme& scheme, const KernelPolicy& policy) {
  if (!policy.fuse_ifs) return std::nullopt;
  const int m = scheme.map_count();
  if (m * m * scheme.tuple_size > SUBDIV_IFS_MAX_UNROLLED_SLOTS) return std::nullopt;
  IfsScheme two = scheme.two_levels();
  if (two.row_count() * two.tuple_size > SUBDIV_IFS_MAX_UNROLLED_WEIGHTS) return std::nullopt;
  return two;
}

IfsPlan plan_ifs(const IfsScheme& scheme, const PieceBatch& batch, int levels, Precision precision,
                 const PlanLimits& limits, bool indexed, const IfsScheme* two_levels, bool unroll) {
  IfsPlan plan;
  plan.dim = batch.dim;
  plan.tuple_size = scheme.tuple_size;
  plan.map_count = scheme.map_count();
  plan.row_count = scheme.row_count();
  plan.scalar_bytes = precision == Precision::F32 ? 4 : 8;
  const std::uint64_t r = static_cast<std::uint64_t>(plan.tuple_size);
  const std::uint64_t m = static_cast<std::uint64_t>(plan.map_count);
  const std::uint64_t piece_bytes = r * static_cast<std::uint64_t>(plan.dim) * plan.scalar_bytes;

  // The slot table: for each row q, every child slot j*r + v whose map takes row q.
  std::vector<std::vector<std::uint32_t>> users(static_cast<std::size_t>(plan.row_count));
  for (int j = 0; j < plan.map_count; ++j)
    for (int v = 0; v < plan.tuple_size; ++v)
      users[static_cast<std::size_t>(scheme.maps[j][v])].push_back(
          static_cast<std::uint32_t>(j * plan.tuple_size + v));
  plan.slots.push_back(static_cast<std::uint32_t>(plan.row_count + 1));
  for (const auto& u : users)
    plan.slots.push_back(plan.slots.back() + static_cast<std::uint32_t>(u.size()));
  for (const auto& u : users) plan.slots.insert(plan.slots.end(), u.begin(), u.end());

  {
    double total = 0, n = static_cast<double>(batch.piece_count());
    for (int level = 0; level <= levels; ++level, n *= static_cast<double>(m)) total += n;
    check_total_estimate(total * static_cast<double>(piece_bytes), limits);
  }
  {
    const int r_dim = plan.tuple_size * plan.dim;
    const int group = 4 / std::gcd(r_dim, 4);
    const bool small = unroll &&
                       plan.row_count * plan.tuple_size <= SUBDIV_IFS_MAX_UNROLLED_WEIGHTS &&
                       plan.map_count * plan.tuple_size <= SUBDIV_IFS_MAX_UNROLLED_SLOTS &&
                       group * plan.map_count * r_dim <= 256;
    plan.group = small ? group : 0;
    if (indexed) {
      if (levels < 1) throw InputError("indexed: an indexed mesh needs levels >= 1");
      // The last level stores p points per parent: groups fill whole vec4s of those too.
      const int rows_dim = plan.row_count * plan.dim;
      const int lcm = std::lcm(group, 4 / std::gcd(rows_dim, 4));
      if (!small || lcm * rows_dim > 256)
        throw InputError("indexed: " + scheme.name + " is too large for the unrolled kernel (" +
                         std::to_string(plan.row_count) + " rows of " +
                         std::to_string(plan.tuple_size) +
                         "); an indexed mesh needs p*r <= 64 and m*r <= 64");
      plan.group = lcm;
      plan.indexed = true;
    }
    if (two_levels && small && levels >= 2) {
      const int maps2 = two_levels->map_count(), rows2 = two_levels->row_count();
      const int rows2_dim = rows2 * plan.dim;  // an indexed mesh's last step stores its rows
      if (rows2 * plan.tuple_size <= SUBDIV_IFS_MAX_UNROLLED_WEIGHTS &&
          maps2 * plan.tuple_size <= SUBDIV_IFS_MAX_UNROLLED_SLOTS &&
          plan.group * maps2 * r_dim <= 256 &&
          (!indexed || (plan.group * rows2_dim % 4 == 0 && plan.group * rows2_dim <= 256)))
        plan.two_levels = *two_levels;
    }
  }
  // Each level is made by whole groups of parents: the real ones and, in the last group, up to
  // group - 1 from the padding after them (zeros in the input, then the children of padding),
  // whose children are stored past the level's pieces. Only the last group pads: the padding's
  // own descendants are not refined further (one root in groups of two would otherwise make a
  // second, phantom tree as large as the real one).
  const std::uint64_t group = static_cast<std::uint64_t>(std::max(plan.group, 1));
  std::uint64_t pieces = batch.piece_count();
  std::uint64_t bytes =
      round_up(plan.slots.size() * 4, 256) + round_up(scheme.rows.size() * plan.scalar_bytes, 256);
  for (int level = 0; level <= levels; ++level) {
    IfsLevelPlan lp;
    lp.from = level - 1;
    // Fused pairs, counted from the last level: the first of each is never stored.
    if (plan.two_levels && level >= 1 && level < levels && (levels - level) % 2 == 1)
      lp.stored = false;
    if (plan.two_levels && level >= 2 && (levels - level) % 2 == 0) lp.from = level - 2;
    if (level > 0) {
      if (pieces > std::numeric_limits<std::uint64_t>::max() / (m * piece_bytes * 4))
        throw CapacityError("level " + std::to_string(level) + " would hold more than 2^64 bytes",
                            std::numeric_limits<std::uint64_t>::max());
      pieces *= m;
    }
    lp.pieces = pieces;
    lp.tuple = static_cast<int>(r);
    std::uint64_t writers = 0;  // parents that write the level, in whole groups (level 0: itself)
    if (level == 0) {
      lp.device_pieces = round_up(pieces, group);
      writers = lp.device_pieces;
    } else {
      // What the level's dispatches write: the children of whole groups of parents.
      const IfsLevelPlan& from = plan.levels[static_cast<std::size_t>(lp.from)];
      const std::uint64_t parents = round_up(from.pieces, group);
      writers = parents;
      lp.device_pieces = parents * (level - lp.from == 2 ? m * m : m);
      if (plan.indexed && level == levels) {
        // An indexed mesh's last level: per piece of the level it is made from, the distinct
        // new points of the scheme that makes it (the two-level scheme's when fused).
        lp.pieces = from.pieces;
        lp.device_pieces = parents;
        lp.tuple = level - lp.from == 2 ? plan.two_levels->row_count() : plan.row_count;
      }
    }
    const auto tuple = static_cast<std::uint64_t>(lp.tuple);
    lp.group_scalars =
        lp.device_pieces / writers * group * tuple * static_cast<std::uint64_t>(plan.dim);
    lp.group_stride = level == levels && level > 0 && plan.group > 0
                          ? round_up(lp.group_scalars, 64 / plan.scalar_bytes)
                          : lp.group_scalars;
    lp.device_scalars = writers / group * lp.group_stride;
    if (lp.stored) {
      check_level_capacity(level, lp.device_scalars / static_cast<std::uint64_t>(plan.dim),
                           plan.dim, plan.scalar_bytes, limits);
      bytes += round_up(lp.device_scalars * plan.scalar_bytes, 256);
    }
    plan.levels.push_back(lp);
  }
  plan.device_bytes = bytes;
  check_total(bytes, limits);

  // Invocations: one per group of parents (unrolled), or one per row of a parent (generic).
  const std::uint64_t per_dispatch =
      plan.group > 0 ? std::uint64_t{limits.max_groups} * limits.local_size * group
                     : std::uint64_t{limits.max_groups} * limits.local_size /
                           static_cast<std::uint64_t>(plan.row_count);
  for (int level = 1; level <= levels; ++level) {
    IfsLevelPlan& lp = plan.levels[level];
    if (!lp.stored) continue;
    const IfsLevelPlan& in = plan.levels[lp.from];
    const std::uint64_t per_binding =
        points_per_binding(limits, lp.group_stride * plan.scalar_bytes) * group;
    const std::uint64_t cap = std::min(per_binding, per_dispatch) / group * group;
    if (cap < 1)
      throw CapacityError("the device limits leave no room for one dispatch of this IFS", 0);
    const std::uint64_t parents = plan.group > 0 ? round_up(in.pieces, group) : in.pieces;
    for (std::uint64_t first = 0; first < parents; first += cap)
      lp.dispatches.push_back({first, std::min(cap, parents - first)});
  }
  return plan;
}

}  // namespace subdiv
