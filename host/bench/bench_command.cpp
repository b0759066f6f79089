// subdiv bench: the machine's ceilings, then every case prepared once, checked against the CPU
// reference, and timed; one table, and optionally the same numbers as JSON.
#include <fcntl.h>
#include <fnmatch.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bench/bench_cases.hpp"
#include "bench/host_ceilings.hpp"
#include "cli/host_error.hpp"
#include "commands/commands.hpp"
#include "commit.hpp"  // SUBDIV_COMMIT, generated at build time
#include "inputs/json_field.hpp"
#include "outputs/output_file.hpp"
#include "subdiv/error.hpp"
#include "subdiv/reference.hpp"
#include "subdiv/tolerance.hpp"

#ifndef SUBDIV_BUILD_TYPE
#define SUBDIV_BUILD_TYPE "unknown"
#endif

extern char** environ;

namespace subdiv::host {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr std::uint64_t kMiB = std::uint64_t{1} << 20;
constexpr double kFullCheckBudgetMs = 2000;  // auto: the whole reference when its estimate is less
constexpr int kLatencyRuns = 200;
constexpr int kCliRuns = 10;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct Spread {
  double median = 0, min = 0, max = 0;
};

Spread spread_of(std::vector<double> values) {
  if (values.empty()) return {};
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  const double median = n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
  return {median, values.front(), values.back()};
}

// ---- verification -------------------------------------------------------------------------

enum class VerifyMode { Auto, Full, Sample };

struct Verification {
  bool ok = false;
  bool sampled = false;
  std::string method;  // "every point" or what the sample was
  double max_error = 0;
  double tolerance = 0;
  std::string failure;  // why it failed
  double cpu_ms = 0;    // the reference's time for the whole job (measured or estimated)
  bool cpu_estimated = false;
};

// Tracks the largest |gpu - reference| and the first index where it exceeds the tolerance.
struct Comparison {
  double tolerance = 0;
  double worst = 0;
  std::string failure;

  void add(double gpu, double expected, std::uint64_t point, int coordinate) {
    double d = std::abs(gpu - expected);
    if (std::isnan(d)) d = INFINITY;
    if (d > worst) worst = d;
    if (d > tolerance && failure.empty()) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "point %llu coordinate %d: gpu %.9g, reference %.17g, error %.3g over the "
                    "tolerance %.3g",
                    static_cast<unsigned long long>(point), coordinate, gpu, expected, d,
                    tolerance);
      failure = text;
    }
  }
};

double max_abs_of(const std::vector<double>& coords) {
  double m = 0;
  for (double x : coords) m = std::max(m, std::abs(x));
  return m;
}

// Scalars computed by all levels of a curve of n points (for the reference-time estimate).
double curve_work(std::uint64_t n, int support, bool closed, int levels, int dim) {
  double work = 0;
  for (int l = 1; l <= levels; ++l)
    work += static_cast<double>(curve_points_after(n, support, closed, l)) * dim;
  return work;
}

// Distinct indices in [0, n): all of them when n <= count, else `count` chosen by `rng`.
std::vector<std::size_t> choose(std::size_t n, std::size_t count, SplitMix& rng) {
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  if (n <= count) return all;
  for (std::size_t i = 0; i < count; ++i) std::swap(all[i], all[i + rng.below(n - i)]);
  all.resize(count);
  std::sort(all.begin(), all.end());
  return all;
}

std::string percent(double part, double whole) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g%%", 100.0 * part / whole);
  return text;
}

void finish(Verification& v, const Comparison& cmp) {
  v.max_error = cmp.worst;
  v.failure = cmp.failure;
  v.ok = cmp.failure.empty();
}

