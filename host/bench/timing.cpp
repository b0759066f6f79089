#include "bench/timing.hpp"

#include <algorithm>
#include <new>

#include "bench/cli_case.hpp"
#include "cli/library_words.hpp"
#include "inputs/json_field.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"

namespace subdiv::host {

namespace {

constexpr int kLatencyRuns = 200;

// `bar`: the runs of the best copy shader that took turns with the case's (none when the family
// had no job to time).
void fill_rates(CaseResult& r, const Ceilings& ceilings, const CaseResult* bar) {
  const double ms = r.gpu_ms > 0 ? r.gpu_ms : r.wall.median;
  if (ms <= 0) return;
  r.mpts = static_cast<double>(r.points) / (ms * 1e3);
  r.gbps = r.bytes_moved / (ms * 1e6);
  const bool by_gpu = r.gpu_ms > 0 && ceilings.best_by_gpu;
  const double gbps_for_copy = by_gpu ? *r.gbps : r.bytes_moved / (r.wall.median * 1e6);
  auto ratio = [&](const BestShader& best) -> std::optional<double> {
    const double copy = by_gpu ? best.gbps : best.wall_gbps;
    if (copy > 0) return gbps_for_copy / copy;
    return std::nullopt;
  };
  r.ratio_sweep = ratio(ceilings.best);
  r.ratio_copy = r.ratio_sweep;
  if (bar && bar->timed()) {
    const double bar_ms = by_gpu ? bar->gpu_ms : bar->wall.median;
    if (bar_ms > 0) {
      r.bar_gbps = static_cast<double>(ceilings.best.bytes_moved) / (bar_ms * 1e6);
      r.ratio_copy = gbps_for_copy / *r.bar_gbps;
    }
  }
  r.ratio_vec4 = ratio(ceilings.best_vec4);
  r.ratio_expand = ratio(ceilings.best_expand);
  if (ceilings.host.memcpy_all_cores_gbps > 0)
    r.ratio_memcpy = *r.gbps / ceilings.host.memcpy_all_cores_gbps;
}

// A verified job waiting to be timed, with the result its timings go to.
struct TimedJob {
  CaseResult* result;
  PreparedJob job;
};

// Times the jobs together: a warm-up run of each, then `runs` rounds of one run of each, so
// that a drift of the machine's speed during the rounds affects every job alike (the bar too,
// when it is one of them).
void time_jobs(std::vector<TimedJob>& jobs, int runs) {
  for (TimedJob& t : jobs) t.job.run();  // warm-up
  std::vector<std::vector<double>> wall(jobs.size()), gpu(jobs.size());
  for (int i = 0; i < runs; ++i)
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      const RunTiming t = jobs[k].job.run();
      wall[k].push_back(t.wall_ms);
      gpu[k].push_back(t.gpu_ms);
    }
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    CaseResult& r = *jobs[k].result;
    r.runs = runs;
    r.wall = spread_of(wall[k]);
    r.gpu_ms = spread_of(gpu[k]).median;
  }
}

// Prepares the case's job (last level only), runs it once and checks the result with `verify`;
// the job, to be timed, only if it is right (a wrong result is never timed).
template <typename Scheme, typename Batch, typename Verify>
std::optional<PreparedJob> verified_job(Refiner& refiner, const BenchCase& c, const Scheme& scheme,
                                        const Batch& input, CaseResult& r, Verify verify) {
  RefineOptions options;
  options.levels = c.levels;
  options.precision = c.precision;
  options.all_levels = false;
  options.indexed = c.form == "indexed";
  PreparedJob job = refiner.prepare(scheme, input, options);
  r.device_bytes = job.device_bytes();
  r.kernel = refiner.summarize(scheme, input, options).kernel;
  job.run();
  r.verification = verify(job);
  if (!r.verification.ok) {
    r.status = "failed";
    r.reason = r.verification.failure;
    return std::nullopt;
  }
  return job;
}

// A mask or IFS case's sizes into `r`, and its job, verified, to be timed (none if it is wrong).
std::optional<PreparedJob> prepare_mask_case(Refiner& refiner, const BenchCase& c, bool quick,
                                             VerifyMode mode, CaseResult& r) {
  const MaskScheme scheme = mask_of(c);
  const CurveBatch input = curves_of(c, quick);
  const std::size_t scalar = c.precision == Precision::F64 ? 8 : 4;
  r.items = input.curve_count();
  r.points = mask_points(input, scheme.support(), c.levels);
  r.bytes_moved = mask_bytes(input, scheme.support(), c.levels, scalar);
  return verified_job(refiner, c, scheme, input, r, [&](const PreparedJob& job) {
    return verify(scheme, input, job.curves().last(), c.levels, c.precision, mode);
  });
}

