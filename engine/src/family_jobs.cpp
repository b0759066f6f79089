#include "family_jobs.hpp"

#include <unistd.h>

#include <algorithm>
#include <optional>

#include "family/curves.hpp"
#include "family/pieces.hpp"
#include "result_range.hpp"
#include "streamer.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv {

namespace {

constexpr int kMaxLevels = 64;

template <typename F>
void check_job(const typename F::Scheme& scheme, const typename F::Batch& batch,
               const RefineOptions& options) {
  if (options.levels < 0 || options.levels > kMaxLevels)
    throw InputError("levels: expected 0.." + std::to_string(kMaxLevels) + ", got " +
                     std::to_string(options.levels));
  F::check(scheme, batch, options);
}

void check_stream(const RefineOptions& options) {
  if (options.all_levels)
    throw InputError("all_levels: a streamed job delivers its last level only");
  if (options.indexed) throw InputError("indexed: an indexed mesh is not streamed");
}

// What a plan holds on the device, or why it does not fit: the capacity rule lives in the plan
// alone, which reports a PlanRefusal in place of itself.
template <typename F>
Measured measured(const PlanOutcome<typename F::Plan>& outcome) {
  if (const auto* refusal = std::get_if<PlanRefusal>(&outcome)) return {0, *refusal};
  return {F::device_bytes(std::get<typename F::Plan>(outcome)), std::nullopt};
}

// The plan, shared with the run that carries it out (CapacityError when it does not fit).
template <typename F>
std::shared_ptr<const typename F::Plan> shared_plan(PlanOutcome<typename F::Plan>&& outcome) {
  return std::make_shared<const typename F::Plan>(plan_or_throw(std::move(outcome)));
}

// Collects a streamed result whole: refine() for a job too large for the device at once.
template <typename F>
class Collector : public ResultSink {
 public:
  explicit Collector(const typename F::Batch& input) : input_(input) {}
  void begin(const ResultLayout& layout) override {
    batch.dim = layout.dim;
    F::shape(batch, layout, input_);
    batch.coords.reserve(layout.points * static_cast<std::size_t>(layout.dim));
  }
  void write(std::span<const double> coords) override {
    batch.coords.insert(batch.coords.end(), coords.begin(), coords.end());
  }
  typename F::Batch batch;

 private:
  const typename F::Batch& input_;
};

// The first output points a chunk's data costs at most per coordinate: two levels of the
// backend's scalars and two results in doubles (the streamer's first guess).
std::uint64_t data_bytes(std::uint64_t points, int dim, Precision precision) {
  const std::uint64_t scalar = precision == Precision::F32 ? 4 : 8;
  return points * static_cast<std::uint64_t>(dim) * (2 * scalar + 2 * sizeof(double));
}

// What a result returned whole may take: the memory limit, else the machine's memory.
std::uint64_t host_memory(const RefineOptions& options) {
  if (options.memory_limit) return *options.memory_limit;
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * page : ~std::uint64_t{0};
}

// The chunks of a stream reuse their device memory for the scope of one stream.
class MemoryReuse {
 public:
  explicit MemoryReuse(RefineBackend& backend) : backend_(backend) { backend_.reuse_memory(true); }
  ~MemoryReuse() { backend_.reuse_memory(false); }
  MemoryReuse(const MemoryReuse&) = delete;
  MemoryReuse& operator=(const MemoryReuse&) = delete;

