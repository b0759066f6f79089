#include "streamer.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <future>
#include <memory>
#include <string>

#include "plan.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

namespace {

constexpr std::uint64_t kDouble = sizeof(double);
// Where output estimates saturate for planning: far beyond any job, and room to add to.
constexpr std::uint64_t kMaxEstimate = 4'000'000'000'000'000'000;

std::uint64_t batch_bytes(const CurveBatch& b) {
  return b.coords.size() * kDouble + b.offsets.size() * sizeof(std::size_t) + b.closed.size();
}
std::uint64_t batch_bytes(const PieceBatch& b) { return b.coords.size() * kDouble; }

// The bytes a curve chunk holds besides the backend's: its input and two results (the one being
// written and the one being made).
std::uint64_t host_bytes(const CurveChunk& chunk, const CurveBatch& batch, int levels) {
  const auto dim = static_cast<std::uint64_t>(batch.dim);
  const std::uint64_t per_curve = sizeof(std::size_t) + 1;
  // The chunk's plan on the host: per level and curve its offsets, start, block base and
  // blocks (4 x 4 bytes), counted twice, and 8 bytes per output block. That is generous: the
  // backend no longer builds per-curve tables or per-block vectors on the host (block starts
  // go straight into the device's or the staging memory, which the backend counts), and it is
  // kept so that chunk sizes stay those measured (StreamedMemory tests).
  const std::uint64_t plan = chunk.parts.size() * static_cast<std::uint64_t>(levels + 1) * 32 +
                             2 * chunk.produced / 16 * 4;
  return batch_bytes(batch) + plan +
         2 * (chunk.produced * dim * kDouble + chunk.parts.size() * per_curve);
}

// Halves the chunk size until every chunk fits; `attempt(points)` returns the plan or throws
// CapacityError, which the smallest chunks' attempt passes on.
template <typename Attempt>
auto shrink_until_fits(std::uint64_t points, std::uint64_t smallest, Attempt attempt) {
  for (;;) {
    try {
      return attempt(points);
    } catch (const CapacityError&) {
      if (points / 2 < smallest) throw;
      points /= 2;
    }
  }
}

// The most levels below `levels` whose job fits (`fits`, assumed monotone), -1 if not even 0.
template <typename Fits>
int most_levels(int levels, Fits fits) {
  int lo = -1, hi = levels;
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    (fits(mid) ? lo : hi) = mid;
  }
  return lo;
}

// Refuses a job that fewer levels would make fit, naming the levels as the cause: more outputs
// (`outputs`, the job's points or pieces: `unit`) than a plan counts, else too much memory.
// When not even 0 levels fit, it is not the levels' doing: the error as it came.
[[noreturn]] void refuse(const CapacityError& e, int levels, int most, double outputs,
                         const char* unit, const StreamMemory& memory) {
  const std::string within =
      memory.limited ? "in " + format_bytes(memory.limit) : std::string("in memory");
  if (most < 0)
    throw CapacityError(
        "the job does not fit " + within + " even in the smallest chunks: " + e.what(),
        e.needed_bytes());
  std::string why = std::to_string(levels) + " levels ";
  if (outputs > static_cast<double>(kSaturated)) {
    why += std::string("make more than 2^62 ") + unit;
  } else if (outputs > kMaxStreamPoints) {
    char count[32];
    std::snprintf(count, sizeof count, "%.3g ", outputs);
    why += "make " + (count + std::string(unit)) + ", more than the 2^44 a stream holds";
  } else {
    throw CapacityError("levels: " + why + "do not fit " + within +
                            " even in the smallest chunks (" + e.what() + "); at most " +
                            std::to_string(most) + " do",
                        e.needed_bytes());
  }
  throw CapacityError("levels: " + why + "; at most " + std::to_string(most) + " fit " + within,
                      e.needed_bytes());
}

std::uint64_t remaining(const StreamMemory& memory, std::uint64_t used, const char* what) {
  if (used > memory.budget())
    throw CapacityError(std::string(what) + " needs " + format_bytes(used) + " with the input",
                        used);
  return memory.budget() - used;
}

// The first guess at a chunk's output points: what the memory left holds at about
// dim * (2 levels of the backend's scalars + 2 results in doubles) bytes a point.
std::uint64_t first_guess(const StreamMemory& memory, std::uint64_t used, std::uint64_t point_dim,
                          std::uint64_t total) {
  const std::uint64_t left = memory.budget() > used ? memory.budget() - used : 0;
  std::uint64_t points = left / (point_dim * (2 * memory.scalar_bytes + 2 * kDouble)) / 10 * 9;
  if (memory.max_chunk_points > 0) points = std::min(points, memory.max_chunk_points);
  return std::max<std::uint64_t>(std::min(points, std::max<std::uint64_t>(total, 1)), 1);
}

