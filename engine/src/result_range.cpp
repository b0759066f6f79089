#include "result_range.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>

#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"

namespace subdiv {

namespace {

const char* precision_name(Precision precision) {
  return precision == Precision::F32 ? "float32" : "float64";
}

std::string number(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.9g", x);
  return buffer;
}

// "curves[3]" (or "pieces[3]", a root piece) leaves the range at some level: what to say.
[[noreturn]] void overflow(const std::string& where, double value, int level, Precision precision,
                           int first) {
  std::string message = where + ": level " + std::to_string(level) + " holds " + number(value) +
                        ", beyond " + precision_name(precision) + "'s range (" +
                        number(largest_value(precision)) + ")";
  if (first >= 0 && first < level)
    message += "; its values overflow on the way, from level " + std::to_string(first);
  throw InputError(message + (precision == Precision::F32
                                  ? "; precision f64 holds them, or scale the input down"
                                  : "; scale the input down"));
}

std::size_t curve_of(const std::vector<std::uint64_t>& offsets, std::uint64_t point) {
  return static_cast<std::size_t>(std::upper_bound(offsets.begin(), offsets.end(), point) -
                                  offsets.begin() - 1);
}

int locate(const FirstLevel& first_level, std::size_t index) {
  return first_level ? first_level(index) : -1;
}

}  // namespace

double largest_value(Precision precision) {
  return precision == Precision::F32 ? static_cast<double>(FLT_MAX) : DBL_MAX;
}

std::size_t first_out_of_range(std::span<const double> values, double largest) {
  // Block by block without a branch per value, so that the compiler vectorises the scan: every
  // result passes through it, at memory speed.
  constexpr std::size_t kBlock = 2048;
  for (std::size_t start = 0; start < values.size(); start += kBlock) {
    const std::size_t end = std::min(values.size(), start + kBlock);
    bool bad = false;
    for (std::size_t i = start; i < end; ++i) bad |= !(std::fabs(values[i]) <= largest);  // NaN too
    if (!bad) continue;
    for (std::size_t i = start; i < end; ++i)
      if (!(std::fabs(values[i]) <= largest)) return i;
  }
  return static_cast<std::size_t>(-1);
}

void check_input_range(const CurveBatch& curves, Precision precision) {
  const std::size_t i = first_out_of_range(curves.coords, largest_value(precision));
  if (i == static_cast<std::size_t>(-1)) return;
  const std::size_t point = i / static_cast<std::size_t>(curves.dim);
  const std::size_t c = static_cast<std::size_t>(
      std::upper_bound(curves.offsets.begin(), curves.offsets.end(), point) -
      curves.offsets.begin() - 1);
  throw InputError("curves[" + std::to_string(c) + "]: point " +
                   std::to_string(point - curves.offsets[c]) + " has the coordinate " +
                   number(curves.coords[i]) + ", beyond " + precision_name(precision) +
                   "'s range (" + number(largest_value(precision)) + "); use precision f64");
}

void check_input_range(const PieceBatch& pieces, Precision precision) {
  const std::size_t i = first_out_of_range(pieces.coords, largest_value(precision));
  if (i == static_cast<std::size_t>(-1)) return;
  const std::size_t per_piece = static_cast<std::size_t>(pieces.tuple_size) * pieces.dim;
  throw InputError("pieces[" + std::to_string(i / per_piece) + "]: the coordinate " +
                   number(pieces.coords[i]) + " is beyond " + precision_name(precision) +
                   "'s range (" + number(largest_value(precision)) + "); use precision f64");
}

void check_result_range(const CurveBatch& level_batch, int level, Precision precision,
                        const FirstLevel& first_level) {
  const std::size_t i = first_out_of_range(level_batch.coords, largest_value(precision));
  if (i == static_cast<std::size_t>(-1)) return;
  const std::vector<std::uint64_t> offsets(level_batch.offsets.begin(), level_batch.offsets.end());
  const std::size_t c = curve_of(offsets, i / static_cast<std::size_t>(level_batch.dim));
  overflow("curves[" + std::to_string(c) + "]", level_batch.coords[i], level, precision,
           locate(first_level, c));
}

void check_result_range(const PieceBatch& level_batch, int level, std::uint64_t pieces_per_root,
                        Precision precision, const FirstLevel& first_level) {
  const std::size_t i = first_out_of_range(level_batch.coords, largest_value(precision));
  if (i == static_cast<std::size_t>(-1)) return;
  const std::uint64_t per_piece = static_cast<std::uint64_t>(level_batch.tuple_size) *
                                  static_cast<std::uint64_t>(level_batch.dim);
  const std::size_t root =
      static_cast<std::size_t>(i / per_piece / std::max<std::uint64_t>(pieces_per_root, 1));
  overflow("pieces[" + std::to_string(root) + "]", level_batch.coords[i], level, precision,
           locate(first_level, root));
}

void RangeCheckingSink::begin(const ResultLayout& layout) {
  layout_ = layout;
  next_.begin(layout);
}

void RangeCheckingSink::write(std::span<const double> coords) {
  const std::size_t i = first_out_of_range(coords, largest_value(precision_));
  if (i != static_cast<std::size_t>(-1)) {
    const std::uint64_t value = values_seen_ + i;
    const std::uint64_t point = value / static_cast<std::uint64_t>(layout_.dim);
    if (layout_.tuple_size == 0) {
      const std::size_t c = curve_of(layout_.offsets, point);
      overflow("curves[" + std::to_string(c) + "]", coords[i], level_, precision_,
               locate(first_level_, c));
    }
    const std::uint64_t per_root =
        std::max<std::uint64_t>(layout_.pieces / std::max<std::uint64_t>(layout_.roots, 1), 1);
    const std::size_t root =
        static_cast<std::size_t>(point / static_cast<std::uint64_t>(layout_.tuple_size) / per_root);
    overflow("pieces[" + std::to_string(root) + "]", coords[i], level_, precision_,
             locate(first_level_, root));
  }
  values_seen_ += coords.size();
  next_.write(coords);
}

// Refining one curve (or root piece) alone to find where its values overflow, for an error
// message, is worth it up to this many points of its last level.
constexpr double kLocateOverflowPoints = 1 << 22;

FirstLevel first_overflow_level(const MaskScheme& scheme, const CurveBatch& curves, int levels,
                                Precision precision) {
  return [&scheme, &curves, levels, precision](std::size_t c) {
    if (static_cast<double>(curves.curve_size(c)) * std::ldexp(1.0, levels) > kLocateOverflowPoints)
      return -1;
    CurveBatch one;
    one.dim = curves.dim;
    one.add_curve(curves.curve(c), curves.closed[c] != 0);
    const std::vector<CurveBatch> all = reference::refine_curves(scheme, one, levels, true);
    for (int l = 1; l <= levels; ++l)
      if (first_out_of_range(all[l].coords, largest_value(precision)) != std::size_t(-1)) return l;
    return -1;
  };
}

FirstLevel first_overflow_level(const IfsScheme& scheme, const PieceBatch& pieces, int levels,
                                Precision precision) {
  return [&scheme, &pieces, levels, precision](std::size_t root) {
    if (std::pow(static_cast<double>(scheme.map_count()), levels) * scheme.tuple_size >
        kLocateOverflowPoints)
      return -1;
    PieceBatch one;
    one.dim = pieces.dim;
    one.tuple_size = pieces.tuple_size;
    const std::span<const double> piece = pieces.piece(root);
    one.coords.assign(piece.begin(), piece.end());
    const std::vector<PieceBatch> all = reference::refine_pieces(scheme, one, levels, true);
    for (int l = 1; l <= levels; ++l)
      if (first_out_of_range(all[l].coords, largest_value(precision)) != std::size_t(-1)) return l;
    return -1;
  };
}

// Every level a job returns, checked: the first returned is the input when all_levels is set.
void check_levels(const CurveResult& result, const MaskScheme& scheme, const CurveBatch& curves,
                  const RefineOptions& options) {
  const int first = options.levels + 1 - static_cast<int>(result.levels.size());
  for (std::size_t i = 0; i < result.levels.size(); ++i)
    check_result_range(result.levels[i], first + static_cast<int>(i), options.precision,
                       first_overflow_level(scheme, curves, options.levels, options.precision));
}

void check_levels(const PieceResult& result, const IfsScheme& scheme, const PieceBatch& pieces,
                  const RefineOptions& options) {
  const int first = options.levels + 1 - static_cast<int>(result.levels.size());
  for (std::size_t i = 0; i < result.levels.size(); ++i) {
    const std::uint64_t per_root =
        pieces.piece_count() == 0 ? 1 : result.levels[i].piece_count() / pieces.piece_count();
    check_result_range(result.levels[i], first + static_cast<int>(i), per_root, options.precision,
                       first_overflow_level(scheme, pieces, options.levels, options.precision));
  }
}

}  // namespace subdiv