Verification verify_curves(const MaskScheme& scheme, const CurveBatch& input, const CurveBatch& gpu,
                           int levels, Precision precision, VerifyMode mode) {
  Verification v;
  const int K = scheme.support();
  const int dim = input.dim;
  const auto D = static_cast<std::size_t>(dim);
  v.tolerance = tolerance(precision, levels, scheme.growth(), max_abs_of(input.coords));
  Comparison cmp{v.tolerance, 0, {}};
  if (gpu.curve_count() != input.curve_count() || gpu.dim != dim) {
    v.failure = "the device returned " + std::to_string(gpu.curve_count()) + " curves, expected " +
                std::to_string(input.curve_count());
    return v;
  }
  double full_work = 0;
  for (std::size_t c = 0; c < input.curve_count(); ++c) {
    const std::uint64_t expected =
        curve_points_after(input.curve_size(c), K, input.closed[c] != 0, levels);
    if (gpu.curve_size(c) != expected) {
      v.failure = "curve " + std::to_string(c) + " has " + std::to_string(gpu.curve_size(c)) +
                  " points, expected " + std::to_string(expected);
      return v;
    }
    full_work += curve_work(input.curve_size(c), K, input.closed[c] != 0, levels, dim);
  }

  // The sample: whole curves of a batch, or windows of the control polygon of long curves. A
  // window of w consecutive control points, refined as an open curve, gives a stretch of the
  // curve's level-L points: the open output m = K-2 .. 2w-1 of a window at a is b_{m + 2a}.
  struct Piece {
    std::size_t curve;
    std::uint64_t start;  // index of its first output point in the curve's last level
    bool whole;
  };
  std::vector<Piece> pieces;
  CurveBatch sample;
  sample.dim = dim;
  SplitMix rng(kBenchSeed ^ 0x5a5a5a5aULL);
  if (input.curve_count() >= 16) {
    for (std::size_t c : choose(input.curve_count(), 256, rng)) {
      sample.add_curve(input.curve(c), input.closed[c] != 0);
      pieces.push_back({c, 0, true});
    }
  } else {
    for (int i = 0; i < 64; ++i) {
      const std::size_t c = rng.below(input.curve_count());
      const std::size_t n = input.curve_size(c);
      const bool closed = input.closed[c] != 0;
      const std::size_t w = std::min<std::size_t>(n, 32 + static_cast<std::size_t>(K));
      if (w == n) {
        sample.add_curve(input.curve(c), closed);
        pieces.push_back({c, 0, true});
        continue;
      }
      const std::size_t a = closed ? rng.below(n) : rng.below(n - w + 1);
      std::vector<double> window(w * D);
      const std::span<const double> curve = input.curve(c);
      for (std::size_t j = 0; j < w; ++j)
        for (std::size_t d = 0; d < D; ++d) window[j * D + d] = curve[((a + j) % n) * D + d];
      sample.add_curve(window, false);
      std::uint64_t start = a, size = n;
      for (int l = 0; l < levels; ++l) {
        start = closed ? (2 * start + static_cast<std::uint64_t>(K) - 2) % (2 * size) : 2 * start;
        size *= 2;
      }
      pieces.push_back({c, start, false});
    }
  }
  double sample_work = 0;
  for (std::size_t s = 0; s < sample.curve_count(); ++s)
    sample_work += curve_work(sample.curve_size(s), K, sample.closed[s] != 0, levels, dim);

  const std::vector<CurveBatch> sample_ref = reference::refine_curves(scheme, sample, levels);

  // The reference's time for the whole job, estimated from a probe of 1/16 of it (the first
  // 1/16 of the curves, or of the control points of the first curve): the sample above is too
  // small to pay the whole job's cache misses.
  CurveBatch probe;
  probe.dim = dim;
  if (input.curve_count() >= 16) {
    for (std::size_t c = 0; c < input.curve_count() / 16; ++c)
      probe.add_curve(input.curve(c), input.closed[c] != 0);
  } else {
    const std::size_t n = std::max<std::size_t>(input.curve_size(0) / 16, K);
    probe.add_curve(input.curve(0).first(std::min(n, input.curve_size(0)) * D),
                    input.closed[0] != 0);
  }
  double probe_work = 0;
  for (std::size_t c = 0; c < probe.curve_count(); ++c)
    probe_work += curve_work(probe.curve_size(c), K, probe.closed[c] != 0, levels, dim);
  const Clock::time_point t0 = Clock::now();
  reference::refine_curves(scheme, probe, levels);
  const double probe_ms = ms_since(t0);
  const double estimate = probe_work > 0 ? probe_ms * full_work / probe_work : 0;
  const bool full = mode == VerifyMode::Full ||
                    (mode == VerifyMode::Auto &&
                     (estimate <= kFullCheckBudgetMs || sample_work >= full_work / 2));
  if (full) {
    const Clock::time_point t1 = Clock::now();
    const std::vector<CurveBatch> ref = reference::refine_curves(scheme, input, levels);
    v.cpu_ms = ms_since(t1);
    v.method = "full";
    const std::vector<double>& r = ref.back().coords;
    const std::vector<double>& g = gpu.coords;
    if (r.size() != g.size()) {
      v.failure = "the reference has " + std::to_string(r.size() / D) + " points, the device " +
                  std::to_string(g.size() / D);
      return v;
    }
    for (std::size_t i = 0; i < r.size(); ++i) cmp.add(g[i], r[i], i / D, static_cast<int>(i % D));
    finish(v, cmp);
    return v;
  }
  v.sampled = true;
  v.cpu_ms = estimate;
  v.cpu_estimated = true;
  const CurveBatch& r = sample_ref.back();
  double checked = 0;
  for (std::size_t s = 0; s < pieces.size(); ++s) {
    const Piece& p = pieces[s];
    const std::uint64_t size = gpu.curve_size(p.curve);
    const std::size_t first = gpu.offsets[p.curve];
    const std::span<const double> expected = r.curve(s);
    const std::size_t count = expected.size() / D;
    checked += static_cast<double>(count);
    for (std::size_t j = 0; j < count; ++j) {
      const std::uint64_t index = (p.start + j) % size;
      for (std::size_t d = 0; d < D; ++d)
        cmp.add(gpu.coords[(first + index) * D + d], expected[j * D + d], first + index,
                static_cast<int>(d));
    }
  }
  const bool whole = !pieces.empty() && pieces.front().whole;
  v.method = "sample: " + std::to_string(pieces.size()) +
             (whole ? " whole curves" : " windows of the control polygons") + ", " +
             percent(checked, static_cast<double>(gpu.point_count())) +
             " of the output points, seeded";
  finish(v, cmp);
  return v;
}