StreamPeak curve_peak(const CurveStreamPlan& plan, const CurveBatch& input, int levels,
                      const StreamMemory& memory, const StreamBackend<CurveBatch>& backend) {
  const std::uint64_t held = memory.held + batch_bytes(input);
  const CurveBatch split = split_sizes(plan, input);
  std::uint64_t split_bytes = 0;
  StreamPeak peak{held, 0};
  if (plan.split_level > 0) {
    // The split level is held as a batch of doubles from its run to the last chunk.
    split_bytes = split.offsets.back() * input.dim * kDouble + batch_bytes(split);
    const std::uint64_t may_hold = remaining(memory, held + split_bytes, "the split level");
    peak.device = backend.measure(input, plan.split_level, may_hold);
    peak.total = held + split_bytes + peak.device;
  }
  const int below = levels - plan.split_level;
  for (const CurveChunk& chunk : plan.chunks) {
    const CurveBatch batch = chunk_batch(chunk, split, false);
    const std::uint64_t host =
        host_bytes(chunk, batch, below) + batch.point_count() * input.dim * kDouble;
    const std::uint64_t may_hold = remaining(memory, held + split_bytes + host, "a chunk");
    const std::uint64_t device = backend.measure(batch, below, may_hold);
    peak.device = std::max(peak.device, device);
    peak.total = std::max(peak.total, held + split_bytes + host + device);
  }
  return peak;
}

StreamPeak piece_peak(const PieceStreamPlan& plan, const PieceBatch& input, int levels,
                      const StreamMemory& memory, const StreamBackend<PieceBatch>& backend) {
  const std::uint64_t held = memory.held + batch_bytes(input);
  const std::uint64_t piece_bytes =
      static_cast<std::uint64_t>(input.tuple_size) * input.dim * kDouble;
  std::uint64_t split_bytes = 0;
  StreamPeak peak{held, 0};
  if (plan.split_level > 0) {
    split_bytes = plan.split_pieces * piece_bytes;
    const std::uint64_t may_hold = remaining(memory, held + split_bytes, "the split level");
    peak.device = backend.measure(input, plan.split_level, may_hold);
    peak.total = held + split_bytes + peak.device;
  }
  const int below = levels - plan.split_level;
  const std::uint64_t subtree = plan.split_pieces > 0 ? plan.pieces / plan.split_pieces : 1;
  for (std::size_t i = 0; i < plan.chunks.size() && i < 2; ++i) {  // all but the last are alike
    const PieceChunk& chunk = i == 0 ? plan.chunks.front() : plan.chunks.back();
    PieceBatch batch;
    batch.dim = input.dim;
    batch.tuple_size = input.tuple_size;
    batch.coords.resize(chunk.count * input.tuple_size * input.dim);
    const std::uint64_t host = chunk.count * piece_bytes + 2 * chunk.count * subtree * piece_bytes;
    const std::uint64_t may_hold = remaining(memory, held + split_bytes + host, "a chunk");
    const std::uint64_t device = backend.measure(batch, below, may_hold);
    peak.device = std::max(peak.device, device);
    peak.total = std::max(peak.total, held + split_bytes + host + device);
  }
  return peak;
}

// Hands results to the sink on a thread of its own, one at a time: the next chunk is refined
// while the previous one is written. Waits for the pending write before a new one and on exit.
class Writer {
 public:
  template <typename Write>
  void submit(Write write) {
    finish();
    pending_ = std::async(std::launch::async, std::move(write));
  }
  void finish() {
    if (pending_.valid()) pending_.get();  // rethrows what the sink threw
  }

 private:
  std::future<void> pending_;
};

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

}  // namespace

CurveBatch split_sizes(const CurveStreamPlan& plan, const CurveBatch& input) {
  CurveBatch split;
  split.dim = input.dim;
  split.closed = input.closed;
  split.offsets.assign(1, 0);
  for (std::uint64_t n : plan.split_sizes) split.offsets.push_back(split.offsets.back() + n);
  return split;
}

