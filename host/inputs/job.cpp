#include "inputs/job.hpp"

#include <cmath>
#include <cstdio>

#include "inputs/sizes.hpp"
#include "subdiv/error.hpp"
#include "subdiv/size_cast.hpp"

namespace subdiv::host {

double Job::max_abs_input() const {
  const std::vector<double>& coords = family == Family::Curves ? curves.coords : pieces.coords;
  double worst = 0;
  for (double x : coords) worst = std::max(worst, std::abs(x));
  return worst;
}

double points_at_level(const Job& job, int level) {
  if (job.family == Family::Pieces) {
    return static_cast<double>(job.pieces.piece_count()) * job.pieces.tuple_size *
           std::pow(static_cast<double>(job.ifs.map_count()), level);
  }
  const double k = job.mask.support();
  double total = 0;
  for (std::size_t c = 0; c < job.curves.curve_count(); ++c) {
    double n = static_cast<double>(job.curves.curve_size(c));
    const bool closed = job.curves.closed[c] != 0;
    for (int l = 0; l < level && n > 0; ++l) n = closed ? 2 * n : std::max(0.0, 2 * n - k + 2);
    total += n;
  }
  return total;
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

}  // namespace

JobResult run_job(Refiner& refiner, const Job& job, const RefineOptions& options) {
  return with_label(job, [&] {
    JobResult result;
    if (job.family == Family::Curves)
      result.curves = refiner.refine(job.mask, job.curves, options).levels;
    else
      result.pieces = refiner.refine(job.ifs, job.pieces, options).levels;
    return result;
  });
}

IndexedPieces indexed_job(Refiner& refiner, const Job& job, const RefineOptions& options) {
  return with_label(job, [&] { return refiner.refine_indexed(job.ifs, job.pieces, options); });
}

JobSummary summarize_job(Refiner& refiner, const Job& job, const RefineOptions& options) {
  return with_label(job, [&] {
    return job.family == Family::Curves ? refiner.summarize(job.mask, job.curves, options)
                                        : refiner.summarize(job.ifs, job.pieces, options);
  });
}

StreamReport stream_job(Refiner& refiner, const Job& job, const RefineOptions& options,
                        ResultSink& sink) {
  return with_label(job, [&] {
    return job.family == Family::Curves ? refiner.stream(job.mask, job.curves, options, sink)
                                        : refiner.stream(job.ifs, job.pieces, options, sink);
  });
}

}  // namespace subdiv::host
