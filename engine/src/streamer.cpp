#include "streamer.hpp"

#include <chrono>
#include <cstdio>
#include <future>
#include <memory>

#include "family/curves.hpp"
#include "family/pieces.hpp"
#include "stream_plan.hpp"
#include "subdiv/bytes.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

namespace {

constexpr std::uint64_t kDouble = sizeof(double);
// Where output estimates saturate for planning: far beyond any job, and room to add to.
constexpr std::uint64_t kMaxEstimate = 4'000'000'000'000'000'000;

// A stream plan that fits, or why it does not.
template <typename F>
struct Attempt {
  std::optional<PlannedStream<F>> planned;
  PlanRefusal refusal;
};

// The bytes left once `used` is held, or the refusal naming `what` when even that is too much.
std::optional<std::uint64_t> remaining(const StreamMemory& memory, std::uint64_t used,
                                       const char* what, PlanRefusal& refusal) {
  if (used <= memory.budget()) return memory.budget() - used;
  refusal = {std::string(what) + " needs " + format_bytes(used) + " with the input", used};
  return std::nullopt;
}

// The first guess at a chunk's output units: what the memory left holds at about unit_scalars
// * (2 levels of the backend's scalars + 2 results in doubles) bytes a unit.
std::uint64_t first_guess(const StreamMemory& memory, std::uint64_t used,
                          std::uint64_t unit_scalars, std::uint64_t total) {
  const std::uint64_t left = memory.budget() > used ? memory.budget() - used : 0;
  std::uint64_t units = left / (unit_scalars * (2 * memory.scalar_bytes + 2 * kDouble)) / 10 * 9;
  if (memory.max_chunk_points > 0) units = std::min(units, memory.max_chunk_points);
  return std::max<std::uint64_t>(std::min(units, std::max<std::uint64_t>(total, 1)), 1);
}

// Keeps the measured plans for their runs, in order, while they fit in what the peak leaves of
// the memory: holding them never takes the job past its limit.
template <typename F>
void keep_plans(PlannedStream<F>& planned,
                std::vector<std::shared_ptr<const typename F::Plan>> plans,
                std::shared_ptr<const typename F::Plan> split_plan, const StreamMemory& memory,
                const ChunkRunner<F>& runner) {
  const std::uint64_t left =
      memory.budget() > planned.peak.total ? memory.budget() - planned.peak.total : 0;
  std::uint64_t room = std::min(left, kKeptPlanBytes);
  const auto keep = [&](const std::shared_ptr<const typename F::Plan>& plan,
                        const typename F::Plan* previous) {
    if (!plan) return false;
    if (plan.get() == previous) return true;  // one plan for a run of alike chunks
    const std::uint64_t bytes = runner.plan_bytes(*plan);
    if (bytes > room) return false;
    room -= bytes;
    return true;
  };
  if (keep(split_plan, nullptr)) planned.split_plan = std::move(split_plan);
  planned.chunk_plans.resize(plans.size());
  const typename F::Plan* previous = nullptr;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    if (!keep(plans[i], previous)) break;  // in order: a later plan would be held longer
    previous = plans[i].get();
    planned.chunk_plans[i] = std::move(plans[i]);
  }
}