CurveBatch chunk_batch(const CurveChunk& chunk, const CurveBatch& split, bool with_coords) {
  CurveBatch batch;
  batch.dim = split.dim;
  const auto dim = static_cast<std::size_t>(split.dim);
  for (const CurvePart& part : chunk.parts) {
    const auto c = static_cast<std::size_t>(part.curve);
    const std::size_t n = split.curve_size(c);
    const bool closed = split.closed[c] != 0;
    const std::size_t count = part.window ? part.count : n;
    batch.offsets.push_back(batch.offsets.back() + count);
    batch.closed.push_back(part.window ? 0 : static_cast<std::uint8_t>(closed));
    if (!with_coords) continue;
    const std::span<const double> curve = split.curve(c);
    if (!part.window) {
      batch.coords.insert(batch.coords.end(), curve.begin(), curve.end());
      continue;
    }
    // A window's points; a closed curve's wrap around (a true modulo, first may be negative).
    const auto period = static_cast<std::int64_t>(n);
    for (std::size_t i = 0; i < count; ++i) {
      const std::int64_t at = part.first + static_cast<std::int64_t>(i);
      const auto src = static_cast<std::size_t>(((at % period) + period) % period);
      batch.coords.insert(batch.coords.end(),
                          curve.begin() + static_cast<std::ptrdiff_t>(src * dim),
                          curve.begin() + static_cast<std::ptrdiff_t>((src + 1) * dim));
    }
  }
  return batch;
}

namespace {

// The job's total outputs (points), in floating point: refined sizes saturate at 2^62 each.
double curve_outputs(const MaskScheme& scheme, const CurveBatch& input, int levels) {
  double outputs = 0;
  for (std::size_t c = 0; c < input.curve_count(); ++c)
    outputs += static_cast<double>(
        refined_size(input.curve_size(c), input.closed[c] != 0, scheme.support(), levels));
  return outputs;
}

double piece_outputs(const IfsScheme& scheme, const PieceBatch& input, int levels) {
  double total = static_cast<double>(input.piece_count());
  for (int l = 0; l < levels; ++l) total *= scheme.map_count();
  return total;
}

CurveStreamPlan plan_curves_at(const MaskScheme& scheme, const CurveBatch& input, int levels,
                               const StreamMemory& memory,
                               const StreamBackend<CurveBatch>& backend) {
  std::vector<std::uint64_t> sizes(input.curve_count());
  for (std::size_t c = 0; c < sizes.size(); ++c) sizes[c] = input.curve_size(c);
  const std::uint64_t total = saturating_u64(curve_outputs(scheme, input, levels), kMaxEstimate);
  const std::uint64_t guess =
      std::max<std::uint64_t>(64, first_guess(memory, memory.held + batch_bytes(input),
                                              static_cast<std::uint64_t>(input.dim), total));
  return shrink_until_fits(guess, 64, [&](std::uint64_t points) {
    CurveStreamPlan plan =
        plan_curve_stream(sizes, input.closed, scheme.support(), levels, points, backend.group);
    curve_peak(plan, input, levels, memory, backend);
    return plan;
  });
}

PieceStreamPlan plan_pieces_at(const IfsScheme& scheme, const PieceBatch& input, int levels,
                               const StreamMemory& memory,
                               const StreamBackend<PieceBatch>& backend) {
  const auto r = static_cast<std::uint64_t>(input.tuple_size);
  const double total = piece_outputs(scheme, input, levels);
  StreamMemory per_piece = memory;  // the cap counts points; chunks of pieces hold r each
  if (memory.max_chunk_points > 0)
    per_piece.max_chunk_points = std::max<std::uint64_t>(1, memory.max_chunk_points / r);
  const std::uint64_t points =
      first_guess(per_piece, memory.held + batch_bytes(input),
                  r * static_cast<std::uint64_t>(input.dim), saturating_u64(total, kMaxEstimate));
  return shrink_until_fits(points, 1, [&](std::uint64_t pieces) {
    PieceStreamPlan plan =
        plan_piece_stream(input.piece_count(), scheme.map_count(), levels, pieces);
    piece_peak(plan, input, levels, memory, backend);
    return plan;
  });
}

// Whether the job planned by `plan(levels)` fits.
template <typename Plan>
auto fits(Plan plan) {
  return [plan](int levels) {
    try {
      plan(levels);
      return true;
    } catch (const CapacityError&) {
      return false;
    }
  };
}

}  // namespace

CurveStreamPlan plan_curve_job(const MaskScheme& scheme, const CurveBatch& input, int levels,
                               const StreamMemory& memory, const StreamBackend<CurveBatch>& backend,
                               const BackendAt<CurveBatch>& backend_at) {
  const auto plan = [&](int l) {
    return plan_curves_at(scheme, input, l, memory, backend_at ? backend_at(l) : backend);
  };
  try {
    return plan_curves_at(scheme, input, levels, memory, backend);
  } catch (const CapacityError& e) {
    refuse(e, levels, most_levels(levels, fits(plan)), curve_outputs(scheme, input, levels),
           "points", memory);
  }
}

PieceStreamPlan plan_piece_job(const IfsScheme& scheme, const PieceBatch& input, int levels,
                               const StreamMemory& memory, const StreamBackend<PieceBatch>& backend,
                               const BackendAt<PieceBatch>& backend_at) {
  const auto plan = [&](int l) {
    return plan_pieces_at(scheme, input, l, memory, backend_at ? backend_at(l) : backend);
  };
  try {
    return plan_pieces_at(scheme, input, levels, memory, backend);
  } catch (const CapacityError& e) {
    // (A stream counts pieces against its 2^44 as a curve job counts points.)
    refuse(e, levels, most_levels(levels, fits(plan)), piece_outputs(scheme, input, levels),
           "pieces", memory);
  }
}

