// The Refiner: checks a job, plans it, and runs it on the CPU reference or the Vulkan backend.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <type_traits>

#include "plan.hpp"
#include "process_memory.hpp"
#include "result_range.hpp"
#include "streamer.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/size_cast.hpp"
#include "vulkan/backend.hpp"
#include "vulkan/ceilings.hpp"

namespace subdiv {

namespace {

constexpr int kMaxLevels = 64;
// Outputs over all levels from which a one-off mask job fuses levels on a CPU device,
// where the fused pipeline's compile must be earned back (BENCHMARKS.md, entry 16).
constexpr std::uint64_t kFuseMasksFrom = std::uint64_t{1} << 27;

void check_options(const RefineOptions& options) {
  if (options.levels < 0 || options.levels > kMaxLevels)
    throw InputError("levels: expected 0.." + std::to_string(kMaxLevels) + ", got " +
                     std::to_string(options.levels));
}

void check_finite(const std::vector<double>& coords, const char* what) {
  for (std::size_t i = 0; i < coords.size(); ++i)
    if (!std::isfinite(coords[i]))
      throw InputError(std::string(what) + ": coordinate " + std::to_string(i) + " is not finite");
}

void check_batch(const CurveBatch& b) {
  if (b.dim < 1 || b.dim > 4)
    throw InputError("curves: dimension must be 1..4, got " + std::to_string(b.dim));
  if (b.offsets.empty() || b.offsets.front() != 0 || b.offsets.size() != b.closed.size() + 1)
    throw InputError("curves: offsets must start at 0 and hold one entry per curve plus one");
  for (std::size_t c = 0; c < b.curve_count(); ++c)
    if (b.offsets[c + 1] <= b.offsets[c])
      throw InputError("curves[" + std::to_string(c) + "]: a curve needs at least one point");
  if (b.coords.size() != b.point_count() * static_cast<std::size_t>(b.dim))
    throw InputError("curves: " + std::to_string(b.coords.size()) + " coordinates for " +
                     std::to_string(b.point_count()) + " points of dimension " +
                     std::to_string(b.dim));
  check_finite(b.coords, "curves");
}

void check_batch(const IfsScheme& scheme, const PieceBatch& b) {
  if (b.dim < 1 || b.dim > 4)
    throw InputError("pieces: dimension must be 1..4, got " + std::to_string(b.dim));
  if (b.tuple_size != scheme.tuple_size)
    throw InputError("pieces: the scheme takes tuples of " + std::to_string(scheme.tuple_size) +
                     " points, the pieces have " + std::to_string(b.tuple_size));
  if (b.coords.size() % (static_cast<std::size_t>(b.tuple_size) * b.dim) != 0)
    throw InputError("pieces: the coordinates do not make whole pieces");
  check_finite(b.coords, "pieces");
}

// An indexed mesh shares every point a parent's rows make twice: bit-identical rows (the matrix
// form repeats each shared corner) become one row, computed once; the pieces are the same sums.
IfsScheme distinct_rows(const IfsScheme& scheme) {
  scheme.validate();
  const auto r = static_cast<std::size_t>(scheme.tuple_size);
  IfsScheme out;
  out.tuple_size = scheme.tuple_size;
  out.name = scheme.name;
  for (const std::vector<int>& map : scheme.maps) {
    std::vector<int> list;
    for (const int q : map) {
      const auto row = scheme.rows.begin() + static_cast<std::ptrdiff_t>(q * r);
      std::size_t found = 0;
      while (found * r < out.rows.size() &&
             !std::equal(row, row + static_cast<std::ptrdiff_t>(r),
                         out.rows.begin() + static_cast<std::ptrdiff_t>(found * r)))
        ++found;
      if (found * r == out.rows.size())
        out.rows.insert(out.rows.end(), row, row + static_cast<std::ptrdiff_t>(r));
      list.push_back(static_cast<int>(found));
    }
    out.maps.push_back(std::move(list));
  }
  return out;
}

// The CPU backend plans too: the same size and capacity checks as on a device.
PlanLimits host_limits(const RefineOptions& options) {
  PlanLimits limits;
  limits.max_binding_bytes = ~std::uint64_t{0} >> 2;
  limits.max_allocation = ~std::uint64_t{0} >> 2;
  limits.max_groups = ~std::uint32_t{0};
  limits.memory = options.memory_limit.value_or(~std::uint64_t{0} >> 2);
  return limits;
}

PlanLimits device_limits(const vk::VulkanBackend& backend, const RefineOptions& options) {
  PlanLimits limits = backend.limits();
  if (options.memory_limit) limits.memory = std::min(limits.memory, *options.memory_limit);
  return limits;
}

// The shape a streamed result announces, given to the batch that collects it.
void shape(CurveBatch& batch, const ResultLayout& layout) {
  batch.offsets.assign(layout.offsets.begin(), layout.offsets.end());
  batch.closed.clear();  // the caller's flags: the layout does not carry them
}
void shape(PieceBatch& batch, const ResultLayout& layout) { batch.tuple_size = layout.tuple_size; }

// Collects a streamed result whole: refine() for a job too large for the device at once.
template <typename Batch>
class Collector : public ResultSink {
 public:
  void begin(const ResultLayout& layout) override {
    batch.dim = layout.dim;
    shape(batch, layout);
    batch.coords.reserve(layout.points * static_cast<std::size_t>(layout.dim));
  }
  void write(std::span<const double> coords) override {
    batch.coords.insert(batch.coords.end(), coords.begin(), coords.end());
  }
  Batch batch;
};

// The outputs of a mask job over all its levels (for the kernel choice of its chunks).
std::uint64_t outputs_over_levels(const MaskScheme& scheme, const CurveBatch& curves, int levels) {
  double total = 0;  // sizes saturate at 2^62: summed in floating point
  for (std::size_t c = 0; c < curves.curve_count(); ++c)
    for (int l = 1; l <= levels; ++l)
      total += static_cast<double>(
          refined_size(curves.curve_size(c), curves.closed[c] != 0, scheme.support(), l));
  return saturating_u64(total);
}

// The first output points a chunk's data costs at most per coordinate: two levels of the
// backend's scalars and two results in doubles (streamer.cpp's first guess).
std::uint64_t data_bytes(std::uint64_t points, int dim, Precision precision, bool device) {
  const std::uint64_t scalar = device && precision == Precision::F32 ? 4 : 8;
  return points * static_cast<std::uint64_t>(dim) * (2 * scalar + 2 * sizeof(double));
}

// The chunks of a stream reuse their device memory (see VulkanBackend::reuse_memory) for the
// scope of one stream.
class MemoryReuse {
 public:
  explicit MemoryReuse(vk::VulkanBackend* backend) : backend_(backend) {
    if (backend_) backend_->reuse_memory(true);
  }
  ~MemoryReuse() {
    if (backend_) backend_->reuse_memory(false);
  }
  MemoryReuse(const MemoryReuse&) = delete;
  MemoryReuse& operator=(const MemoryReuse&) = delete;