// The peak of the stream plan: the split level's job, then each chunk's (those of the same cost
// once), each measured within what the others leave; the plans measured are kept for the run
// where they fit.
template <typename F>
bool measure_stream(PlannedStream<F>& planned, const typename F::Batch& input, int levels,
                    const StreamMemory& memory, const ChunkRunner<F>& runner,
                    PlanRefusal& refusal) {
  using PlanPtr = std::shared_ptr<const typename F::Plan>;
  const typename F::StreamPlan& plan = planned.plan;
  const std::uint64_t held = memory.held + F::input_bytes(input);
  const typename F::Batch split = F::split_shape(plan, input);
  std::uint64_t split_bytes = 0;
  StreamPeak peak{held, 0};
  PlanPtr measured;  // the plan of the last measure
  const auto measure = [&](const typename F::Batch& batch, int l, std::uint64_t may_hold) {
    MeasuredPlan<F> m = runner.measure(batch, l, may_hold);
    if (!m.measured.fits()) refusal = *m.measured.refusal;
    measured = std::move(m.plan);
    return m.measured.fits() ? std::optional<std::uint64_t>(m.measured.bytes) : std::nullopt;
  };
  const int split_level = F::split_level(plan);
  PlanPtr split_plan;
  if (split_level > 0) {
    // The split level is held as a batch of doubles from its run to the last chunk.
    split_bytes = F::split_bytes(plan, split);
    const auto may_hold = remaining(memory, held + split_bytes, "the split level", refusal);
    if (!may_hold) return false;
    const auto device = measure(input, split_level, *may_hold);
    if (!device) return false;
    split_plan = std::move(measured);
    peak.device = *device;
    peak.total = held + split_bytes + peak.device;
  }
  const int below = levels - split_level;
  std::vector<PlanPtr> plans(plan.chunks.size());
  const typename F::Chunk* last = nullptr;
  for (std::size_t i = 0; i < plan.chunks.size(); ++i) {
    const typename F::Chunk& chunk = plan.chunks[i];
    if (last && F::same_cost(*last, chunk)) {  // the same shape: the same plan
      plans[i] = plans[i - 1];
      continue;
    }
    last = &chunk;
    const typename F::Batch batch = F::chunk_shape(plan, chunk, split);
    const std::uint64_t host = F::chunk_host_bytes(plan, chunk, batch, below);
    const auto may_hold = remaining(memory, held + split_bytes + host, "a chunk", refusal);
    if (!may_hold) return false;
    const auto device = measure(batch, below, *may_hold);
    if (!device) return false;
    plans[i] = std::move(measured);
    peak.device = std::max(peak.device, *device);
    peak.total = std::max(peak.total, held + split_bytes + host + *device);
  }
  planned.peak = peak;
  keep_plans<F>(planned, std::move(plans), std::move(split_plan), memory, runner);
  return true;
}

// The job cut into chunks of `units` outputs at most, measured.
template <typename F>
Attempt<F> attempt(const typename F::Scheme& scheme, const typename F::Batch& input, int levels,
                   const StreamMemory& memory, const ChunkRunner<F>& runner, std::uint64_t units) {
  Attempt<F> result;
  PlannedStream<F> planned;
  // The cut refuses chunks too small for one output of the deepest split level.
  PlanOutcome<typename F::StreamPlan> cut =
      F::cut(scheme, input, levels, units, runner.step_levels);
  if (const auto* refusal = std::get_if<PlanRefusal>(&cut)) {
    result.refusal = *refusal;
    return result;
  }
  planned.plan = std::get<typename F::StreamPlan>(std::move(cut));
  if (measure_stream<F>(planned, input, levels, memory, runner, result.refusal))
    result.planned = std::move(planned);
  return result;
}