Verification verify_pieces(const IfsScheme& scheme, const PieceBatch& input, const PieceBatch& gpu,
                           int levels, Precision precision, VerifyMode mode) {
  Verification v;
  const auto per_piece = static_cast<std::size_t>(input.tuple_size) * input.dim;
  const auto m = static_cast<std::uint64_t>(scheme.map_count());
  v.tolerance = tolerance(precision, levels, scheme.growth(), max_abs_of(input.coords));
  Comparison cmp{v.tolerance, 0, {}};
  std::uint64_t fan = 1;  // m^levels
  for (int l = 0; l < levels; ++l) fan *= m;
  if (gpu.piece_count() != input.piece_count() * fan || gpu.tuple_size != input.tuple_size) {
    v.failure = "the device returned " + std::to_string(gpu.piece_count()) + " pieces, expected " +
                std::to_string(input.piece_count() * fan);
    return v;
  }
  auto work = [&](double roots, int l) {
    double total = 0, pieces = roots;
    for (int i = 1; i <= l; ++i) total += (pieces *= static_cast<double>(m));
    return total * static_cast<double>(per_piece);
  };
  const double full_work = work(static_cast<double>(input.piece_count()), levels);

  // The sample: whole root pieces, or (few roots) pieces of an early level `split` refined the
  // rest of the way: piece p of level split owns pieces p m^(L-split) .. of the last level.
  int split = 0;
  if (input.piece_count() < 16)
    while (split < levels && std::pow(static_cast<double>(m), levels - split) > 4096) ++split;
  const PieceBatch base =
      split == 0 ? input : reference::refine_pieces(scheme, input, split).back();
  SplitMix rng(kBenchSeed ^ 0xa5a5a5a5ULL);
  const std::vector<std::size_t> chosen = choose(base.piece_count(), split == 0 ? 256 : 64, rng);
  PieceBatch sample;
  sample.dim = input.dim;
  sample.tuple_size = input.tuple_size;
  for (std::size_t p : chosen) {
    const std::span<const double> piece = base.piece(p);
    sample.coords.insert(sample.coords.end(), piece.begin(), piece.end());
  }
  const int rest = levels - split;
  const double sample_work = work(static_cast<double>(chosen.size()), rest);
  const Clock::time_point t0 = Clock::now();
  const std::vector<PieceBatch> sample_ref = reference::refine_pieces(scheme, sample, rest);
  const double sample_ms = ms_since(t0);
  const double estimate = sample_work > 0 ? sample_ms * full_work / sample_work : 0;
  const bool full = mode == VerifyMode::Full ||
                    (mode == VerifyMode::Auto &&
                     (estimate <= kFullCheckBudgetMs || sample_work >= full_work / 2));
  if (full) {
    const Clock::time_point t1 = Clock::now();
    const std::vector<PieceBatch> ref = reference::refine_pieces(scheme, input, levels);
    v.cpu_ms = ms_since(t1);
    v.method = "full";
    const std::vector<double>& r = ref.back().coords;
    const std::size_t D = static_cast<std::size_t>(input.dim);
    for (std::size_t i = 0; i < r.size(); ++i)
      cmp.add(gpu.coords[i], r[i], i / D, static_cast<int>(i % D));
    finish(v, cmp);
    return v;
  }
  v.sampled = true;
  v.cpu_ms = estimate;
  v.cpu_estimated = true;
  std::uint64_t sub_fan = 1;
  for (int l = 0; l < rest; ++l) sub_fan *= m;
  const std::vector<double>& r = sample_ref.back().coords;
  const std::size_t D = static_cast<std::size_t>(input.dim);
  for (std::size_t s = 0; s < chosen.size(); ++s) {
    const std::size_t gpu_first = chosen[s] * sub_fan * per_piece;
    const std::size_t ref_first = s * sub_fan * per_piece;
    for (std::size_t i = 0; i < sub_fan * per_piece; ++i)
      cmp.add(gpu.coords[gpu_first + i], r[ref_first + i], (gpu_first + i) / D,
              static_cast<int>(i % D));
  }
  v.method = "sample: " + std::to_string(chosen.size()) +
             (split == 0 ? " root pieces"
                         : " pieces of level " + std::to_string(split) + " refined to the end") +
             ", " +
             percent(static_cast<double>(chosen.size() * sub_fan),
                     static_cast<double>(gpu.piece_count())) +
             " of the output, seeded";
  finish(v, cmp);
  return v;
}

// ---- one case -------------------------------------------------------------------------------

// The fastest of a set of ceiling shaders.
struct BestShader {
  std::string name;
  double gbps = 0;                // by GPU time where the device has timestamps
  double wall_gbps = 0;           // by wall time
  std::uint64_t bytes_moved = 0;  // by one run of it
};

