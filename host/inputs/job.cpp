#include "inputs/job.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "inputs/sizes.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv::host {

namespace {

double points_at(const CurveJob& job, int level) {
  const double k = job.scheme.support();
  double total = 0;
  for (std::size_t c = 0; c < job.batch.curve_count(); ++c) {
    double n = static_cast<double>(job.batch.curve_size(c));
    const bool closed = job.batch.closed[c] != 0;
    for (int l = 0; l < level && n > 0; ++l) n = closed ? 2 * n : std::max(0.0, 2 * n - k + 2);
    total += n;
  }
  return total;
}

double points_at(const PieceJob& job, int level) {
  return static_cast<double>(job.batch.piece_count()) * job.batch.tuple_size *
         std::pow(static_cast<double>(job.scheme.map_count()), level);
}

}  // namespace

double Job::max_abs_input() const {
  const std::vector<double>& coords =
      visit([](const auto& f) -> const std::vector<double>& { return f.batch.coords; });
  double worst = 0;
  for (double x : coords) worst = std::max(worst, std::abs(x));
  return worst;
}

double points_at_level(const Job& job, int level) {
  return job.visit([&](const auto& f) { return points_at(f, level); });
}

SizeEstimate estimate_size(const Job& job, Precision precision, Backend backend, bool all_levels) {
  const double dim = job.dim();
  // The host receives doubles; the device computes in its precision, two levels at a time.
  const double device_scalar =
      backend == Backend::Cpu ? 8.0 : (precision == Precision::F64 ? 8.0 : 4.0);
  SizeEstimate estimate;
  estimate.output_points = points_at_level(job, job.levels);
  double returned = 0;
  for (int l = all_levels ? 0 : job.levels; l <= job.levels; ++l)
    returned += points_at_level(job, l);
  const double previous = job.levels > 0 ? points_at_level(job, job.levels - 1) : 0;
  const double working = (estimate.output_points + previous) * dim * device_scalar;
  estimate.bytes = returned * dim * 8.0 + working;
  return estimate;
}

void check_size(const Job& job, Precision precision, Backend backend, bool all_levels,
                std::uint64_t limit, const std::string& limit_source) {
  const SizeEstimate estimate = estimate_size(job, precision, backend, all_levels);
  if (estimate.bytes <= static_cast<double>(limit)) return;
  char points[64];
  std::snprintf(points, sizeof points, "%.0f", estimate.output_points);
  throw CapacityError(job.label + ": levels: the job needs about " + format_bytes(estimate.bytes) +
                          " (level " + std::to_string(job.levels) + " has " + points +
                          " points of " + std::to_string(job.dim()) +
                          " coordinates), over the memory limit of " +
                          format_bytes(static_cast<double>(limit)) + " (" + limit_source +
                          "); lower the levels or raise --memory-limit",
                      saturating_u64(estimate.bytes));
}

namespace {

// Runs `body`, putting the spec's name in front of the engine's input and capacity errors.
template <typename Body>
auto with_label(const Job& job, Body body) {
  try {
    return body();
  } catch (const CapacityError& e) {
    throw CapacityError(job.label + ": " + e.what(), e.needed_bytes());
  } catch (const InputError& e) {
    throw InputError(job.label + ": " + e.what());
  }
}

IndexedPieces refine_indexed(Refiner& refiner, const PieceJob& job, const RefineOptions& options) {
  return refiner.refine_indexed(job.scheme, job.batch, options);
}

IndexedPieces refine_indexed(Refiner&, const CurveJob&, const RefineOptions&) {
  throw std::logic_error("indexed_job: an indexed mesh is for pieces, not curves");
}

}  // namespace

JobResult run_job(Refiner& refiner, const Job& job, const RefineOptions& options) {
  return with_label(job, [&] {
    return job.visit([&](const auto& f) {
      return JobResult{refiner.refine(f.scheme, f.batch, options).levels};
    });
  });
}

IndexedPieces indexed_job(Refiner& refiner, const Job& job, const RefineOptions& options) {
  return with_label(job, [&] {
    return job.visit([&](const auto& f) { return refine_indexed(refiner, f, options); });
  });
}

JobSummary summarize_job(Refiner& refiner, const Job& job, const RefineOptions& options) {
  return with_label(job, [&] {
    return job.visit([&](const auto& f) { return refiner.summarize(f.scheme, f.batch, options); });
  });
}

StreamReport stream_job(Refiner& refiner, const Job& job, const RefineOptions& options,
                        ResultSink& sink) {
  return with_label(job, [&] {
    return job.visit(
        [&](const auto& f) { return refiner.stream(f.scheme, f.batch, options, sink); });
  });
}

}  // namespace subdiv::host