std::optional<PreparedJob> prepare_ifs_case(Refiner& refiner, const BenchCase& c, bool quick,
                                            VerifyMode mode, CaseResult& r) {
  const IfsScheme scheme = ifs_of(c);
  const PieceBatch input = pieces_of(c, quick);
  const std::size_t scalar = c.precision == Precision::F64 ? 8 : 4;
  const auto m = static_cast<std::uint64_t>(scheme.map_count());
  const auto per_piece = static_cast<double>(scheme.tuple_size) * c.dim;
  const bool indexed = c.form == "indexed";
  r.items = input.piece_count();
  std::uint64_t pieces = input.piece_count();
  for (int l = 1; l <= c.levels; ++l) {
    // Read the parents, write their children (an indexed mesh's last level: p points each).
    const double written = indexed && l == c.levels
                               ? static_cast<double>(scheme.row_count()) * c.dim
                               : static_cast<double>(m) * per_piece;
    r.bytes_moved +=
        static_cast<double>(pieces) * (per_piece + written) * static_cast<double>(scalar);
    pieces *= m;
  }
  r.pieces = pieces;
  r.points = pieces * static_cast<std::uint64_t>(scheme.tuple_size);
  return verified_job(refiner, c, scheme, input, r, [&](const PreparedJob& job) {
    // The mesh, its pieces spelt out through its indices, against the reference's pieces.
    return verify(scheme, input, indexed ? job.indexed().pieces() : job.pieces().last(), c.levels,
                  c.precision, mode);
  });
}

void run_latency_case(Refiner& refiner, const BenchCase& c, CaseResult& r) {
  const MaskScheme scheme = mask_of(c);
  const CurveBatch input = curves_of(c, false);
  r.items = 1;
  r.points = mask_points(input, scheme.support(), c.levels);
  r.bytes_moved = mask_bytes(input, scheme.support(), c.levels, 4);
  RefineOptions options;
  options.levels = c.levels;
  options.precision = c.precision;
  {
    const CurveResult result = refiner.refine(scheme, input, options);
    r.verification = verify(scheme, input, result.last(), c.levels, c.precision, VerifyMode::Full);
  }
  if (!r.verification.ok) {
    r.status = "failed";
    r.reason = r.verification.failure;
    return;
  }
  for (int i = 0; i < 20; ++i) refiner.refine(scheme, input, options);  // warm
  std::vector<double> wall, gpu, cpu;
  for (int i = 0; i < kLatencyRuns; ++i) {
    const BenchClock::time_point t0 = BenchClock::now();
    const CurveResult result = refiner.refine(scheme, input, options);
    wall.push_back(ms_since(t0));
    gpu.push_back(refiner.last_timing().gpu_ms);
  }
  for (int i = 0; i < 50; ++i) {
    const BenchClock::time_point t0 = BenchClock::now();
    const std::vector<CurveBatch> ref = reference::refine_curves(scheme, input, c.levels);
    cpu.push_back(ms_since(t0));
  }
  r.runs = kLatencyRuns;
  r.wall = spread_of(wall);
  r.gpu_ms = spread_of(gpu).median;
  r.verification.cpu_ms = spread_of(cpu).median;
}

// The failure a case ran into, as its result says it: skipped when the machine cannot hold or
// do it, an error when the device fails.
template <typename Body>
void guarded(CaseResult& r, Body body) {
  try {
    body();
  } catch (const CapacityError& e) {
    r.status = "skipped";
    r.reason = one_line(in_cli_words(e.what()));
    if (e.needed_bytes() > 0)
      r.reason += " (needs " + std::to_string(e.needed_bytes() / kMiB) + " MiB)";
  } catch (const std::bad_alloc&) {
    r.status = "skipped";
    r.reason = "out of host memory";
  } catch (const DeviceError& e) {
    r.status = "error";
    r.reason = one_line(in_cli_words(e.what()));
  }
}

