#include "plan.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "subdiv/error.hpp"

namespace subdiv {

namespace {

constexpr std::uint64_t kMaxScalarsPerLevel = std::numeric_limits<std::uint32_t>::max();

std::uint64_t round_up(std::uint64_t value, std::uint64_t alignment) {
  return (value + alignment - 1) / alignment * alignment;
}

void lower_from_env(const char* name, std::uint64_t& limit) {
  if (const char* text = std::getenv(name)) limit = std::min(limit, parse_size(text, name));
}

// Points of one curve in the next level: 2N closed, 2N - K + 2 open (may be <= 0).
std::int64_t next_size(std::int64_t n, int support, bool closed) {
  return closed ? 2 * n : 2 * n - support + 2;
}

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
                            format_bytes(limits.memory) + " (device memory or --memory-limit)",
                        bytes);
}

void check_total_estimate(double bytes, const PlanLimits& limits) {
  if (bytes > static_cast<double>(limits.memory)) {
    const std::uint64_t needed =
        bytes >= 1.8e19 ? ~std::uint64_t{0} : static_cast<std::uint64_t>(bytes);
    check_total(needed, limits);
  }
}

// Cuts the level made from `in` into dispatches (see MaskChunk).
std::vector<MaskChunk> mask_chunks(const MaskLevelPlan& in, const MaskLevelPlan& out,
                                   const std::vector<std::uint32_t>& closed, int support,
                                   std::uint64_t point_bytes, const PlanLimits& limits) {
  const std::uint64_t per_binding = points_per_binding(limits, point_bytes);
  const std::uint64_t table_entries = points_per_binding(limits, 4) - 1;
  const std::uint64_t cap_out = std::min({per_binding, table_entries,
                                          std::uint64_t{limits.max_groups} * limits.local_size});
  const std::uint64_t cap_in = per_binding;
  const auto K = static_cast<std::uint64_t>(support);
  if (cap_out < 1 || cap_in < K + 4)
    throw CapacityError("the device limits leave no room for one dispatch of this mask", 0);

  std::vector<MaskChunk> chunks;
  MaskChunk current;
  auto flush = [&] {
    if (current.item_count == 0) return;
    current.tail_first = current.in_first;
    current.tail_count = current.in_count;
    chunks.push_back(current);
    current = MaskChunk{};
  };
  for (std::uint32_t c = 0; c + 1 < in.offsets.size(); ++c) {
    const std::uint64_t n = in.offsets[c + 1] - in.offsets[c];
    const std::uint64_t o = out.offsets[c + 1] - out.offsets[c];
    if (current.item_count > 0 && (current.out_count + o > cap_out || current.in_count + n > cap_in))
      flush();
    if (o <= cap_out && n <= cap_in) {  // the whole curve joins the current dispatch
      if (current.item_count == 0) {
        current.item_first = c;
        current.out_first = out.offsets[c];
        current.in_first = in.offsets[c];
      }
      current.item_count++;
      current.out_count += o;
      current.in_count += n;
      continue;
    }
    // A curve too long for one dispatch: pieces of its outputs, each with the inputs it reads.
    flush();
    const bool is_closed = closed[c] != 0;
    const std::int64_t shift = is_closed ? 0 : support - 2;
    const std::uint64_t piece = std::min(cap_out, 2 * (cap_in - K - 2));
    for (std::uint64_t i0 = 0; i0 < o; i0 += piece) {
      const std::uint64_t i1 = std::min(o, i0 + piece);
      const std::int64_t m0 = static_cast<std::int64_t>(i0) + shift;
      const std::int64_t m1 = static_cast<std::int64_t>(i1) - 1 + shift;
      // n from ceil((m0-K+1)/2) to floor(m1/2); floor division for negative m0-K+2.
      const std::int64_t n_lo = static_cast<std::int64_t>(
          std::floor(static_cast<double>(m0 - support + 2) / 2.0));
      const std::int64_t n_hi = m1 / 2;
      MaskChunk chunk;
      chunk.item_first = c;
      chunk.item_count = 1;
      chunk.out_first = out.offsets[c] + i0;
      chunk.out_count = i1 - i0;
      const std::int64_t main_lo = std::max<std::int64_t>(n_lo, 0);
      chunk.in_first = in.offsets[c] + static_cast<std::uint64_t>(main_lo);
      chunk.in_count = static_cast<std::uint64_t>(n_hi - main_lo + 1);
      if (n_lo < 0) {  // only a closed curve's first piece wraps to its last points
        chunk.tail_first = in.offsets[c] + n + static_cast<std::uint64_t>(n_lo);
        chunk.tail_count = static_cast<std::uint64_t>(-n_lo);
      } else {
        chunk.tail_first = chunk.in_first;
        chunk.tail_count = chunk.in_count;
      }
      chunks.push_back(chunk);
    }
  }
  flush();
  return chunks;
}

}  // namespace