struct Ceilings {
  HostCeilings host;
  std::vector<DeviceCeiling> device;
  std::uint64_t bytes = 0;
  BestShader best;       // of every copy and expand shader: the bar cases are held to
  BestShader best_vec4;  // of those that move vec4s as four floats
  bool best_by_gpu = false;
  double copy_buffer_gbps = 0;
};

struct CaseResult {
  const BenchCase* c = nullptr;
  std::string status = "ok";  // "ok", "failed", "skipped", "error"
  std::string reason;
  std::size_t items = 0;
  std::uint64_t points = 0;
  std::uint64_t pieces = 0;  // IFS
  double bytes_moved = 0;
  std::uint64_t device_bytes = 0;
  std::string kernel;  // the device kernel of its levels, as JobSummary::kernel
  int runs = 0;
  Spread wall;
  double gpu_ms = 0;
  std::optional<double> mpts, gbps, ratio_copy, ratio_vec4, ratio_memcpy, speedup;
  std::optional<double> bar_gbps;     // the best copy shader, run beside the case's family
  std::optional<double> ratio_sweep;  // to the same shader as the sweep measured it
  Verification verification;
  bool timed() const { return status == "ok"; }
};

std::uint64_t mask_points(const CurveBatch& input, int support, int level) {
  std::uint64_t total = 0;
  for (std::size_t c = 0; c < input.curve_count(); ++c)
    total += curve_points_after(input.curve_size(c), support, input.closed[c] != 0, level);
  return total;
}

// Logical bytes of the job: every level reads the previous level and writes its own.
double mask_bytes(const CurveBatch& input, int support, int levels, std::size_t scalar) {
  double total = 0;
  for (int l = 1; l <= levels; ++l)
    total +=
        static_cast<double>(mask_points(input, support, l - 1) + mask_points(input, support, l));
  return total * input.dim * static_cast<double>(scalar);
}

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
    return verify_curves(scheme, input, job.curves().last(), c.levels, c.precision, mode);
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
    return verify_pieces(scheme, input, indexed ? job.indexed().pieces() : job.pieces().last(),
                         c.levels, c.precision, mode);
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
    r.verification =
        verify_curves(scheme, input, result.last(), c.levels, c.precision, VerifyMode::Full);
  }
  if (!r.verification.ok) {
    r.status = "failed";
    r.reason = r.verification.failure;
    return;
  }
  for (int i = 0; i < 20; ++i) refiner.refine(scheme, input, options);  // warm
  std::vector<double> wall, gpu, cpu;
  for (int i = 0; i < kLatencyRuns; ++i) {
    const Clock::time_point t0 = Clock::now();
    const CurveResult result = refiner.refine(scheme, input, options);
    wall.push_back(ms_since(t0));
    gpu.push_back(refiner.last_timing().gpu_ms);
  }
  for (int i = 0; i < 50; ++i) {
    const Clock::time_point t0 = Clock::now();
    const std::vector<CurveBatch> ref = reference::refine_curves(scheme, input, c.levels);
    cpu.push_back(ms_since(t0));
  }
  r.runs = kLatencyRuns;
  r.wall = spread_of(wall);
  r.gpu_ms = spread_of(gpu).median;
  r.verification.cpu_ms = spread_of(cpu).median;
}

// ---- cli-refine-small: the program itself, as a child process --------------------------------

std::string read_whole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs this program with `args`, stdout to /dev/null and stderr to `err`; returns ms.
double run_self(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& err) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw RunTimeError("cli-refine-small: cannot find this program: " + ec.message());
  std::vector<std::string> argv_text{self.string()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const fs::path previous = fs::current_path();
  fs::current_path(cwd);  // the child starts here (posix_spawn has no portable chdir action)
  const Clock::time_point t0 = Clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, self.c_str(), &actions, nullptr, argv.data(), environ);
  int status = 0;
  if (spawned == 0) waitpid(pid, &status, 0);
  const double ms = ms_since(t0);
  fs::current_path(previous);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0)
    throw RunTimeError("cli-refine-small: cannot start " + self.string() + ": " +
                       std::strerror(spawned));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string message = read_whole(err);
    message = message.substr(0, message.find('\n'));
    throw RunTimeError(
        "cli-refine-small: subdiv " + args.front() + " exited with status " +
        std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)) +
        (message.empty() ? "" : ": " + message));
  }
  return ms;
}

// The curve of a one-curve CSV file ("curve,index,x,y" rows), as coordinates.
CurveBatch read_csv_curve(const fs::path& path, int dim) {
  std::istringstream in(read_whole(path));
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> coords;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string field;
    for (int column = 0; std::getline(row, field, ','); ++column)
      if (column >= 2) coords.push_back(std::stod(field));
  }
  CurveBatch batch;
  batch.dim = dim;
  batch.add_curve(coords, false);
  return batch;
}