StreamPeak stream_peak(const CurveStreamPlan& plan, const CurveBatch& input, int levels,
                       const StreamMemory& memory, const StreamBackend<CurveBatch>& backend) {
  return curve_peak(plan, input, levels, memory, backend);
}

StreamPeak stream_peak(const PieceStreamPlan& plan, const PieceBatch& input, int levels,
                       const StreamMemory& memory, const StreamBackend<PieceBatch>& backend) {
  return piece_peak(plan, input, levels, memory, backend);
}

StreamReport run_curve_stream(const CurveStreamPlan& plan, const CurveBatch& input, int levels,
                              const StreamBackend<CurveBatch>& backend, ResultSink& sink) {
  const auto start = std::chrono::steady_clock::now();
  ResultLayout layout;
  layout.dim = input.dim;
  layout.offsets = plan.offsets;
  layout.points = plan.offsets.back();
  sink.begin(layout);
  sink.chunk_done(0, plan.chunks.size());  // the totals before the first chunk

  CurveBatch refined_split;
  if (plan.split_level > 0) backend.refine(input, plan.split_level, refined_split);
  const CurveBatch& split = plan.split_level > 0 ? refined_split : input;
  const int below = levels - plan.split_level;
  const auto dim = static_cast<std::size_t>(input.dim);

  StreamReport report;
  report.split_level = plan.split_level;
  CurveBatch results[2];  // one is written while the next chunk is refined into the other
  Writer writer;
  for (const CurveChunk& chunk : plan.chunks) {
    CurveBatch* result = &results[report.chunks % 2];
    backend.refine(chunk_batch(chunk, split), below, *result);
    report.peak_chunk_points = std::max(report.peak_chunk_points, chunk.produced);
    ++report.chunks;
    writer.submit([&sink, &chunk, dim, result, done = report.chunks, total = plan.chunks.size()] {
      for (std::size_t i = 0; i < chunk.parts.size(); ++i) {
        const CurvePart& part = chunk.parts[i];
        const std::span<const double> curve = result->curve(i);
        sink.write(curve.subspan(part.skip * dim, part.keep * dim));
      }
      sink.chunk_done(done, total);
    });
  }
  writer.finish();
  report.wall_ms = elapsed_ms(start);
  return report;
}

StreamReport run_piece_stream(const PieceStreamPlan& plan, const PieceBatch& input, int levels,
                              const StreamBackend<PieceBatch>& backend, ResultSink& sink) {
  const auto start = std::chrono::steady_clock::now();
  const auto r = static_cast<std::uint64_t>(input.tuple_size);
  ResultLayout layout;
  layout.dim = input.dim;
  layout.tuple_size = input.tuple_size;
  layout.pieces = plan.pieces;
  layout.roots = input.piece_count();
  layout.points = plan.pieces * r;
  sink.begin(layout);
  sink.chunk_done(0, plan.chunks.size());

  PieceBatch refined_split;
  if (plan.split_level > 0) backend.refine(input, plan.split_level, refined_split);
  const PieceBatch& split = plan.split_level > 0 ? refined_split : input;
  const int below = levels - plan.split_level;
  const std::size_t piece_scalars = static_cast<std::size_t>(r) * input.dim;
  const std::uint64_t subtree = plan.split_pieces > 0 ? plan.pieces / plan.split_pieces : 1;

  StreamReport report;
  report.split_level = plan.split_level;
  PieceBatch results[2];  // as for curves
  Writer writer;
  for (const PieceChunk& chunk : plan.chunks) {
    PieceBatch batch;
    batch.dim = input.dim;
    batch.tuple_size = input.tuple_size;
    batch.coords.assign(
        split.coords.begin() + static_cast<std::ptrdiff_t>(chunk.first * piece_scalars),
        split.coords.begin() +
            static_cast<std::ptrdiff_t>((chunk.first + chunk.count) * piece_scalars));
    PieceBatch* result = &results[report.chunks % 2];
    backend.refine(batch, below, *result);
    report.peak_chunk_points = std::max(report.peak_chunk_points, chunk.count * subtree * r);
    ++report.chunks;
    writer.submit([&sink, result, done = report.chunks, total = plan.chunks.size()] {
      sink.write(result->coords);
      sink.chunk_done(done, total);
    });
  }
  writer.finish();
  report.wall_ms = elapsed_ms(start);
  return report;
}

}  // namespace subdiv