std::uint64_t parse_size(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  std::string suffix = text.substr(used);
  double scale = 1;
  if (suffix == "K" || suffix == "k" || suffix == "KiB") scale = 1024.0;
  else if (suffix == "M" || suffix == "m" || suffix == "MiB") scale = 1024.0 * 1024;
  else if (suffix == "G" || suffix == "g" || suffix == "GiB") scale = 1024.0 * 1024 * 1024;
  else if (!suffix.empty() && suffix != "B") used = 0;
  if (used == 0 || !std::isfinite(value) || value <= 0 || value * scale > 1.8e19)
    throw InputError(what + ": expected a size such as 512M, 4G or 1048576, got '" + text + "'");
  return static_cast<std::uint64_t>(value * scale);
}

PlanLimits PlanLimits::from_device(const DeviceInfo& device) {
  PlanLimits limits;
  limits.max_binding_bytes = device.max_storage_buffer_range;
  limits.max_groups = device.max_workgroup_count_x;
  limits.binding_alignment = std::max<std::uint64_t>(device.min_storage_offset_alignment, 16);
  limits.max_allocation = device.max_allocation_size ? device.max_allocation_size
                                                     : limits.max_allocation;
  limits.memory = device.device_memory;
  limits.local_size = std::min<std::uint32_t>(256, device.max_workgroup_size_x);
  lower_from_env("SUBDIV_MAX_STORAGE_RANGE", limits.max_binding_bytes);
  std::uint64_t groups = limits.max_groups;
  lower_from_env("SUBDIV_MAX_WORKGROUP_COUNT", groups);
  limits.max_groups = static_cast<std::uint32_t>(groups);
  lower_from_env("SUBDIV_MAX_ALLOCATION", limits.max_allocation);
  lower_from_env("SUBDIV_DEVICE_MEMORY", limits.memory);
  return limits;
}

MaskPlan plan_mask(const MaskScheme& scheme, const CurveBatch& batch, int levels,
                   Precision precision, const PlanLimits& limits) {
  MaskPlan plan;
  plan.dim = batch.dim;
  plan.support = scheme.support();
  plan.scalar_bytes = precision == Precision::F32 ? 4 : 8;
  const std::size_t curves = batch.curve_count();
  plan.closed.assign(batch.closed.begin(), batch.closed.end());
  const std::uint64_t point_bytes = static_cast<std::uint64_t>(plan.dim) * plan.scalar_bytes;

  std::vector<std::int64_t> sizes(curves);
  for (std::size_t c = 0; c < curves; ++c) {
    sizes[c] = static_cast<std::int64_t>(batch.curve_size(c));
    // An open curve needs N > K - 2 points to be refined: with fewer its valid domain [k, N]
    // is empty and its levels shrink away (MATH.md conventions, section 2).
    if (levels > 0 && !batch.closed[c] && sizes[c] <= plan.support - 2)
      throw InputError("curves[" + std::to_string(c) + "]: an open curve of " +
                       std::to_string(sizes[c]) + " points cannot be refined by " + scheme.name +
                       "; it needs at least " + std::to_string(plan.support - 1) + " points");
  }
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
  for (int level = 0; level <= levels; ++level) {
    MaskLevelPlan lp;
    lp.offsets.resize(curves + 1, 0);
    std::uint64_t total = 0;
    for (std::size_t c = 0; c < curves; ++c) {
      total += static_cast<std::uint64_t>(sizes[c]);
      if (total * static_cast<std::uint64_t>(plan.dim) > kMaxScalarsPerLevel)
        check_level_capacity(level, total, plan.dim, plan.scalar_bytes, limits);
      lp.offsets[c + 1] = static_cast<std::uint32_t>(total);
    }
    lp.points = total;
    check_level_capacity(level, total, plan.dim, plan.scalar_bytes, limits);
    plan.levels.push_back(std::move(lp));
    if (level < levels)
      for (std::size_t c = 0; c < curves; ++c)
        sizes[c] = next_size(sizes[c], plan.support, batch.closed[c] != 0);
  }
  for (int level = 1; level <= levels; ++level)
    plan.levels[level].chunks = mask_chunks(plan.levels[level - 1], plan.levels[level],
                                            plan.closed, plan.support, point_bytes, limits);

  std::uint64_t bytes = round_up(plan.support * plan.scalar_bytes, 256) +
                        round_up(curves * 4 + 4, 256);
  for (const MaskLevelPlan& lp : plan.levels)
    bytes += round_up(lp.points * point_bytes, 256) + round_up(lp.offsets.size() * 4, 256);
  plan.device_bytes = bytes;
  check_total(bytes, limits);
  return plan;
}