void run_cli_case(const BenchCase& c, const std::string& device, CaseResult& r) {
  const MaskScheme scheme = mask_of(c);
  const CurveBatch input = curves_of(c, false);
  r.items = 1;
  r.points = mask_points(input, scheme.support(), c.levels);
  r.bytes_moved = mask_bytes(input, scheme.support(), c.levels, 4);
  const fs::path dir = fs::temp_directory_path() / ("subdiv-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  {
    std::ofstream spec(dir / "spec.json");
    spec << R"({"scheme": {"type": "bspline", "degree": )" << c.degree << R"(}, "levels": )"
         << c.levels << R"(, "curves": [{"closed": false, "points": [)";
    char number[40];
    for (std::size_t i = 0; i < input.point_count(); ++i) {
      spec << (i ? ", [" : "[");
      for (int d = 0; d < input.dim; ++d) {
        std::snprintf(number, sizeof number, "%.17g", input.coords[i * input.dim + d]);
        spec << (d ? ", " : "") << number;
      }
      spec << "]";
    }
    spec << "]}]}\n";
  }
  std::vector<std::string> args{"refine", "spec.json", "-o", "out.csv"};
  if (!device.empty()) args.insert(args.end(), {"--device", device});
  run_self(args, dir, dir / "err.txt");  // warms the pipeline cache
  r.verification = verify_curves(scheme, input, read_csv_curve(dir / "out.csv", input.dim),
                                 c.levels, Precision::F32, VerifyMode::Full);
  if (!r.verification.ok) {
    r.status = "failed";
    r.reason = r.verification.failure;
    return;
  }
  std::vector<double> wall, cpu;
  for (int i = 0; i < kCliRuns; ++i) wall.push_back(run_self(args, dir, dir / "err.txt"));
  std::vector<std::string> cpu_args{"refine", "spec.json", "-o", "out.csv", "--backend", "cpu"};
  run_self(cpu_args, dir, dir / "err.txt");
  for (int i = 0; i < kCliRuns; ++i) cpu.push_back(run_self(cpu_args, dir, dir / "err.txt"));
  r.runs = kCliRuns;
  r.wall = spread_of(wall);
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
    r.reason = one_line(e.what());
    if (e.needed_bytes() > 0)
      r.reason += " (needs " + std::to_string(e.needed_bytes() / kMiB) + " MiB)";
  } catch (const std::bad_alloc&) {
    r.status = "skipped";
    r.reason = "out of host memory";
  } catch (const DeviceError& e) {
    r.status = "error";
    r.reason = one_line(e.what());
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
    r.ratio_copy = r.ratio_sweep = r.ratio_vec4 = r.ratio_memcpy = r.bar_gbps = std::nullopt;
  if (r.verification.cpu_ms > 0 && r.wall.median > 0)
    r.speedup = r.verification.cpu_ms / r.wall.median;
}

// Runs cases[first, last), one family or a single case: each prepared and verified, then the
// verified jobs timed together with the bar (time_jobs), then each finished. The bar, the best
// copy shader of the sweep, takes turns with the family's jobs, so that each case's ratio to it
// compares runs of the same minutes: the machine's speed drifts by more than the targets'
// margins between the sweep and a case timed minutes later.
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

// ---- ceilings -----------------------------------------------------------------------------

Ceilings measure(Refiner& refiner, bool quick, int runs) {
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
    for (BestShader* best : {&c.best, d.access == "vec4" ? &c.best_vec4 : nullptr}) {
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

// ---- output -------------------------------------------------------------------------------

std::string fixed(std::optional<double> x, int decimals) {
  if (!x) return "-";
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, *x);
  return text;
}

// Three significant digits, at least as an integer: 0.0123, 1.23, 12.3, 1234.
std::string sig3(std::optional<double> x) {
  if (!x) return "-";
  char text[48];
  const double a = std::abs(*x);
  const int decimals = a >= 100 ? 0 : a >= 10 ? 1 : a >= 1 ? 2 : a >= 0.1 ? 3 : 4;
  std::snprintf(text, sizeof text, "%.*f", decimals, *x);
  return text;
}

struct Column {
  const char* title;
  int width;
  bool left;
};

std::vector<Column> columns(int name_width) {
  return {{"case", name_width, true}, {"items", 7, false},
          {"points", 10, false},      {"L", 2, false},
          {"prec", 4, true},          {"wall ms", 9, false},
          {"min-max ms", 17, false},  {"gpu ms", 9, false},
          {"Mpts/s", 8, false},       {"GB/s", 6, false},
          {"bar", 5, false},          {"xcopy", 5, false},
          {"xvec4", 5, false},        {"xmemcpy", 7, false},
          {"cpu ms", 9, false},       {"speed-up", 8, false},
          {"verified", 8, true}};
}

void print_row(std::FILE* out, const std::vector<Column>& cols,
               const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const std::string& cell = cells[i];
    const auto pad =
        static_cast<std::size_t>(cols[i].width) > cell.size() ? cols[i].width - cell.size() : 0;
    if (i) line += "  ";
    if (cols[i].left) {
      line += cell;
      if (i + 1 < cols.size()) line += std::string(pad, ' ');
    } else {
      line += std::string(pad, ' ') + cell;
    }
  }
  std::fprintf(out, "%s\n", line.c_str());
  std::fflush(out);
}