// The largest chunks that fit: from the first guess, halved down to the family's smallest.
template <typename F>
Attempt<F> attempt_levels(const typename F::Scheme& scheme, const typename F::Batch& input,
                          int levels, const StreamMemory& memory, const ChunkRunner<F>& runner) {
  StreamMemory capped = memory;  // the cap counts points; a family's chunks count its units
  capped.max_chunk_points = F::chunk_cap(memory.max_chunk_points, input);
  const std::uint64_t total = saturating_u64(F::outputs(scheme, input, levels), kMaxEstimate);
  std::uint64_t units = std::max<std::uint64_t>(
      F::kSmallestChunk,
      first_guess(capped, memory.held + F::input_bytes(input), F::unit_scalars(input), total));
  for (;;) {
    Attempt<F> result = attempt<F>(scheme, input, levels, memory, runner, units);
    if (result.planned || units / 2 < F::kSmallestChunk) return result;
    units /= 2;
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
// (`outputs`, in the family's `unit`) than a plan counts, else too much memory. When not even
// 0 levels fit, it is not the levels' doing: the refusal as it came.
[[noreturn]] void refuse(const PlanRefusal& e, int levels, int most, double outputs,
                         const char* unit, const StreamMemory& memory) {
  const std::string within =
      memory.limited ? "in " + format_bytes(memory.limit) : std::string("in memory");
  if (most < 0)
    throw CapacityError("the job does not fit " + within + " even in the smallest chunks: " + e.why,
                        e.needed);
  std::string why = std::to_string(levels) + " levels ";
  if (outputs > static_cast<double>(kSaturated)) {
    why += std::string("make more than 2^62 ") + unit;
  } else if (outputs > kMaxStreamPoints) {
    char count[32];
    std::snprintf(count, sizeof count, "%.3g ", outputs);
    why += "make " + (count + std::string(unit)) + ", more than the 2^44 a stream holds";
  } else {
    throw CapacityError("levels: " + why + "do not fit " + within +
                            " even in the smallest chunks (" + e.why + "); at most " +
                            std::to_string(most) + " do",
                        e.needed);
  }
  throw CapacityError("levels: " + why + "; at most " + std::to_string(most) + " fit " + within,
                      e.needed);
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

template <typename F>
PlannedStream<F> plan_stream(const typename F::Scheme& scheme, const typename F::Batch& input,
                             int levels, const StreamMemory& memory, const ChunkRunner<F>& runner,
                             const RunnerAt<F>& runner_at) {
  Attempt<F> result = attempt_levels<F>(scheme, input, levels, memory, runner);
  if (result.planned) return std::move(*result.planned);
  const auto fits = [&](int l) {
    return attempt_levels<F>(scheme, input, l, memory, runner_at ? runner_at(l) : runner)
        .planned.has_value();
  };
  // (A stream counts pieces against its 2^44 as a curve job counts points.)
  refuse(result.refusal, levels, most_levels(levels, fits), F::outputs(scheme, input, levels),
         F::kUnit, memory);
}

template <typename F>
StreamReport run_stream(PlannedStream<F> planned, const typename F::Batch& input, int levels,
                        const ChunkRunner<F>& runner, ResultSink& sink) {
  const auto start = std::chrono::steady_clock::now();
  const typename F::StreamPlan& plan = planned.plan;
  const std::size_t total = F::chunk_count(plan);
  sink.begin(F::layout(plan, input));
  sink.chunk_done(0, total);  // the totals before the first chunk

  const int split_level = F::split_level(plan);
  typename F::Batch refined_split;
  if (split_level > 0)
    runner.refine(input, split_level, std::move(planned.split_plan), refined_split);
  const typename F::Batch& split = split_level > 0 ? refined_split : input;
  const int below = levels - split_level;

  StreamReport report;
  report.split_level = split_level;
  typename F::Batch results[2];  // one is written while the next chunk is refined into the other
  Writer writer;
  for (std::size_t i = 0; i < plan.chunks.size(); ++i) {
    const typename F::Chunk& chunk = plan.chunks[i];
    typename F::Batch* result = &results[report.chunks % 2];
    std::shared_ptr<const typename F::Plan> kept;
    if (i < planned.chunk_plans.size()) kept = std::move(planned.chunk_plans[i]);
    runner.refine(F::chunk_input(plan, chunk, split), below, std::move(kept), *result);
    report.peak_chunk_points =
        std::max(report.peak_chunk_points, F::chunk_points(plan, chunk, input));
    ++report.chunks;
    writer.submit([&sink, &chunk, result, done = report.chunks, total] {
      F::deliver(chunk, *result, sink);
      sink.chunk_done(done, total);
    });
  }
  writer.finish();
  report.wall_ms = elapsed_ms(start);
  return report;
}

// One line a family.
#define SUBDIV_STREAMER(F)                                                             \
  template PlannedStream<F> plan_stream<F>(const F::Scheme&, const F::Batch&, int,     \
                                           const StreamMemory&, const ChunkRunner<F>&, \
                                           const RunnerAt<F>&);                        \
  template StreamReport run_stream<F>(PlannedStream<F>, const F::Batch&, int,          \
                                      const ChunkRunner<F>&, ResultSink&);
SUBDIV_STREAMER(Curves)
SUBDIV_STREAMER(Pieces)
#undef SUBDIV_STREAMER

}  // namespace subdiv