IfsPlan plan_ifs(const IfsScheme& scheme, const PieceBatch& batch, int levels,
                 Precision precision, const PlanLimits& limits) {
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
  for (const auto& u : users) plan.slots.push_back(plan.slots.back() + static_cast<std::uint32_t>(u.size()));
  for (const auto& u : users) plan.slots.insert(plan.slots.end(), u.begin(), u.end());

  {
    double total = 0, n = static_cast<double>(batch.piece_count());
    for (int level = 0; level <= levels; ++level, n *= static_cast<double>(m)) total += n;
    check_total_estimate(total * static_cast<double>(piece_bytes), limits);
  }
  std::uint64_t pieces = batch.piece_count();
  std::uint64_t bytes = round_up(plan.slots.size() * 4, 256) +
                        round_up(scheme.rows.size() * plan.scalar_bytes, 256);
  for (int level = 0; level <= levels; ++level) {
    if (level > 0) {
      if (pieces > std::numeric_limits<std::uint64_t>::max() / (m * piece_bytes * 4))
        throw CapacityError("level " + std::to_string(level) + " would hold more than 2^64 bytes",
                            std::numeric_limits<std::uint64_t>::max());
      pieces *= m;
    }
    check_level_capacity(level, pieces * r, plan.dim, plan.scalar_bytes, limits);
    bytes += round_up(pieces * piece_bytes, 256);
    IfsLevelPlan lp;
    lp.pieces = pieces;
    plan.levels.push_back(lp);
  }
  plan.device_bytes = bytes;
  check_total(bytes, limits);

  const std::uint64_t per_binding = points_per_binding(limits, m * piece_bytes);
  const std::uint64_t per_dispatch =
      std::uint64_t{limits.max_groups} * limits.local_size / static_cast<std::uint64_t>(plan.row_count);
  const std::uint64_t cap = std::min(per_binding, per_dispatch);
  if (cap < 1) throw CapacityError("the device limits leave no room for one dispatch of this IFS", 0);
  for (int level = 1; level <= levels; ++level) {
    const std::uint64_t parents = plan.levels[level - 1].pieces;
    for (std::uint64_t first = 0; first < parents; first += cap)
      plan.levels[level].chunks.push_back({first, std::min(cap, parents - first)});
  }
  return plan;
}

std::string format_bytes(std::uint64_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024 && unit < 6) {
    value /= 1024;
    ++unit;
  }
  char text[32];
  if (unit == 0)
    std::snprintf(text, sizeof text, "%llu B", static_cast<unsigned long long>(bytes));
  else
    std::snprintf(text, sizeof text, "%.1f %s", value, units[unit]);
  return text;
}

}  // namespace subdiv