std::vector<std::string> row_cells(const CaseResult& r) {
  const BenchCase& c = *r.c;
  const bool timed = r.timed();
  auto opt = [&](double x) { return timed && x > 0 ? std::optional<double>(x) : std::nullopt; };
  std::string verified = r.status == "ok" ? (r.verification.sampled ? "sample" : "full")
                                          : (r.status == "failed" ? "FAILED" : r.status);
  std::string cpu = sig3(opt(r.verification.cpu_ms));
  if (timed && r.verification.cpu_estimated) cpu = "~" + cpu;
  return {c.name,
          r.items ? std::to_string(r.items) : "-",
          r.points ? std::to_string(r.points) : "-",
          std::to_string(c.levels),
          precision_name(c.precision),
          sig3(opt(r.wall.median)),
          timed ? sig3(r.wall.min) + "-" + sig3(r.wall.max) : "-",
          sig3(opt(r.gpu_ms)),
          timed ? sig3(r.mpts) : "-",
          timed ? sig3(r.gbps) : "-",
          timed ? sig3(r.bar_gbps) : "-",
          timed ? fixed(r.ratio_copy, 2) : "-",
          timed ? fixed(r.ratio_vec4, 2) : "-",
          timed ? fixed(r.ratio_memcpy, 2) : "-",
          cpu,
          timed ? sig3(r.speedup) : "-",
          verified};
}

json optional_number(std::optional<double> x) { return x ? json(*x) : json(nullptr); }
json positive(double x, bool timed) { return timed && x > 0 ? json(x) : json(nullptr); }

json case_json(const CaseResult& r) {
  const BenchCase& c = *r.c;
  const bool timed = r.timed();
  json j;
  j["name"] = c.name;
  j["scheme"] = c.scheme;
  if (!c.form.empty()) j["form"] = c.form;
  j["degree"] = c.degree >= 0 ? json(c.degree) : json(nullptr);
  j["closed"] = c.closed;
  j["dim"] = c.dim;
  j["levels"] = c.levels;
  j["items"] = r.items;
  j["points"] = r.points;
  if (c.kind == CaseKind::Ifs) j["pieces"] = r.pieces;
  j["precision"] = precision_name(c.precision);
  j["kind"] = c.kind == CaseKind::Latency     ? "latency"
              : c.kind == CaseKind::CliRefine ? "cli"
                                              : "throughput";
  j["status"] = r.status;
  if (!r.reason.empty()) j["reason"] = r.reason;
  j["runs"] = r.runs;
  j["wall_ms"] = positive(r.wall.median, timed);
  j["wall_ms_min"] = positive(r.wall.min, timed);
  j["wall_ms_max"] = positive(r.wall.max, timed);
  j["gpu_ms"] = positive(r.gpu_ms, timed);
  j["mpts_per_s"] = timed ? optional_number(r.mpts) : json(nullptr);
  j["gbps"] = timed ? optional_number(r.gbps) : json(nullptr);
  j["gbps_wall"] = timed && r.wall.median > 0 && c.kind != CaseKind::CliRefine
                       ? json(r.bytes_moved / (r.wall.median * 1e6))
                       : json(nullptr);
  j["bytes_moved"] = r.bytes_moved;
  j["device_bytes"] = r.device_bytes;
  j["kernel"] = r.kernel.empty() ? json(nullptr) : json(r.kernel);
  // Cases timed together, their runs taking turns (BenchCase::family).
  j["family"] = r.c->family.empty() ? json(nullptr) : json(r.c->family);
  j["copy_shader_beside_gbps"] = timed ? optional_number(r.bar_gbps) : json(nullptr);
  j["ratio_to_copy_shader"] = timed ? optional_number(r.ratio_copy) : json(nullptr);
  j["ratio_to_copy_shader_sweep"] = timed ? optional_number(r.ratio_sweep) : json(nullptr);
  j["ratio_to_vec4_copy_shader"] = timed ? optional_number(r.ratio_vec4) : json(nullptr);
  j["ratio_to_memcpy"] = timed ? optional_number(r.ratio_memcpy) : json(nullptr);
  j["cpu_ms"] = positive(r.verification.cpu_ms, timed);
  j["cpu_ms_estimated"] = r.verification.cpu_estimated;
  j["speedup"] = timed ? optional_number(r.speedup) : json(nullptr);
  j["verified"] = r.status == "ok";
  j["verification"] = r.verification.method.empty() ? json(nullptr) : json(r.verification.method);
  j["max_error"] = r.verification.method.empty() ? json(nullptr) : json(r.verification.max_error);
  j["tolerance"] = r.verification.method.empty() ? json(nullptr) : json(r.verification.tolerance);
  return j;
}

