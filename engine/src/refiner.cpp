// The Refiner: checks a job, plans it, and runs it on the CPU reference or the Vulkan backend.
#include <cmath>
#include <cstdlib>
#include <optional>

#include "plan.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/refine.hpp"
#include "vulkan/backend.hpp"
#include "vulkan/ceilings.hpp"

namespace subdiv {

namespace {

constexpr int kMaxLevels = 64;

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
    if (options_.backend == Backend::Vulkan) vulkan_.emplace(options_);
  }

  CurveResult refine(const MaskScheme& scheme, const CurveBatch& curves,
                     const RefineOptions& options) {
    if (!vulkan_) {
      check(scheme, curves, options);
      // Plans for the CPU too (scalar size 8), for the same errors before any work is done.
      plan_mask(scheme, curves, options.levels, Precision::F64, host_limits(options));
      CurveResult result;
      result.levels = reference::refine_curves(scheme, curves, options.levels, options.all_levels);
      return result;
    }
    PreparedJob job = prepare(scheme, curves, options);
    last_timing_ = job.run();
    return job.curves();
  }

  PreparedJob prepare(const MaskScheme& scheme, const CurveBatch& curves,
                      const RefineOptions& options) {
    check(scheme, curves, options);
    need_vulkan();
    check_precision(options.precision);
    auto plan = std::make_shared<const MaskPlan>(plan_mask(
        scheme, curves, options.levels, options.precision, device_limits(*vulkan_, options)));
    auto impl = std::make_unique<PreparedJob::Impl>();
    impl->device_bytes = plan->device_bytes;
    impl->job = vulkan_->prepare(std::move(plan), scheme, curves, options.all_levels);
    return PreparedJob(std::move(impl));
  }

  void check(const MaskScheme& scheme, const CurveBatch& curves, const RefineOptions& options) {
    check_options(options);
    check_batch(curves);
    if (scheme.coefficients.empty()) throw InputError("scheme: the mask is empty");
    check_finite(scheme.coefficients, "scheme.mask");
    if (!options.allow_non_affine && !scheme.is_affine())
      throw InputError("scheme: " + scheme.name +
                       " is not affine (its even and its odd coefficients must each sum to 1); "
                       "use --allow-non-affine to refine anyway");
  }

  PieceResult refine(const IfsScheme& scheme, const PieceBatch& pieces,
                     const RefineOptions& options) {
    if (!vulkan_) {
      check(scheme, pieces, options);
      plan_ifs(scheme, pieces, options.levels, Precision::F64, host_limits(options));
      PieceResult result;
      result.levels = reference::refine_pieces(scheme, pieces, options.levels, options.all_levels);
      return result;
    }
    PreparedJob job = prepare(scheme, pieces, options);
    last_timing_ = job.run();
    return job.pieces();
  }

  PreparedJob prepare(const IfsScheme& scheme, const PieceBatch& pieces,
                      const RefineOptions& options) {
    check(scheme, pieces, options);
    need_vulkan();
    check_precision(options.precision);
    const IfsPlan plan = plan_ifs(scheme, pieces, options.levels, options.precision,
                                  device_limits(*vulkan_, options));
    auto impl = std::make_unique<PreparedJob::Impl>();
    impl->job = vulkan_->prepare(plan, scheme, pieces, options.all_levels);
    impl->device_bytes = plan.device_bytes;
    return PreparedJob(std::move(impl));
  }

  void check(const IfsScheme& scheme, const PieceBatch& pieces, const RefineOptions& options) {
    check_options(options);
    scheme.validate();
    check_batch(scheme, pieces);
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
    const MaskPlan plan = plan_mask(scheme, curves, options.levels, precision, limits(options));
    JobSummary summary = summary_base(plan.device_bytes);
    for (const MaskLevelPlan& lp : plan.levels)
      summary.levels.push_back(
          {lp.points, 0, lp.device_points * plan.dim * plan.scalar_bytes, lp.chunks.size()});
    return for_backend(summary, static_cast<std::uint64_t>(curves.dim));
  }

  JobSummary summarize(const IfsScheme& scheme, const PieceBatch& pieces,
                       const RefineOptions& options) {
    check(scheme, pieces, options);
    if (vulkan_) check_precision(options.precision);
    const Precision precision = vulkan_ ? options.precision : Precision::F64;
    const IfsPlan plan = plan_ifs(scheme, pieces, options.levels, precision, limits(options));
    JobSummary summary = summary_base(plan.device_bytes);
    const auto r = static_cast<std::uint64_t>(plan.tuple_size);
    for (const IfsLevelPlan& lp : plan.levels)
      summary.levels.push_back({lp.pieces * r, lp.pieces,
                                lp.device_pieces * r * plan.dim * plan.scalar_bytes,
                                lp.chunks.size()});
    return for_backend(summary, static_cast<std::uint64_t>(pieces.dim));
  }

  Backend backend() const { return options_.backend; }
  RunTiming last_timing() const { return last_timing_; }
  vk::VulkanBackend* vulkan() { return vulkan_ ? &*vulkan_ : nullptr; }
  const DeviceInfo* device() const { return vulkan_ ? &vulkan_->device() : nullptr; }
  ValidationReport validation_report() const {
    return vulkan_ ? vulkan_->validation_report() : ValidationReport{};
  }

 private:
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

PreparedJob Refiner::prepare(const MaskScheme& scheme, const CurveBatch& curves,
                             const RefineOptions& options) {
  return impl_->prepare(scheme, curves, options);
}

PreparedJob Refiner::prepare(const IfsScheme& scheme, const PieceBatch& pieces,
                             const RefineOptions& options) {
  return impl_->prepare(scheme, pieces, options);
}

std::vector<DeviceCeiling> Refiner::measure_ceilings(std::uint64_t bytes, int runs) {
  vk::VulkanBackend* backend = impl_->vulkan();
  if (!backend) throw InputError("ceilings are measured on the Vulkan backend only");
  return vk::measure_ceilings(*backend, bytes, runs);
}

JobSummary Refiner::summarize(const MaskScheme& scheme, const CurveBatch& curves,
                              const RefineOptions& options) {
  return impl_->summarize(scheme, curves, options);
}

JobSummary Refiner::summarize(const IfsScheme& scheme, const PieceBatch& pieces,
                              const RefineOptions& options) {
  return impl_->summarize(scheme, pieces, options);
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