 private:
  RefineBackend& backend_;
};

// What a job may hold at once: its memory limit, else all there is (the device's limits still
// apply, through the plans the backend measures).
StreamMemory stream_memory(const RefineOptions& options, std::uint64_t held, const Kernels& kernels,
                           bool on_device) {
  StreamMemory memory;
  memory.limit = options.memory_limit.value_or(~std::uint64_t{0} >> 2);
  // A given limit keeps 1/8 of itself and 4 MiB (at most half of it) for the process's
  // working memory beside the job's data; measured on lavapipe (tests/cli/test_cli_stream.cpp).
  if (options.memory_limit) memory.reserve = limit_reserve(memory.limit);
  memory.limited = options.memory_limit.has_value();
  memory.held = held;
  if (options.limit_covers_process) memory.fixed = kernels.cost.total();
  memory.scalar_bytes = on_device && options.precision == Precision::F32 ? 4 : 8;
  memory.max_chunk_points = options.max_chunk_points;
  return memory;
}

// The runner every chunk of a job goes through: the whole job's kernels (`kernels`), so that
// each chunk computes what the whole job would.
template <typename F>
ChunkRunner<F> chunk_runner(RefineBackend& backend, const typename F::Scheme& scheme,
                            const typename F::Batch& input, const RefineOptions& options,
                            const Kernels& kernels, PlanLimits limits) {
  ChunkRunner<F> runner;
  const Precision precision = backend.level_precision(options.precision);
  const KernelChoice choice{kernels.fuse, kernels.unroll, false, false};
  const KernelPolicy& policy = backend.policy();
  runner.step_levels = F::step_levels(scheme, input, kernels.fuse, policy);
  runner.measure = [&scheme, precision, choice, &policy, limits](
                       const typename F::Batch& batch, int levels, std::uint64_t may_hold) {
    PlanLimits within = limits;
    within.memory = std::min(within.memory, may_hold);
    PlanOutcome<typename F::Plan> outcome =
        F::plan(scheme, batch, levels, precision, within, choice, policy);
    MeasuredPlan<F> result;
    result.measured = measured<F>(outcome);
    if (result.measured.fits()) result.plan = shared_plan<F>(std::move(outcome));
    return result;
  };
  // A kept plan was made within less memory than `limits` allow; it runs as it is, since a plan
  // does not depend on the memory it was measured within, only its check does.
  runner.refine = [&backend, &scheme, precision, choice, &policy, limits](
                      const typename F::Batch& batch, int levels,
                      typename ChunkRunner<F>::PlanPtr plan, typename F::Batch& out) {
    if (!plan)
      plan = shared_plan<F>(F::plan(scheme, batch, levels, precision, limits, choice, policy));
    const std::unique_ptr<PreparedRun> run = backend.prepare(scheme, std::move(plan), batch, false);
    run->run();
    run->read_last(out);
  };
  runner.plan_bytes = [](const typename F::Plan& plan) { return F::plan_host_bytes(plan); };
  return runner;
}

// Dispatch counts of a device plan, into a streamed summary's rows from `from` on.
template <typename Plan>
void count_dispatches(const Plan& plan, int from, JobSummary& summary) {
  for (std::size_t l = 1; l < plan.levels.size(); ++l) {
    summary.levels[from + l].dispatches = plan.levels[l].dispatches.size();
    summary.levels[from + l].fused = !plan.levels[l].stored;
  }
}

}  // namespace

template <typename F>
void FamilyJobs<F>::check(const Scheme& scheme, const Batch& batch,
                          const RefineOptions& options) const {
  check_job<F>(scheme, batch, options);
}

template <typename F>
PlanLimits FamilyJobs<F>::limits(const RefineOptions& options, std::uint64_t may_hold) const {
  PlanLimits limits = backend_.limits();
  if (options.memory_limit) limits.memory = std::min(limits.memory, *options.memory_limit);
  limits.memory = std::min(limits.memory, may_hold);
  return limits;
}

template <typename F>
KernelChoice FamilyJobs<F>::whole_choice(const Scheme& scheme, const Batch& batch,
                                         const RefineOptions& options, bool repeated) const {
  KernelChoice choice;
  choice.fuse =
      backend_.on_device() && F::fuse(scheme, batch, options, backend_.policy(), repeated, true);
  choice.all_levels = options.all_levels;
  choice.indexed = options.indexed;
  if (repeated) choice.unroll = F::repeated_unroll(scheme, batch, options, backend_.policy());
  return choice;
}

// The kernels a job prefers or, for a stream whose limit bounds the process, cheaper ones where
// those leave too little of it (pick_kernels).
template <typename F>
Kernels FamilyJobs<F>::kernels(const Scheme& scheme, const Batch& batch,
                               const RefineOptions& options, std::uint64_t held,
                               bool streamed) const {
  if (!backend_.on_device()) return {};
  const KernelPolicy& policy = backend_.policy();
  const typename F::KernelTraits traits = F::kernel_traits(scheme, batch, options, policy);
  const bool fuse = traits.can_fuse && F::fuse(scheme, batch, options, policy, false, true);
  const std::vector<Kernels> candidates =
      kernel_candidates(backend_.driver_bytes(), traits.unroll, fuse, traits.unrolled, traits.fused,
                        traits.pipelines);
  if (!streamed || !options.limit_covers_process || !options.memory_limit)
    return candidates.front();
  const double last = F::output_points(scheme, batch, options.levels);
  const auto points =
      static_cast<std::uint64_t>(std::min(last, static_cast<double>(kOwnPipelineFrom)));
  return pick_kernels(candidates, *options.memory_limit,
                      held + batch.coords.size() * sizeof(double),
                      data_bytes(points, batch.dim, options.precision), backend_.device_name());
}