json ceilings_json(const Ceilings& c) {
  json j;
  j["memcpy_gbps"] = c.host.memcpy_gbps;
  j["memcpy_all_cores_gbps"] = c.host.memcpy_all_cores_gbps;
  j["memcpy_threads"] = c.host.threads;
  j["copy_buffer_gbps"] = c.copy_buffer_gbps;
  j["copy_shader_gbps"] = c.best.gbps;
  j["copy_shader_wall_gbps"] = c.best.wall_gbps;
  j["copy_shader_best"] = c.best.name;
  j["copy_shader_vec4_gbps"] = c.best_vec4.gbps;
  j["copy_shader_vec4_wall_gbps"] = c.best_vec4.wall_gbps;
  j["copy_shader_vec4_best"] = c.best_vec4.name;
  j["copy_shader_by"] = c.best_by_gpu ? "gpu" : "wall";
  j["source_bytes"] = c.bytes;
  for (const DeviceCeiling& d : c.device) {
    j[d.name + "_gbps"] = d.gbps;
    j[d.name + "_gpu_gbps"] = d.gpu_gbps > 0 ? json(d.gpu_gbps) : json(nullptr);
  }
  return j;
}

std::vector<const BenchCase*> select_cases(const BenchCommand& command) {
  const std::vector<BenchCase>& all = bench_cases();
  std::vector<const BenchCase*> chosen;
  if (command.cases.empty()) {
    for (const BenchCase& c : all)
      if (!command.quick || c.in_quick) chosen.push_back(&c);
    return chosen;
  }
  std::vector<bool> taken(all.size(), false);
  for (const std::string& pattern : command.cases) {
    bool matched = false;
    for (std::size_t i = 0; i < all.size(); ++i)
      if (all[i].name == pattern || fnmatch(pattern.c_str(), all[i].name.c_str(), 0) == 0)
        matched = taken[i] = true;
    if (!matched)
      throw InputError("--case " + pattern +
                       ": no such case (subdiv bench --list prints the names)");
  }
  for (std::size_t i = 0; i < all.size(); ++i)
    if (taken[i]) chosen.push_back(&all[i]);
  return chosen;
}

}  // namespace

