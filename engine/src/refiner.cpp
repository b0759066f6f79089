// The Refiner: chooses a backend (the CPU reference or Vulkan) and hands each job to its
// family's jobs (family_jobs.hpp), which plan, stream and check it the same way for every family.
#include <optional>

#include "cpu_backend.hpp"
#include "family/curves.hpp"
#include "family/pieces.hpp"
#include "family_jobs.hpp"
#include "result_range.hpp"
#include "settings.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/tune.hpp"
#include "vulkan/backend.hpp"
#include "vulkan/ceilings.hpp"

namespace subdiv {

namespace {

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

// The settings' validation turns validation on for every Refiner of the process, so that whole
// programs (the CLI in its tests) run validated.
RefinerOptions with_settings(RefinerOptions options, const Settings& settings) {
  options.validation = options.validation || settings.validation;
  options.sync_validation = options.sync_validation || settings.sync_validation;
  return options;
}

}  // namespace

class PreparedJob::Impl {
 public:
  std::unique_ptr<PreparedRun> job;
  std::uint64_t device_bytes = 0;
};

PreparedJob::PreparedJob(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PreparedJob::PreparedJob(PreparedJob&&) noexcept = default;
PreparedJob& PreparedJob::operator=(PreparedJob&&) noexcept = default;
PreparedJob::~PreparedJob() = default;

RunTiming PreparedJob::run() { return impl_->job->run(); }
CurveResult PreparedJob::curves() const {
  CurveResult result;
  impl_->job->read(result);
  return result;
}
PieceResult PreparedJob::pieces() const {
  PieceResult result;
  impl_->job->read(result);
  return result;
}
IndexedPieces PreparedJob::indexed() const { return impl_->job->indexed(); }
std::uint64_t PreparedJob::device_bytes() const { return impl_->device_bytes; }

class Refiner::Impl {
 public:
  explicit Impl(const RefinerOptions& options)
      : settings_(Settings::from_environment()),
        options_(with_settings(options, settings_)),
        backend_(make_backend(options_, settings_)),
        vulkan_(dynamic_cast<vk::VulkanBackend*>(backend_.get())) {}

  FamilyJobs<Curves>& jobs(const MaskScheme&) { return curves_; }
  FamilyJobs<Pieces>& jobs(const IfsScheme&) { return pieces_; }

  template <typename Scheme, typename Batch>
  auto refine(const Scheme& scheme, const Batch& batch, const RefineOptions& options) {
    return jobs(scheme).refine(scheme, batch, options, last_timing_);
  }

  template <typename Scheme, typename Batch>
  PreparedJob prepare(const Scheme& scheme, const Batch& batch, const RefineOptions& options) {
    jobs(scheme).check(scheme, batch, options);
    if (!vulkan_) throw InputError("prepare: jobs are prepared on the Vulkan backend only");
    auto prepared = jobs(scheme).prepare(scheme, batch, options, true);
    auto impl = std::make_unique<PreparedJob::Impl>();
    impl->job = std::move(prepared.run);
    impl->device_bytes = prepared.device_bytes;
    return PreparedJob(std::move(impl));
  }

  IndexedPieces refine_indexed(const IfsScheme& scheme, const PieceBatch& pieces,
                               RefineOptions options) {
    options.indexed = true;
    if (vulkan_) {
      auto prepared = pieces_.prepare(scheme, pieces, options, false);
      last_timing_ = prepared.run->run();
      return prepared.run->indexed();
    }
    pieces_.check(scheme, pieces, options);
    // The same mesh as on Vulkan: its last level made by the two-level scheme when the plan
    // fuses it there (rows of the level two up), computed by the reference.
    const KernelPolicy& policy = backend_->policy();
    const std::optional<IfsScheme> two =
        options.levels >= 2 && Pieces::fuse(scheme, pieces, options, policy, false, false)
            ? fusable_two_levels(scheme, policy)
            : std::nullopt;
    PlanLimits limits = backend_->limits();
    if (options.memory_limit) limits.memory = std::min(limits.memory, *options.memory_limit);
    const IfsPlan plan = plan_ifs(scheme, pieces, options.levels, Precision::F64, limits, true,
                                  two ? &*two : nullptr);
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

  Backend backend() const { return options_.backend; }
  std::string kernel_policy() const { return vulkan_ ? vulkan_->describe_policy() : ""; }
  RunTiming last_timing() const { return last_timing_; }
  vk::VulkanBackend* vulkan() { return vulkan_; }
  const DeviceInfo* device() const { return backend_->device(); }
  ValidationReport validation_report() const {
    return vulkan_ ? vulkan_->validation_report() : ValidationReport{};
  }

 private:
  static std::unique_ptr<RefineBackend> make_backend(const RefinerOptions& options,
                                                     const Settings& settings) {
    if (options.backend != Backend::Vulkan) return std::make_unique<CpuBackend>(settings);
    auto vulkan = std::make_unique<vk::VulkanBackend>(options, settings);
    // SUBDIV_TUNE=1: wisdom measured on first use, where none is kept for this device yet.
    if (settings.tune == true && !vulkan->has_wisdom() && !vulkan->cache_dir().empty()) {
      vulkan.reset();
      tune(options);
      vulkan = std::make_unique<vk::VulkanBackend>(options, settings);
    }
    return vulkan;
  }

  Settings settings_;  // read once, when the Refiner is made
  RefinerOptions options_;
  std::unique_ptr<RefineBackend> backend_;
  vk::VulkanBackend* vulkan_ = nullptr;  // backend_, when it is Vulkan (for the ceilings)
  FamilyJobs<Curves> curves_{*backend_};
  FamilyJobs<Pieces> pieces_{*backend_};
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
  if (options.indexed)
    throw InputError("indexed: an indexed mesh comes from Refiner::refine_indexed");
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
  return impl_->jobs(scheme).stream(scheme, curves, options, sink);
}

StreamReport Refiner::stream(const IfsScheme& scheme, const PieceBatch& pieces,
                             const RefineOptions& options, ResultSink& sink) {
  return impl_->jobs(scheme).stream(scheme, pieces, options, sink);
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
  impl->job = vk::prepare_ceiling(*backend, name, bytes);
  impl->device_bytes = impl->job->device_bytes();  // no plan to take it from
  return PreparedJob(std::move(impl));
}

JobSummary Refiner::summarize(const MaskScheme& scheme, const CurveBatch& curves,
                              const RefineOptions& options) {
  return impl_->jobs(scheme).summarize(scheme, curves, options);
}

JobSummary Refiner::summarize(const IfsScheme& scheme, const PieceBatch& pieces,
                              const RefineOptions& options) {
  const IfsScheme used = options.indexed ? distinct_rows(scheme) : scheme;
  return impl_->jobs(used).summarize(used, pieces, options);
}

RunTiming Refiner::last_timing() const { return impl_->last_timing(); }
Backend Refiner::backend() const { return impl_->backend(); }
std::string Refiner::kernel_policy() const { return impl_->kernel_policy(); }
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