template <typename F>
typename F::Result FamilyJobs<F>::refine(const Scheme& scheme, const Batch& batch,
                                         const RefineOptions& options, RunTiming& timing) {
  check_job<F>(scheme, batch, options);
  const Precision precision = backend_.level_precision(options.precision);
  const KernelChoice choice = whole_choice(scheme, batch, options, false);
  PlanOutcome<typename F::Plan> plan =
      F::plan(scheme, batch, options.levels, precision, limits(options), choice, backend_.policy());
  const Measured whole = measured<F>(plan);
  typename F::Result result;
  if (whole.fits()) {
    const std::unique_ptr<PreparedRun> run =
        backend_.prepare(scheme, shared_plan<F>(std::move(plan)), batch, options.all_levels);
    const RunTiming t = run->run();
    if (backend_.on_device()) timing = t;
    run->read(result);
  } else {
    // Too large to hold on the device at once: streamed into one batch, where that fits.
    const std::uint64_t bytes = saturating_u64(F::output_points(scheme, batch, options.levels) *
                                                   batch.dim * static_cast<double>(sizeof(double)),
                                               ~std::uint64_t{0} >> 2);
    if (!backend_.on_device() || options.all_levels || bytes > host_memory(options))
      throw CapacityError(whole.refusal->why, whole.refusal->needed);
    Collector<F> collector(batch);
    stream(scheme, batch, options, collector, bytes);
    result.levels.push_back(std::move(collector.batch));
  }
  check_levels(result, scheme, batch, options);
  return result;
}

template <typename F>
StreamReport FamilyJobs<F>::stream(const Scheme& scheme, const Batch& batch,
                                   const RefineOptions& options, ResultSink& sink,
                                   std::uint64_t held) {
  check_stream(options);
  check_job<F>(scheme, batch, options);
  F::check_levels_fit(scheme, batch, options.levels);
  backend_.level_precision(options.precision);
  const Kernels chosen = kernels(scheme, batch, options, held, true);
  const ChunkRunner<F> runner =
      chunk_runner<F>(backend_, scheme, batch, options, chosen, limits(options));
  const StreamMemory memory = stream_memory(options, held, chosen, backend_.on_device());
  const RunnerAt<F> runner_at = [&](int levels) {
    RefineOptions at = options;
    at.levels = levels;
    return chunk_runner<F>(backend_, scheme, batch, at, kernels(scheme, batch, at, held, true),
                           limits(at));
  };
  PlannedStream<F> planned =
      plan_stream<F>(scheme, batch, options.levels, memory, runner, runner_at);
  const MemoryReuse reuse(backend_);
  RangeCheckingSink checked(sink, options.levels, options.precision,
                            first_overflow_level(scheme, batch, options.levels, options.precision));
  return run_stream<F>(std::move(planned), batch, options.levels, runner, checked);
}

template <typename F>
typename FamilyJobs<F>::Prepared FamilyJobs<F>::prepare(const Scheme& scheme, const Batch& batch,
                                                        const RefineOptions& options,
                                                        bool repeated) {
  check_job<F>(scheme, batch, options);
  const Precision precision = backend_.level_precision(options.precision);
  auto plan =
      shared_plan<F>(F::plan(scheme, batch, options.levels, precision, limits(options),
                             whole_choice(scheme, batch, options, repeated), backend_.policy()));
  Prepared prepared;
  prepared.device_bytes = F::device_bytes(*plan);
  prepared.run = backend_.prepare(scheme, std::move(plan), batch, options.all_levels);
  return prepared;
}