int run_bench(const BenchCommand& command, std::FILE* out) {
  if (command.list) {
    std::size_t width = 0;
    for (const BenchCase& c : bench_cases()) width = std::max(width, c.name.size());
    for (const BenchCase& c : bench_cases())
      std::fprintf(out, "%-*s  %s%s\n", static_cast<int>(width), c.name.c_str(),
                   c.in_quick ? "[quick] " : "", c.description.c_str());
    return 0;
  }
  if (command.runs < 1) throw InputError("--runs: expected at least 1");
  const VerifyMode mode = command.verify == "full"     ? VerifyMode::Full
                          : command.verify == "sample" ? VerifyMode::Sample
                                                       : VerifyMode::Auto;
  const std::vector<const BenchCase*> cases = select_cases(command);
  std::optional<OutputFile> json_file;
  if (!command.json.empty()) {
    try {
      json_file.emplace(command.json);
    } catch (const InputError& e) {
      throw InputError("--json: " + std::string(e.what()));
    }
  }

  EngineSettings settings;
  settings.device = command.device;
  Refiner refiner = make_refiner(settings);
  const DeviceInfo& device = *refiner.device();
  const Clock::time_point start = Clock::now();
  std::fprintf(out, "subdiv bench%s: %s [%s, %s], %s build, commit %s\n",
               command.quick ? " --quick" : "", device.name.c_str(), device.type.c_str(),
               device.driver.c_str(), SUBDIV_BUILD_TYPE, SUBDIV_COMMIT);
  const HostProcessor processor = describe_host_processor();
  std::fprintf(out, "host: %s\n", to_string(processor).c_str());
  std::fflush(out);

  const Ceilings ceilings = measure(refiner, command.quick, command.runs);
  std::fprintf(out,
               "ceilings: GB/s of bytes read + written, median of %d runs, %llu MiB source%s\n",
               command.runs, static_cast<unsigned long long>(ceilings.bytes / kMiB),
               command.quick ? " (--quick: may sit partly in the host's last-level cache)" : "");
  std::fprintf(out, "  %-38s %8.2f\n", "memcpy, 1 thread", ceilings.host.memcpy_gbps);
  std::fprintf(out, "  %-38s %8.2f\n",
               ("memcpy, " + std::to_string(ceilings.host.threads) + " threads").c_str(),
               ceilings.host.memcpy_all_cores_gbps);
  for (const DeviceCeiling& d : ceilings.device) {
    if (d.gpu_gbps > 0)
      std::fprintf(out, "  %-38s %8.2f   gpu time %8.2f\n", d.name.c_str(), d.gbps, d.gpu_gbps);
    else
      std::fprintf(out, "  %-38s %8.2f\n", d.name.c_str(), d.gbps);
  }
  std::fprintf(out, "  best copy shader: %s, %.2f GB/s by %s time (of vec4s: %s, %.2f)\n\n",
               ceilings.best.name.c_str(), ceilings.best.gbps,
               ceilings.best_by_gpu ? "GPU" : "wall", ceilings.best_vec4.name.c_str(),
               ceilings.best_vec4.gbps);

  // The bar, held for the whole run: it takes turns with every family's runs (run_cases). Only
  // mask and IFS cases have a ratio to it.
  std::optional<PreparedJob> bar;
  const bool any_ratio = std::any_of(cases.begin(), cases.end(), [](const BenchCase* c) {
    return c->kind == CaseKind::Mask || c->kind == CaseKind::Ifs;
  });
  if (any_ratio && !ceilings.best.name.empty())
    bar.emplace(refiner.prepare_ceiling(ceilings.best.name, ceilings.bytes));

  int name_width = 4;
  for (const BenchCase* c : cases)
    name_width = std::max(name_width, static_cast<int>(c->name.size()));
  const std::vector<Column> cols = columns(name_width);
  std::vector<std::string> titles;
  for (const Column& col : cols) titles.push_back(col.title);
  print_row(out, cols, titles);

  std::vector<CaseResult> results;
  for (std::size_t first = 0; first < cases.size();) {
    // The case and the ones right after it of its family, timed together.
    std::size_t last = first + 1;
    while (last < cases.size() && !cases[first]->family.empty() &&
           cases[last]->family == cases[first]->family)
      ++last;
    run_cases(refiner, cases, first, last, command, ceilings, bar, mode, results);
    for (std::size_t k = results.size() - (last - first); k < results.size(); ++k)
      print_row(out, cols, row_cells(results[k]));
    first = last;
  }
  const double total_s = ms_since(start) / 1000;

  std::fprintf(
      out,
      "\nwall: submit to fence (latency: the Refiner::refine call; cli: process start to "
      "exit), median of %d runs after a warm-up (cases a target compares, the four maps' "
      "forms and the batch with its long curve, take turns run by run); Mpts/s and GB/s from "
      "the median GPU time where there are timestamps, else wall; GB/s counts the logical "
      "bytes every level reads and writes; bar: GB/s of the best copy shader of the sweep "
      "(%s, of any access: vec4, 64-bit words, texels in, dvec4, dvec4 texels in), run in turn "
      "with the case's runs; xcopy: to the bar (%s time); xvec4: to the sweep's best that "
      "moves vec4s as four floats; xmemcpy: to "
      "memcpy on %u threads; cpu ms: the double-precision CPU reference, one run of the "
      "whole job (~: estimated from 1/16 of the job, sampled cases); speed-up: cpu ms / wall ms; "
      "full: every output point checked against the reference within "
      "subdiv::tolerance.\n",
      command.runs, ceilings.best.name.c_str(), ceilings.best_by_gpu ? "GPU" : "wall",
      ceilings.host.threads);
  int failed = 0, errors = 0, sampled = 0;
  for (const CaseResult& r : results) {
    if (r.status == "failed") ++failed;
    if (r.status == "error") ++errors;
    if (r.status == "ok" && r.verification.sampled) ++sampled;
    if (r.status != "ok")
      std::fprintf(out, "%s: %s: %s\n", r.c->name.c_str(), r.status.c_str(), r.reason.c_str());
  }
  // Which sample each case checked: listed when few, else left to the JSON ("verification").
  for (const CaseResult& r : results)
    if (sampled <= 8 && r.status == "ok" && r.verification.sampled)
      std::fprintf(out, "%s: %s\n", r.c->name.c_str(), r.verification.method.c_str());
  if (sampled > 8)
    std::fprintf(out,
                 "%d cases verified on a seeded sample (64 windows of the control polygon, or "
                 "256 whole curves or root pieces; --json gives each case's sample)\n",
                 sampled);
  std::fprintf(
      out,
      "%zu cases in %.1f s: %zu verified, %d failed verification, %d skipped or in "
      "error\n",
      results.size(), total_s,
      static_cast<std::size_t>(std::count_if(results.begin(), results.end(),
                                             [](const CaseResult& r) { return r.timed(); })),
      failed,
      static_cast<int>(std::count_if(results.begin(), results.end(), [](const CaseResult& r) {
        return r.status == "skipped" || r.status == "error";
      })));

  if (json_file) {
    json j;
    j["device"] = device.name;
    j["device_type"] = device.type;
    j["driver"] = device.driver;
    j["api_version"] = device.api_version;
    j["build_type"] = SUBDIV_BUILD_TYPE;
    j["commit"] = SUBDIV_COMMIT;
    j["version"] = subdiv::version();
    j["host_cpu"] = processor.name;
    j["host_cpu_family"] = processor.family;
    j["host_cpu_model"] = processor.model;
    j["host_threads"] = processor.threads;
    j["quick"] = command.quick;
    j["runs"] = command.runs;
    j["total_s"] = total_s;
    j["ceilings"] = ceilings_json(ceilings);
    j["cases"] = json::array();
    for (const CaseResult& r : results) j["cases"].push_back(case_json(r));
    const std::string text = j.dump(2) + "\n";
    std::fwrite(text.data(), 1, text.size(), json_file->stream());
    json_file->commit();
  }
  check_validation(refiner);
  if (failed > 0) return exit_code::over_tolerance;
  if (errors > 0) return exit_code::runtime_failure;
  return 0;
}

}  // namespace subdiv::host