 private:
  vk::VulkanBackend* backend_;
};

}  // namespace

class PreparedJob::Impl {
 public:
  std::unique_ptr<vk::DeviceJob> job;
  std::uint64_t device_bytes = 0;
};

PreparedJob::PreparedJob(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PreparedJob::PreparedJob(PreparedJob&&) noexcept = default;
PreparedJob& PreparedJob::operator=(PreparedJob&&) noexcept = default;
PreparedJob::~PreparedJob() = default;

RunTiming PreparedJob::run() {
  const vk::ExecutionTiming t = impl_->job->run();
  return {t.wall_ms, t.gpu_ms};
}
CurveResult PreparedJob::curves() const { return impl_->job->curves(); }
IndexedPieces PreparedJob::indexed() const { return impl_->job->indexed(); }
PieceResult PreparedJob::pieces() const { return impl_->job->pieces(); }
std::uint64_t PreparedJob::device_bytes() const { return impl_->device_bytes; }

// SUBDIV_VALIDATION=1 (or =sync, adding synchronization validation) turns validation on for
// every Refiner of the process, so that whole programs (the CLI in its tests) run validated.
RefinerOptions with_environment(RefinerOptions options) {
  if (const char* env = std::getenv("SUBDIV_VALIDATION")) {
    const std::string value = env;
    if (value == "1" || value == "sync") options.validation = true;
    if (value == "sync") options.sync_validation = true;
  }
  return options;
}

class Refiner::Impl {
 public:
  explicit Impl(const RefinerOptions& options) : options_(with_environment(options)) {
    if (options_.backend != Backend::Vulkan) return;
    // What the loader, the driver and any layer keep resident, for limits that bound the
    // process (RefineOptions::limit_covers_process).
    const std::uint64_t before = resident_bytes();
    vulkan_.emplace(options_);
    const std::uint64_t after = resident_bytes();
    driver_bytes_ = after > before ? after - before : 0;
  }

  CurveResult refine(const MaskScheme& scheme, const CurveBatch& curves,
                     const RefineOptions& options) {
    if (!vulkan_) {
      check(scheme, curves, options);
      // Plans for the CPU too (scalar size 8), for the same errors before any work is done.
      plan_mask(scheme, curves, options.levels, Precision::F64, host_limits(options));
      CurveResult result;
      result.levels = reference::refine_curves(scheme, curves, options.levels, options.all_levels);
      check_levels(result, scheme, curves, options);
      return result;
    }
    CurveResult result = refine_on_device(scheme, curves, options, &PreparedJob::curves);
    check_levels(result, scheme, curves, options);
    return result;
  }

  StreamReport stream(const MaskScheme& scheme, const CurveBatch& curves,
                      const RefineOptions& options, ResultSink& sink, std::uint64_t held = 0) {
    check_stream(options);
    check(scheme, curves, options);
    check_open_curves(scheme, curves, options.levels);
    if (vulkan_) check_precision(options.precision);
    const Kernels kernels = mask_kernels(scheme, curves, options, held, true);
    const auto backend = curve_backend(scheme, curves, options, kernels);
    const StreamMemory memory = stream_memory(options, held, kernels);
    const CurveStreamPlan plan = plan_curve_job(scheme, curves, options.levels, memory, backend,
                                                curve_backends(scheme, curves, options, held));
    const MemoryReuse reuse(vulkan());
    RangeCheckingSink checked(
        sink, options.levels, options.precision,
        first_overflow_level(scheme, curves, options.levels, options.precision));
    return run_curve_stream(plan, curves, options.levels, backend, checked);
  }

  // `repeated`: set up to run many times (Refiner::prepare), so fusion pays for its compile.
  PreparedJob prepare(const MaskScheme& scheme, const CurveBatch& curves,
                      const RefineOptions& options, bool repeated = true) {
    check(scheme, curves, options);
    need_vulkan();
    check_precision(options.precision);
    auto plan = std::make_shared<const MaskPlan>(plan_mask(
        scheme, curves, options.levels, options.precision, device_limits(*vulkan_, options),
        fuse_levels(scheme, curves, options, repeated)));
    auto impl = std::make_unique<PreparedJob::Impl>();
    impl->device_bytes = plan->device_bytes;
    impl->job = vulkan_->prepare(std::move(plan), curves, options.all_levels);
    return PreparedJob(std::move(impl));
  }

  void check(const MaskScheme& scheme, const CurveBatch& curves, const RefineOptions& options) {
    check_options(options);
    check_batch(curves);
    check_input_range(curves, options.precision);
    if (scheme.coefficients.empty()) throw InputError("scheme: the mask is empty");
    check_finite(scheme.coefficients, "scheme.mask");
    if (!options.allow_non_affine && !scheme.is_affine())
      throw InputError("scheme: " + scheme.name +
                       " is not affine (its even and its odd coefficients must each sum to 1); "
                       "use --allow-non-affine to refine anyway");
  }

  PieceResult refine(const IfsScheme& scheme, const PieceBatch& pieces,
                     const RefineOptions& options) {
    if (options.indexed)
      throw InputError("indexed: an indexed mesh comes from Refiner::refine_indexed");
    if (!vulkan_) {
      check(scheme, pieces, options);
      plan_ifs(scheme, pieces, options.levels, Precision::F64, host_limits(options));
      PieceResult result;
      result.levels = reference::refine_pieces(scheme, pieces, options.levels, options.all_levels);
      check_levels(result, scheme, pieces, options);
      return result;
    }
    PieceResult result = refine_on_device(scheme, pieces, options, &PreparedJob::pieces);
    check_levels(result, scheme, pieces, options);
    return result;
  }

  StreamReport stream(const IfsScheme& scheme, const PieceBatch& pieces,
                      const RefineOptions& options, ResultSink& sink, std::uint64_t held = 0) {
    check_stream(options);
    check(scheme, pieces, options);
    if (vulkan_) check_precision(options.precision);
    const Kernels kernels = piece_kernels(scheme, pieces, options, held, true);
    const auto backend = piece_backend(scheme, options, kernels);
    const StreamMemory memory = stream_memory(options, held, kernels);
    const PieceStreamPlan plan = plan_piece_job(scheme, pieces, options.levels, memory, backend,
                                                piece_backends(scheme, pieces, options, held));
    const MemoryReuse reuse(vulkan());
    RangeCheckingSink checked(
        sink, options.levels, options.precision,
        first_overflow_level(scheme, pieces, options.levels, options.precision));
    return run_piece_stream(plan, pieces, options.levels, backend, checked);
  }

  // `repeated`: set up to run many times (Refiner::prepare), so fusion pays for its compile.
  PreparedJob prepare(const IfsScheme& scheme, const PieceBatch& pieces,
                      const RefineOptions& options, bool repeated = true) {
    check(scheme, pieces, options);
    need_vulkan();
    check_precision(options.precision);
    const IfsPlan plan = plan_pieces(scheme, pieces, options.levels, options.precision,
                                     device_limits(*vulkan_, options), options,
                                     fuse_levels(scheme, pieces, options, repeated));
    auto impl = std::make_unique<PreparedJob::Impl>();
    impl->job = vulkan_->prepare(plan, scheme, pieces, options.all_levels);
    impl->device_bytes = plan.device_bytes;
    return PreparedJob(std::move(impl));
  }

  IndexedPieces refine_indexed(const IfsScheme& scheme, const PieceBatch& pieces,
                               RefineOptions options) {
    options.indexed = true;
    check(scheme, pieces, options);
    if (!vulkan_) {
      // The same mesh as on Vulkan: its last level made by the two-level scheme when the
      // plan fuses it there (rows of the level two up), computed by the reference.
      const std::optional<IfsScheme> two =
          options.levels >= 2 && fuse_levels(scheme, pieces, options, false)
              ? fusable_two_levels(scheme)
              : std::nullopt;
      const IfsPlan plan = plan_ifs(scheme, pieces, options.levels, Precision::F64,
                                    host_limits(options), true, two ? &*two : nullptr);
      if (options.levels - plan.levels.back().from == 1)
        return reference::refine_indexed(scheme, pieces, options.levels);
      IndexedPieces mesh;
      mesh.dim = pieces.dim;
      mesh.tuple_size = scheme.tuple_size;
      mesh.rows = two->row_count();
      mesh.maps = two->maps;
      mesh.coords = reference::ifs_rows(
          *two, reference::refine_pieces(scheme, pieces, options.levels - 2).back().coords,
          pieces.dim);
      return mesh;
    }
    PreparedJob job = prepare(scheme, pieces, options, false);
    last_timing_ = job.run();
    return job.indexed();
  }

  void check(const IfsScheme& scheme, const PieceBatch& pieces, const RefineOptions& options) {
    check_options(options);
    if (options.indexed && options.all_levels)
      throw InputError("indexed: an indexed mesh holds the last level only, not all levels");
    scheme.validate();
    check_batch(scheme, pieces);
    check_input_range(pieces, options.precision);
    if (!options.allow_non_affine && !scheme.is_affine())
      throw InputError("scheme: " + scheme.name +
                       " is not affine (every row must sum to 1); use --allow-non-affine to "
                       "refine anyway");
  }

  JobSummary summarize(const MaskScheme& scheme, const CurveBatch& curves,
                       const RefineOptions& options) {
    check(scheme, curves, options);
    if (vulkan_) check_precision(options.precision);
    const Precision precision = vulkan_ ? options.precision : Precision::F64;
    const auto dim = static_cast<std::uint64_t>(curves.dim);
    const std::uint64_t scalar = precision == Precision::F32 ? 4 : 8;
    const Kernels kernels = mask_kernels(scheme, curves, options, 0, !options.all_levels);
    std::optional<CurveStreamPlan> stream_plan;
    StreamPeak peak;
    if (!options.all_levels) {
      check_open_curves(scheme, curves, options.levels);
      const auto backend = curve_backend(scheme, curves, options, kernels);
      const StreamMemory memory = stream_memory(options, 0, kernels);
      stream_plan = plan_curve_job(scheme, curves, options.levels, memory, backend,
                                   curve_backends(scheme, curves, options, 0));
      peak = stream_peak(*stream_plan, curves, options.levels, memory, backend);
    }
    if (!stream_plan || (stream_plan->chunks.size() <= 1 && stream_plan->split_level == 0)) {
      const MaskPlan plan =
          plan_mask(scheme, curves, options.levels, precision, limits(options), kernels.fuse);
      JobSummary summary = summary_base(plan.device_bytes);
      if (vulkan_) summary.kernel = vulkan_->kernel_name(plan);
      std::uint64_t results = 0;  // the levels returned, in doubles
      for (std::size_t l = 0; l < plan.levels.size(); ++l) {
        const MaskLevelPlan& lp = plan.levels[l];
        summary.levels.push_back({lp.points, 0, lp.device_points * plan.dim * plan.scalar_bytes,
                                  lp.chunks.size(), 1, !lp.stored});
        if (l > 0 && (options.all_levels || l + 1 == plan.levels.size()))
          results += lp.points * dim * sizeof(double);
      }
      summary.chunk_points = plan.levels.back().points;
      summary.stream_peak_bytes = peak.total;
      summary = for_backend(summary, dim);
      const std::uint64_t data =
          peak.total > 0 ? peak.total
                         : summary.device_bytes + results + curves.coords.size() * sizeof(double);
      return with_process(summary, kernels, data);
    }
    JobSummary summary = summary_base(peak.device);
    for (int l = 0; l <= options.levels; ++l) {
      std::uint64_t points = 0;
      for (std::size_t c = 0; c < curves.curve_count(); ++c)
        points += refined_size(curves.curve_size(c), curves.closed[c] != 0, scheme.support(), l);
      const std::uint64_t chunks = l <= stream_plan->split_level ? 1 : stream_plan->chunks.size();
      summary.levels.push_back({points, 0, points * dim * scalar, 0, chunks});
    }
    if (vulkan_) {  // the dispatches of the split level's job and of the first chunk's
      const int split = stream_plan->split_level;
      const auto count = [&](const MaskPlan& plan, int from) {
        for (std::size_t l = 1; l < plan.levels.size(); ++l) {
          summary.levels[from + l].dispatches = plan.levels[l].chunks.size();
          summary.levels[from + l].fused = !plan.levels[l].stored;
        }
      };
      if (split > 0)
        count(plan_mask(scheme, curves, split, precision, limits(options), kernels.fuse), 0);
      const CurveBatch first =
          chunk_batch(stream_plan->chunks.front(), split_sizes(*stream_plan, curves), false);
      MaskPlan chunk = plan_mask(scheme, first, options.levels - split, precision, limits(options),
                                 kernels.fuse);
      chunk.unrolled = kernels.unroll;
      summary.kernel = vulkan_->kernel_name(chunk);
      count(chunk, split);
    }
    summary.chunks = stream_plan->chunks.size();
    summary.split_level = stream_plan->split_level;
    for (const CurveChunk& chunk : stream_plan->chunks)
      summary.chunk_points = std::max(summary.chunk_points, chunk.produced);
    summary.stream_peak_bytes = peak.total;
    return with_process(summary, kernels, peak.total);
  }

  JobSummary summarize(const IfsScheme& scheme, const PieceBatch& pieces,
                       const RefineOptions& options) {
    check(scheme, pieces, options);
    if (vulkan_) check_precision(options.precision);
    const Precision precision = vulkan_ ? options.precision : Precision::F64;
    const auto dim = static_cast<std::uint64_t>(pieces.dim);
    const auto r = static_cast<std::uint64_t>(pieces.tuple_size);
    const std::uint64_t scalar = precision == Precision::F32 ? 4 : 8;
    const bool streamed = !options.all_levels && !options.indexed;  // an indexed mesh is whole
    const Kernels kernels = piece_kernels(scheme, pieces, options, 0, streamed);
    std::optional<PieceStreamPlan> stream_plan;
    StreamPeak peak;
    if (streamed) {
      const auto backend = piece_backend(scheme, options, kernels);
      const StreamMemory memory = stream_memory(options, 0, kernels);
      stream_plan = plan_piece_job(scheme, pieces, options.levels, memory, backend,
                                   piece_backends(scheme, pieces, options, 0));
      peak = stream_peak(*stream_plan, pieces, options.levels, memory, backend);
    }
    if (!stream_plan || (stream_plan->chunks.size() <= 1 && stream_plan->split_level == 0)) {
      const IfsPlan plan = plan_pieces(scheme, pieces, options.levels, precision, limits(options),
                                       options, kernels.fuse, kernels.unroll);
      JobSummary summary = summary_base(plan.device_bytes);
      if (vulkan_) summary.kernel = vulkan_->kernel_name(plan);
      std::uint64_t results = 0;  // the levels returned, in doubles
      for (std::size_t l = 0; l < plan.levels.size(); ++l) {
        const IfsLevelPlan& lp = plan.levels[l];
        const std::uint64_t points = lp.pieces * static_cast<std::uint64_t>(lp.tuple);
        summary.levels.push_back({points, lp.pieces,
                                  lp.stored ? lp.device_scalars * plan.scalar_bytes : 0,
                                  lp.chunks.size(), 1, !lp.stored});
        if (l > 0 && (options.all_levels || l + 1 == plan.levels.size()))
          results += points * dim * sizeof(double);
      }
      summary.chunk_points = plan.levels.back().pieces * r;
      summary.stream_peak_bytes = peak.total;
      summary = for_backend(summary, dim);
      const std::uint64_t data =
          peak.total > 0 ? peak.total
                         : summary.device_bytes + results + pieces.coords.size() * sizeof(double);
      return with_process(summary, kernels, data);
    }
    JobSummary summary = summary_base(peak.device);
    std::uint64_t level_pieces = pieces.piece_count();
    for (int l = 0; l <= options.levels; ++l) {
      const std::uint64_t chunks = l <= stream_plan->split_level ? 1 : stream_plan->chunks.size();
      summary.levels.push_back(
          {level_pieces * r, level_pieces, level_pieces * r * dim * scalar, 0, chunks});
      level_pieces *= static_cast<std::uint64_t>(scheme.map_count());
    }
    if (vulkan_) {  // the dispatches of the split level's job and of the first chunk's
      const int split = stream_plan->split_level;
      const auto count = [&](const IfsPlan& plan, int from) {
        for (std::size_t l = 1; l < plan.levels.size(); ++l) {
          summary.levels[from + l].dispatches = plan.levels[l].chunks.size();
          summary.levels[from + l].fused = !plan.levels[l].stored;
        }
      };
      if (split > 0)
        count(plan_pieces(scheme, pieces, split, precision, limits(options), options, kernels.fuse,
                          kernels.unroll),
              0);
      PieceBatch first;
      first.dim = pieces.dim;
      first.tuple_size = pieces.tuple_size;
      first.coords.resize(stream_plan->chunks.front().count * r * dim);
      const IfsPlan chunk = plan_pieces(scheme, first, options.levels - split, precision,
                                        limits(options), options, kernels.fuse, kernels.unroll);
      summary.kernel = vulkan_->kernel_name(chunk);
      count(chunk, split);
    }
    summary.chunks = stream_plan->chunks.size();
    summary.split_level = stream_plan->split_level;
    const std::uint64_t subtree =
        stream_plan->pieces / std::max<std::uint64_t>(1, stream_plan->split_pieces);
    for (const PieceChunk& chunk : stream_plan->chunks)
      summary.chunk_points = std::max(summary.chunk_points, chunk.count * subtree * r);
    summary.stream_peak_bytes = peak.total;
    return with_process(summary, kernels, peak.total);
  }

  Backend backend() const { return options_.backend; }
  RunTiming last_timing() const { return last_timing_; }
  vk::VulkanBackend* vulkan() { return vulkan_ ? &*vulkan_ : nullptr; }
  const DeviceInfo* device() const { return vulkan_ ? &vulkan_->device() : nullptr; }
  ValidationReport validation_report() const {
    return vulkan_ ? vulkan_->validation_report() : ValidationReport{};
  }

 private:
  // refine() on Vulkan: the job prepared and run whole, or, when it is too large for the device
  // at once, refined in chunks into one batch if that fits in memory. `last` reads the result.
  template <typename Scheme, typename Batch, typename Result>
  Result refine_on_device(const Scheme& scheme, const Batch& batch, const RefineOptions& options,
                          Result (PreparedJob::*last)() const) {
    std::optional<PreparedJob> job;
    try {
      job.emplace(prepare(scheme, batch, options, false));
    } catch (const CapacityError&) {
      const std::uint64_t bytes = result_bytes(scheme, batch, options);
      if (options.all_levels || bytes > host_memory(options)) throw;
      Collector<Batch> collector;
      stream(scheme, batch, options, collector, bytes);
      if constexpr (std::is_same_v<Batch, CurveBatch>) collector.batch.closed = batch.closed;
      Result result;
      result.levels.push_back(std::move(collector.batch));
      return result;
    }
    last_timing_ = job->run();
    return ((*job).*last)();
  }

  static void check_stream(const RefineOptions& options) {
    if (options.all_levels)
      throw InputError("all_levels: a streamed job delivers its last level only");
    if (options.indexed) throw InputError("indexed: an indexed mesh is not streamed");
  }

  // What a job may hold at once: its memory limit, else all there is (the device's limits
  // still apply, through the plans the backends measure).
  StreamMemory stream_memory(const RefineOptions& options, std::uint64_t held,
                             const Kernels& kernels) const {
    StreamMemory memory;
    memory.limit = options.memory_limit.value_or(~std::uint64_t{0} >> 2);
    // A given limit keeps 1/8 of itself and 4 MiB (at most half of it) for the process's
    // working memory beside the job's data; measured on lavapipe (tests/test_cli_stream.cpp).
    if (options.memory_limit) memory.reserve = limit_reserve(memory.limit);
    memory.limited = options.memory_limit.has_value();
    memory.held = held;
    if (options.limit_covers_process) memory.fixed = kernels.cost.total();
    memory.scalar_bytes = vulkan_ && options.precision == Precision::F32 ? 4 : 8;
    memory.max_chunk_points = options.max_chunk_points;
    return memory;
  }

  // The kernels of a mask job: those unroll_mask_kernel and fuse_levels prefer or, for a
  // stream (`streamed`) whose limit bounds the process, cheaper ones where those leave too
  // little of it (pick_kernels).
  Kernels mask_kernels(const MaskScheme& scheme, const CurveBatch& curves,
                       const RefineOptions& options, std::uint64_t held, bool streamed) const {
    if (!vulkan_) return {};
    const bool unroll =
        unroll_mask_kernel(scheme.support(), outputs_over_levels(scheme, curves, options.levels));
    const bool fuse = fuse_levels(scheme, curves, options, false);
    // Blocks of 24 outputs in 2-D compile dearest of the one-level kernels (docs/memory.md).
    const bool wide = curves.dim == 2 &&
                      one_level_block(scheme.support(), 2, options.precision) > min_mask_block(2);
    // Two pipelines a step (a batch's, a single curve's); fused: the group's and the rest's.
    const std::vector<Kernels> candidates = kernel_candidates(
        driver_bytes_, unroll, fuse, wide ? KernelClass::MaskWide : KernelClass::MaskUnrolled,
        KernelClass::MaskFused, {2, 2, 4});
    if (!streamed) return candidates.front();
    double last = 0;  // the last level's outputs
    for (std::size_t c = 0; c < curves.curve_count(); ++c)
      last += static_cast<double>(refined_size(curves.curve_size(c), curves.closed[c] != 0,
                                               scheme.support(), options.levels));
    const auto points =
        static_cast<std::uint64_t>(std::min(last, static_cast<double>(kOwnPipelineFrom)));
    return pick(candidates, options, held + curves.coords.size() * sizeof(double),
                data_bytes(points, curves.dim, options.precision, true));
  }

  // The kernels of an IFS job, as mask_kernels chooses them: the unrolled kernel where the
  // scheme fits it, its levels fused by fuse_levels; else, or when those leave too little of
  // a limit that bounds the process, no fusion, then ifs_level.
  Kernels piece_kernels(const IfsScheme& scheme, const PieceBatch& pieces,
                        const RefineOptions& options, std::uint64_t held, bool streamed) const {
    if (!vulkan_) return {};
    PieceBatch one;  // the unrolled kernel's choice depends on the scheme and the shape alone
    one.dim = pieces.dim;
    one.tuple_size = pieces.tuple_size;
    one.coords.assign(static_cast<std::size_t>(pieces.tuple_size * pieces.dim), 0.0);
    const bool unroll =
        plan_ifs(scheme, one, 1, options.precision, host_limits(RefineOptions{})).group > 0;
    const bool fuse = unroll && options.levels >= 2 &&
                      fuse_levels(scheme, pieces, options, false) &&
                      fusable_two_levels(scheme).has_value();
    // The level's pipeline; unrolled, a large last level's too (whole lines); fused, a pair's.
    const std::vector<Kernels> candidates = kernel_candidates(
        driver_bytes_, unroll, fuse, KernelClass::IfsUnrolled, KernelClass::IfsFused, {1, 2, 3});
    if (!streamed) return candidates.front();
    double last = static_cast<double>(pieces.coords.size()) / pieces.dim;
    for (int l = 0; l < options.levels; ++l) last *= scheme.map_count();
    const auto points =
        static_cast<std::uint64_t>(std::min(last, static_cast<double>(kOwnPipelineFrom)));
    return pick(candidates, options, held + pieces.coords.size() * sizeof(double),
                data_bytes(points, pieces.dim, options.precision, true));
  }

  // pick_kernels within the limit, when it bounds the process; else the preferred kernels.
  Kernels pick(const std::vector<Kernels>& candidates, const RefineOptions& options,
               std::uint64_t held, std::uint64_t least) const {
    if (!options.limit_covers_process || !options.memory_limit) return candidates.front();
    return pick_kernels(candidates, *options.memory_limit, held, least, vulkan_->device().name);
  }

  // The summary with the process's peak: the job's data plus what its kernels cost.
  JobSummary with_process(JobSummary summary, const Kernels& kernels, std::uint64_t data) const {
    summary.driver_bytes = kernels.cost.driver;
    summary.compile_bytes = kernels.cost.kernels;
    if (vulkan_) summary.kernels = kernel_class_name(kernels.cost.kernel);
    summary.process_peak_bytes = data + kernels.cost.total();
    return summary;
  }

  // What a result returned whole may take: the memory limit, else the machine's memory.
  static std::uint64_t host_memory(const RefineOptions& options) {
    if (options.memory_limit) return *options.memory_limit;
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * page : ~std::uint64_t{0};
  }

  // The bytes of a whole last level in doubles, as refine() returns it.
  static std::uint64_t result_bytes(const MaskScheme& scheme, const CurveBatch& curves,
                                    const RefineOptions& options) {
    double points = 0;
    for (std::size_t c = 0; c < curves.curve_count(); ++c)
      points += static_cast<double>(refined_size(curves.curve_size(c), curves.closed[c] != 0,
                                                 scheme.support(), options.levels));
    const double bytes = points * curves.dim * sizeof(double);
    return saturating_u64(bytes, ~std::uint64_t{0} >> 2);
  }
  static std::uint64_t result_bytes(const IfsScheme& scheme, const PieceBatch& pieces,
                                    const RefineOptions& options) {
    double bytes = static_cast<double>(pieces.coords.size()) * sizeof(double);
    for (int l = 0; l < options.levels; ++l) bytes *= scheme.map_count();
    return saturating_u64(bytes, ~std::uint64_t{0} >> 2);
  }

  // An IFS job's plan on this backend: on Vulkan, pairs of levels fused where the two-level
  // scheme fits the unrolled kernel (not when every level is returned: each must exist).
  IfsPlan plan_pieces(const IfsScheme& scheme, const PieceBatch& batch, int levels,
                      Precision precision, const PlanLimits& limits, const RefineOptions& options,
                      bool fuse, bool unroll = true) const {
    std::optional<IfsScheme> two;
    if (fuse && !options.all_levels && levels >= 2) two = fusable_two_levels(scheme);
    return plan_ifs(scheme, batch, levels, precision, limits, options.indexed,
                    two ? &*two : nullptr, unroll);
  }

  // Whether a mask job fuses levels, in groups of mask_fusion_levels (never when every level is
  // returned: each must exist). Where pairs fit the unrolled kernel, it does for the jobs that get
  // that kernel (see unroll_mask_kernel) and are run many times (`repeated`: Refiner::prepare)
  // or large, since on lavapipe the fused pipeline is one more compile in every process; GPUs
  // compile fast and keep compiled pipelines in their cache. SUBDIV_FUSE_MASKS=1 or 0 forces it
  // on (for any kernel) or off.
  bool fuse_levels(const MaskScheme& scheme, const CurveBatch& curves, const RefineOptions& options,
                   bool repeated) const {
    if (!vulkan_ || options.all_levels || options.levels < 2 ||
        mask_fusion_levels(scheme, curves.dim) < 2)
      return false;
    const char* env = std::getenv("SUBDIV_FUSE_MASKS");
    if (env && std::string(env) == "1") return true;
    const std::uint64_t outputs = outputs_over_levels(scheme, curves, options.levels);
    if (!unroll_mask_kernel(scheme.support(), outputs)) return false;
    return repeated || vulkan_->device().type != "cpu" || outputs >= kFuseMasksFrom;
  }

  // Whether an IFS job fuses pairs of levels. The fused kernel computes m^2 children per
  // parent: on lavapipe, which compiles every process's pipelines anew, it takes 0.4 to 2.5 s
  // to compile, so there it pays only for jobs run many times (`repeated`: Refiner::prepare)
  // or of at least 2^27 output points; GPUs compile fast and keep compiled pipelines in their
  // cache. SUBDIV_FUSE_IFS=1 or 0 forces it on or off (the tests run both).
  bool fuse_levels(const IfsScheme& scheme, const PieceBatch& pieces, const RefineOptions& options,
                   bool repeated) const {
    const char* env = std::getenv("SUBDIV_FUSE_IFS");
    const std::string forced = env ? env : "";
    if (forced == "0") return false;
    if (forced == "1") return true;
    if (!vulkan_) return false;
    double points = static_cast<double>(pieces.piece_count()) * scheme.tuple_size;
    for (int l = 0; l < options.levels; ++l) points *= scheme.map_count();
    return repeated || vulkan_->device().type != "cpu" || points >= 134217728.0;
  }

  PlanLimits chunk_limits(const RefineOptions& options, std::uint64_t may_hold) const {
    PlanLimits limits = this->limits(options);
    limits.memory = std::min(limits.memory, may_hold);
    return limits;
  }

  // The backend a streamed mask job's chunks run on. Every chunk gets the kernel and the fused
  // groups the whole job would (plan.unrolled, fuse_levels), so that it computes the same numbers.
  // The backends of the same job with other levels (for the most levels that fit).
  // Its kernels too are the ones that job would choose within the limit (`held`: as stream()).
  BackendAt<CurveBatch> curve_backends(const MaskScheme& scheme, const CurveBatch& curves,
                                       const RefineOptions& options, std::uint64_t held) {
    return [this, &scheme, &curves, options, held](int levels) {
      RefineOptions at = options;
      at.levels = levels;
      return curve_backend(scheme, curves, at, mask_kernels(scheme, curves, at, held, true));
    };
  }
  BackendAt<PieceBatch> piece_backends(const IfsScheme& scheme, const PieceBatch& pieces,
                                       const RefineOptions& options, std::uint64_t held) {
    return [this, &scheme, &pieces, options, held](int levels) {
      RefineOptions at = options;
      at.levels = levels;
      return piece_backend(scheme, at, piece_kernels(scheme, pieces, at, held, true));
    };
  }

  StreamBackend<CurveBatch> curve_backend(const MaskScheme& scheme, const CurveBatch& curves,
                                          const RefineOptions& options, const Kernels& kernels) {
    StreamBackend<CurveBatch> backend;
    const Precision precision = vulkan_ ? options.precision : Precision::F64;
    const bool fuse = kernels.fuse;
    backend.group = fuse ? mask_fusion_levels(scheme, curves.dim) : 1;
    backend.measure = [this, &scheme, options, precision, fuse](const CurveBatch& batch, int levels,
                                                                std::uint64_t may_hold) {
      return plan_mask(scheme, batch, levels, precision, chunk_limits(options, may_hold), fuse)
          .device_bytes;
    };
    if (!vulkan_) {
      backend.refine = [&scheme](const CurveBatch& batch, int levels, CurveBatch& out) {
        out = std::move(reference::refine_curves(scheme, batch, levels).back());
      };
      return backend;
    }
    const bool unroll = kernels.unroll;
    backend.refine = [this, &scheme, options, unroll, fuse](const CurveBatch& batch, int levels,
                                                            CurveBatch& out) {
      auto plan = std::make_shared<MaskPlan>(plan_mask(scheme, batch, levels, options.precision,
                                                       device_limits(*vulkan_, options), fuse));
      plan->unrolled = unroll;
      std::unique_ptr<vk::DeviceJob> job = vulkan_->prepare(plan, batch, false);
      job->run();
      job->last_curves(out);
    };
    return backend;
  }

  // `kernels`: the whole job's choice (piece_kernels), which every chunk takes, so that chunks
  // pair the same levels and compute the same numbers.
  StreamBackend<PieceBatch> piece_backend(const IfsScheme& scheme, const RefineOptions& options,
                                          const Kernels& kernels) {
    StreamBackend<PieceBatch> backend;
    const Precision precision = vulkan_ ? options.precision : Precision::F64;
    const bool fuse = kernels.fuse, unroll = kernels.unroll;
    backend.measure = [this, &scheme, options, precision, fuse, unroll](
                          const PieceBatch& batch, int levels, std::uint64_t may_hold) {
      return plan_pieces(scheme, batch, levels, precision, chunk_limits(options, may_hold), options,
                         fuse, unroll)
          .device_bytes;
    };
    if (!vulkan_) {
      backend.refine = [&scheme](const PieceBatch& batch, int levels, PieceBatch& out) {
        out = std::move(reference::refine_pieces(scheme, batch, levels).back());
      };
      return backend;
    }
    backend.refine = [this, &scheme, options, fuse, unroll](const PieceBatch& batch, int levels,
                                                            PieceBatch& out) {
      const IfsPlan plan = plan_pieces(scheme, batch, levels, options.precision,
                                       device_limits(*vulkan_, options), options, fuse, unroll);
      std::unique_ptr<vk::DeviceJob> job = vulkan_->prepare(plan, scheme, batch, false);
      job->run();
      job->last_pieces(out);
    };
    return backend;
  }

  PlanLimits limits(const RefineOptions& options) const {
    return vulkan_ ? device_limits(*vulkan_, options) : host_limits(options);
  }

  JobSummary summary_base(std::uint64_t device_bytes) const {
    JobSummary summary;
    summary.device_bytes = device_bytes;
    summary.device = vulkan_ ? vulkan_->device().name : "CPU reference";
    return summary;
  }

  // The CPU reference holds every level as doubles and dispatches nothing.
  JobSummary for_backend(JobSummary summary, std::uint64_t dim) const {
    if (vulkan_) return summary;
    summary.device_bytes = 0;
    for (JobSummary::Level& level : summary.levels) {
      level.bytes = level.points * dim * sizeof(double);
      level.dispatches = 0;
      summary.device_bytes += level.bytes;
    }
    return summary;
  }

  void need_vulkan() const {
    if (!vulkan_) throw InputError("prepare: jobs are prepared on the Vulkan backend only");
  }

  void check_precision(Precision precision) const {
    if (precision == Precision::F64 && !vulkan_->device().float64)
      throw InputError("precision f64: device '" + vulkan_->device().name +
                       "' has no shaderFloat64; use --precision f32 or --backend cpu");
  }

  RefinerOptions options_;
  std::optional<vk::VulkanBackend> vulkan_;
  std::uint64_t driver_bytes_ = 0;  // what making the device added to the resident memory
  RunTiming last_timing_;
};

Refiner::Refiner(const RefinerOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Refiner::~Refiner() = default;
Refiner::Refiner(Refiner&&) noexcept = default;
Refiner& Refiner::operator=(Refiner&&) noexcept = default;

CurveResult Refiner::refine(const MaskScheme& scheme, const CurveBatch& curves,
                            const RefineOptions& options) {
  return impl_->refine(scheme, curves, options);
}

PieceResult Refiner::refine(const IfsScheme& scheme, const PieceBatch& pieces,
                            const RefineOptions& options) {
  return impl_->refine(scheme, pieces, options);
}

IndexedPieces Refiner::refine_indexed(const IfsScheme& scheme, const PieceBatch& pieces,
                                      const RefineOptions& options) {
  IndexedPieces mesh = impl_->refine_indexed(distinct_rows(scheme), pieces, options);
  // Its points, one row per point, checked as a level of pieces of one point.
  PieceBatch points;
  points.dim = mesh.dim;
  points.tuple_size = 1;
  points.coords = std::move(mesh.coords);
  const std::uint64_t per_root =
      pieces.piece_count() == 0 ? 1 : points.piece_count() / pieces.piece_count();
  check_result_range(points, options.levels, per_root, options.precision,
                     first_overflow_level(scheme, pieces, options.levels, options.precision));
  mesh.coords = std::move(points.coords);
  return mesh;
}

StreamReport Refiner::stream(const MaskScheme& scheme, const CurveBatch& curves,
                             const RefineOptions& options, ResultSink& sink) {
  return impl_->stream(scheme, curves, options, sink);
}

StreamReport Refiner::stream(const IfsScheme& scheme, const PieceBatch& pieces,
                             const RefineOptions& options, ResultSink& sink) {
  return impl_->stream(scheme, pieces, options, sink);
}

PreparedJob Refiner::prepare(const MaskScheme& scheme, const CurveBatch& curves,
                             const RefineOptions& options) {
  return impl_->prepare(scheme, curves, options);
}

PreparedJob Refiner::prepare(const IfsScheme& scheme, const PieceBatch& pieces,
                             const RefineOptions& options) {
  return impl_->prepare(options.indexed ? distinct_rows(scheme) : scheme, pieces, options);
}

std::vector<DeviceCeiling> Refiner::measure_ceilings(std::uint64_t bytes, int runs) {
  vk::VulkanBackend* backend = impl_->vulkan();
  if (!backend) throw InputError("ceilings are measured on the Vulkan backend only");
  return vk::measure_ceilings(*backend, bytes, runs);
}

PreparedJob Refiner::prepare_ceiling(const std::string& name, std::uint64_t bytes) {
  vk::VulkanBackend* backend = impl_->vulkan();
  if (!backend) throw InputError("ceilings are measured on the Vulkan backend only");
  auto impl = std::make_unique<PreparedJob::Impl>();
  impl->job = backend->prepare_ceiling(name, bytes);
  impl->device_bytes = impl->job->device_bytes();  // no plan to take it from
  return PreparedJob(std::move(impl));
}

JobSummary Refiner::summarize(const MaskScheme& scheme, const CurveBatch& curves,
                              const RefineOptions& options) {
  return impl_->summarize(scheme, curves, options);
}

JobSummary Refiner::summarize(const IfsScheme& scheme, const PieceBatch& pieces,
                              const RefineOptions& options) {
  return impl_->summarize(options.indexed ? distinct_rows(scheme) : scheme, pieces, options);
}

RunTiming Refiner::last_timing() const { return impl_->last_timing(); }
Backend Refiner::backend() const { return impl_->backend(); }
const DeviceInfo* Refiner::device() const { return impl_->device(); }
ValidationReport Refiner::validation_report() const { return impl_->validation_report(); }

CurveResult refine(const MaskScheme& scheme, const CurveBatch& curves, const RefineOptions& options,
                   const RefinerOptions& refiner) {
  return Refiner(refiner).refine(scheme, curves, options);
}

PieceResult refine(const IfsScheme& scheme, const PieceBatch& pieces, const RefineOptions& options,
                   const RefinerOptions& refiner) {
  return Refiner(refiner).refine(scheme, pieces, options);
}

const char* version() { return SUBDIV_VERSION; }

}  // namespace subdiv