template <typename F>
JobSummary FamilyJobs<F>::summarize(const Scheme& scheme, const Batch& batch,
                                    const RefineOptions& options) {
  check_job<F>(scheme, batch, options);
  const Precision precision = backend_.level_precision(options.precision);
  const auto dim = static_cast<std::uint64_t>(batch.dim);
  const std::uint64_t scalar = precision == Precision::F32 ? 4 : 8;
  const bool streamed = F::streamable(options);
  const Kernels chosen = kernels(scheme, batch, options, 0, streamed);
  const KernelChoice choice{chosen.fuse, chosen.unroll, options.all_levels, options.indexed};
  const KernelPolicy& policy = backend_.policy();
  std::optional<PlannedStream<F>> planned;
  if (streamed) {
    F::check_levels_fit(scheme, batch, options.levels);
    const ChunkRunner<F> runner =
        chunk_runner<F>(backend_, scheme, batch, options, chosen, limits(options));
    const RunnerAt<F> runner_at = [&](int levels) {
      RefineOptions at = options;
      at.levels = levels;
      return chunk_runner<F>(backend_, scheme, batch, at, kernels(scheme, batch, at, 0, true),
                             limits(at));
    };
    planned =
        plan_stream<F>(scheme, batch, options.levels,
                       stream_memory(options, 0, chosen, backend_.on_device()), runner, runner_at);
  }
  const StreamPeak peak = planned ? planned->peak : StreamPeak{};
  JobSummary summary;
  summary.device = backend_.device_name();
  // The plans the stream measured where it kept them, else made here.
  const auto plan_of = [&](const std::shared_ptr<const typename F::Plan>& kept,
                           const typename F::Batch& shape, int levels) {
    return kept ? kept
                : shared_plan<F>(
                      F::plan(scheme, shape, levels, precision, limits(options), choice, policy));
  };
  const auto first_kept = [&]() {
    return planned && !planned->chunk_plans.empty() ? planned->chunk_plans.front() : nullptr;
  };
  if (!planned || planned->whole()) {
    const auto held_plan = plan_of(first_kept(), batch, options.levels);
    const typename F::Plan& plan = *held_plan;
    summary.device_bytes = F::device_bytes(plan);
    summary.kernel = backend_.kernel_name(plan);
    std::uint64_t results = 0;  // the levels returned, in doubles
    for (std::size_t l = 0; l < plan.levels.size(); ++l) {
      summary.levels.push_back(F::summary_level(plan, l));
      if (l > 0 && (options.all_levels || l + 1 == plan.levels.size()))
        results += F::points(plan, l) * dim * sizeof(double);
    }
    summary.chunk_points = F::last_points(plan, batch);
    summary.stream_peak_bytes = peak.total;
    if (!backend_.on_device()) {  // the reference holds every level as doubles
      summary.device_bytes = 0;
      for (JobSummary::Level& level : summary.levels) {
        level.bytes = level.points * dim * sizeof(double);
        level.dispatches = 0;
        summary.device_bytes += level.bytes;
      }
    }
    const std::uint64_t data =
        peak.total > 0 ? peak.total
                       : summary.device_bytes + results + batch.coords.size() * sizeof(double);
    summary.process_peak_bytes = data + chosen.cost.total();
  } else {
    const typename F::StreamPlan& cut = planned->plan;
    const int split = F::split_level(cut);
    summary.device_bytes = peak.device;
    for (int l = 0; l <= options.levels; ++l) {
      JobSummary::Level level = F::stream_level(scheme, batch, l, scalar);
      level.chunks = l <= split ? 1 : F::chunk_count(cut);
      summary.levels.push_back(level);
    }
    if (backend_.on_device()) {  // the dispatches of the split level's job and the first chunk's
      if (split > 0) count_dispatches(*plan_of(planned->split_plan, batch, split), 0, summary);
      const typename F::Batch first =
          F::chunk_shape(cut, cut.chunks.front(), F::split_shape(cut, batch));
      const auto chunk_plan = plan_of(first_kept(), first, options.levels - split);
      const typename F::Plan& chunk = *chunk_plan;
      summary.kernel = backend_.kernel_name(chunk);
      count_dispatches(chunk, split, summary);
    }
    summary.chunks = F::chunk_count(cut);
    summary.split_level = split;
    for (const typename F::Chunk& chunk : cut.chunks)
      summary.chunk_points = std::max(summary.chunk_points, F::chunk_points(cut, chunk, batch));
    summary.stream_peak_bytes = peak.total;
    summary.process_peak_bytes = peak.total + chosen.cost.total();
  }
  summary.driver_bytes = chosen.cost.driver;
  summary.compile_bytes = chosen.cost.kernels;
  if (backend_.on_device()) summary.kernels = kernel_class_name(chosen.cost.kernel);
  return summary;
}

template class FamilyJobs<Curves>;
template class FamilyJobs<Pieces>;

}  // namespace subdiv