// Runs the case up to its timing: a mask or IFS case's verified job joins `jobs`, to be timed
// with the rest of its family; the latency and CLI cases time themselves.
void start_case(Refiner& refiner, const BenchCase& c, const BenchCommand& command, VerifyMode mode,
                CaseResult& r, std::vector<TimedJob>& jobs) {
  r.c = &c;
  if (c.precision == Precision::F64 && !refiner.device()->float64) {
    r.status = "skipped";
    r.reason = "the device has no shaderFloat64";
    return;
  }
  guarded(r, [&] {
    std::optional<PreparedJob> job;
    switch (c.kind) {
      case CaseKind::Mask:
        job = prepare_mask_case(refiner, c, command.quick, mode, r);
        break;
      case CaseKind::Ifs:
        job = prepare_ifs_case(refiner, c, command.quick, mode, r);
        break;
      case CaseKind::Latency:
        run_latency_case(refiner, c, r);
        break;
      case CaseKind::CliRefine:
        run_cli_case(c, command.device, r);
        break;
    }
    if (job) jobs.push_back({&r, std::move(*job)});
  });
}

// The rates and ratios of a timed case.
void finish_case(CaseResult& r, const Ceilings& ceilings, const CaseResult* bar) {
  if (!r.timed()) return;
  if (r.c->kind != CaseKind::CliRefine) {
    fill_rates(r, ceilings, bar);
  } else {
    r.mpts = static_cast<double>(r.points) / (r.wall.median * 1e3);
  }
  if (r.c->kind == CaseKind::Latency)
    r.ratio_copy = r.ratio_sweep = r.ratio_vec4 = r.ratio_expand = r.ratio_memcpy = r.bar_gbps =
        std::nullopt;
  if (r.verification.cpu_ms > 0 && r.wall.median > 0)
    r.speedup = r.verification.cpu_ms / r.wall.median;
}

}  // namespace

Spread spread_of(std::vector<double> values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  const double median = n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
  return {median, values.front(), values.back()};
}

void run_cases(Refiner& refiner, const std::vector<const BenchCase*>& cases, std::size_t first,
               std::size_t last, const BenchCommand& command, const Ceilings& ceilings,
               std::optional<PreparedJob>& bar, VerifyMode mode, std::vector<CaseResult>& results) {
  const std::size_t base = results.size();
  results.resize(base + (last - first));  // no reallocation below: `jobs` points into it
  std::vector<TimedJob> jobs;
  for (std::size_t k = first; k < last; ++k)
    start_case(refiner, *cases[k], command, mode, results[base + k - first], jobs);
  const std::size_t case_jobs = jobs.size();
  CaseResult bar_runs;
  if (bar && case_jobs > 0) jobs.push_back({&bar_runs, std::move(*bar)});
  CaseResult timing;  // where a failure of the shared timing goes, for every job
  guarded(timing, [&] { time_jobs(jobs, command.runs); });
  if (jobs.size() > case_jobs) bar.emplace(std::move(jobs.back().job));
  if (!timing.timed())
    for (TimedJob& t : jobs) {
      t.result->status = timing.status;
      t.result->reason = timing.reason;
    }
  for (std::size_t k = base; k < results.size(); ++k)
    finish_case(results[k], ceilings, jobs.size() > case_jobs ? &bar_runs : nullptr);
}

Ceilings measure_ceilings(Refiner& refiner, bool quick, int runs) {
  Ceilings c;
  c.bytes = (quick ? 128 : 512) * kMiB;
  c.host = measure_host_memcpy(c.bytes, runs);
  c.device = refiner.measure_ceilings(c.bytes, runs);
  bool any_gpu = false;
  for (const DeviceCeiling& d : c.device)
    if (d.name != "copy_buffer" && d.gpu_gbps > 0) any_gpu = true;
  c.best_by_gpu = any_gpu;
  for (const DeviceCeiling& d : c.device) {
    if (d.name == "copy_buffer") {
      c.copy_buffer_gbps = d.gbps;
      continue;
    }
    const double g = any_gpu ? d.gpu_gbps : d.gbps;
    const bool expand = d.name.starts_with("expand_shader");
    for (BestShader* best : {&c.best, d.access == "vec4" ? &c.best_vec4 : nullptr,
                             expand ? &c.best_expand : nullptr}) {
      if (!best) continue;
      if (g > best->gbps) {
        best->gbps = g;
        best->name = d.name;
        best->bytes_moved = d.bytes_moved;
      }
      best->wall_gbps = std::max(best->wall_gbps, d.gbps);
    }
  }
  return c;
}

}  // namespace subdiv::host
