// Google Benchmark micro-benchmarks of the kernels, beside `subdiv bench` (which also measures
// the ceilings and writes BENCHMARKS.md's table): one prepared job per case, checked against the
// double-precision CPU reference before it is timed, timed by the device's timestamps (manual
// time), with the logical bytes every level reads and writes as its throughput (the count
// `subdiv bench` uses: points x dim x 4, no ghosts or padding).
//
//   build/bench/micro/subdiv_microbench [--benchmark_filter=Mask] [--benchmark_min_time=0.5]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "subdiv/reference.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/tolerance.hpp"

namespace {

using namespace subdiv;

double max_abs(const std::vector<double>& values) {
  double m = 0;
  for (double v : values) m = std::max(m, std::abs(v));
  return m;
}

// A prepared job, checked once, with the logical bytes of one run.
struct Case {
  std::unique_ptr<PreparedJob> job;
  double bytes = 0;
  std::uint64_t points = 0;
  std::string error;  // why it is not timed
};

// The device and the prepared cases, made on first use; the cases are released before the
// device (members go in reverse order).
struct Registry {
  Refiner refiner{RefinerOptions{}};
  std::map<std::vector<int>, Case> masks;
  std::map<std::string, Case> ifs;
};

Registry& registry() {
  static Registry instance;
  return instance;
}

// Why a job's result may not be timed: it differs from the reference's by more than the
// float32 tolerance of `levels` levels (or in size); empty when it does not.
std::string compare(const std::vector<double>& got, const std::vector<double>& want, int levels,
                    double growth, const std::vector<double>& input) {
  if (got.size() != want.size()) return "the result has the wrong size";
  double diff = 0;
  for (std::size_t i = 0; i < got.size(); ++i) diff = std::max(diff, std::abs(got[i] - want[i]));
  const double tol = tolerance(Precision::F32, levels, growth, max_abs(input));
  if (diff <= tol) return {};
  return "differs from the reference by " + std::to_string(diff) + " (tolerance " +
         std::to_string(tol) + ")";
}

std::vector<double> random_coords(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> coords(count);
  for (double& x : coords) x = u(rng);
  return coords;
}

// One curve of B-spline degree `degree`, `dim`, refined `levels` times to about 2^22 points.
Case& mask_case(int degree, int levels, int dim, bool closed) {
  auto& cases = registry().masks;
  const std::vector<int> key = {degree, levels, dim, closed ? 1 : 0};
  if (auto it = cases.find(key); it != cases.end()) return it->second;
  Case& c = cases[key];
  const MaskScheme scheme = MaskScheme::bspline(degree);
  const std::size_t n = (std::size_t{1} << 22) >> levels;
  CurveBatch input;
  input.dim = dim;
  input.add_curve(random_coords(n * static_cast<std::size_t>(dim), 1234), closed);
  RefineOptions options;
  options.levels = levels;
  c.job = std::make_unique<PreparedJob>(registry().refiner.prepare(scheme, input, options));
  c.job->run();
  c.error = compare(c.job->curves().last().coords,
                    reference::refine_curves(scheme, input, levels).back().coords, levels,
                    scheme.growth(), input.coords);
  std::uint64_t before = n;
  for (int l = 1; l <= levels; ++l) {
    const auto after = static_cast<std::uint64_t>(closed ? 2 * before : 2 * before - degree);
    c.bytes += static_cast<double>(before + after) * dim * 4;
    before = after;
  }
  c.points = before;
  return c;
}

// `roots` random root pieces of `scheme`, refined `levels` times; `indexed`: the last level as an
// indexed mesh (Refiner::refine_indexed), checked vertex by vertex against the reference's pieces.
Case& ifs_case(const std::string& name, const IfsScheme& scheme, int levels, int roots,
               bool indexed = false) {
  auto& cases = registry().ifs;
  if (auto it = cases.find(name); it != cases.end()) return it->second;
  Case& c = cases[name];
  PieceBatch input;
  input.dim = 2;
  input.tuple_size = scheme.tuple_size;
  input.coords = random_coords(static_cast<std::size_t>(roots * scheme.tuple_size * 2), 99);
  RefineOptions options;
  options.levels = levels;
  options.indexed = indexed;
  c.job = std::make_unique<PreparedJob>(registry().refiner.prepare(scheme, input, options));
  c.job->run();
  const std::vector<double> want = reference::refine_pieces(scheme, input, levels).back().coords;
  const std::vector<double> got =
      indexed ? c.job->indexed().pieces().coords : c.job->pieces().last().coords;
  c.error = compare(got, want, levels, scheme.growth(), input.coords);
  const double per_piece = static_cast<double>(scheme.tuple_size) * 2 * 4;
  double pieces = roots;
  for (int l = 1; l <= levels; ++l) {
    c.bytes += pieces * per_piece * (1 + scheme.map_count());
    pieces *= scheme.map_count();
  }
  c.points = static_cast<std::uint64_t>(pieces) * static_cast<std::uint64_t>(scheme.tuple_size);
  return c;
}

void time_case(benchmark::State& state, Case& c) {
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  for (auto _ : state) {
    const RunTiming t = c.job->run();
    state.SetIterationTime((t.gpu_ms > 0 ? t.gpu_ms : t.wall_ms) / 1e3);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(c.bytes) * state.iterations());
  state.SetItemsProcessed(static_cast<std::int64_t>(c.points) * state.iterations());
}

// Args: degree, levels, dim, closed.
void BM_Mask(benchmark::State& state) {
  time_case(state, mask_case(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                             static_cast<int>(state.range(2)), state.range(3) != 0));
}
BENCHMARK(BM_Mask)
    ->ArgNames({"degree", "levels", "dim", "closed"})
    ->Args({3, 1, 2, 0})
    ->Args({3, 8, 2, 0})
    ->Args({3, 8, 2, 1})
    ->Args({5, 1, 2, 1})
    ->Args({5, 8, 2, 0})
    ->Args({1, 4, 4, 0})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void BM_Sierpinski(benchmark::State& state) {
  const int levels = static_cast<int>(state.range(0));
  time_case(state,
            ifs_case("sierpinski" + std::to_string(levels), IfsScheme::sierpinski(), levels, 1));
}
BENCHMARK(BM_Sierpinski)
    ->ArgName("levels")
    ->Arg(11)
    ->Arg(12)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// Args: form (0 matrix, 1 stacked, 2 stacked as an indexed mesh), levels. The bytes are the
// stacked form's, for all three, so their rates compare as their times do.
void BM_FourThirds(benchmark::State& state) {
  const int form = static_cast<int>(state.range(0)), levels = static_cast<int>(state.range(1));
  const char* names[] = {"fourthirds-matrix", "fourthirds-stacked", "fourthirds-indexed"};
  time_case(state, ifs_case(names[form] + std::to_string(levels), IfsScheme::four_thirds(form > 0),
                            levels, 1, form == 2));
}
BENCHMARK(BM_FourThirds)
    ->ArgNames({"form", "levels"})
    ->ArgsProduct({{0, 1, 2}, {9, 10, 11}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void BM_BezierCubic(benchmark::State& state) {
  time_case(state, ifs_case("bezier3", IfsScheme::bezier(3), 8, 1000));
}
BENCHMARK(BM_BezierCubic)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

// BENCHMARK_MAIN, then a nonzero exit if the validation layer (SUBDIV_VALIDATION=1) reported
// anything, so that the smoke test in ctest fails on it.
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  const ValidationReport report = registry().refiner.validation_report();
  for (const std::string& message : report.messages) std::fprintf(stderr, "%s\n", message.c_str());
  return report.errors + report.warnings > 0 ? 3 : 0;
}
