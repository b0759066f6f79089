// subdiv check: the same job on the CPU reference and on the Vulkan device, compared level by
// level against subdiv::tolerance.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "commands/commands.hpp"
#include "inputs/job.hpp"
#include "inputs/sizes.hpp"
#include "inputs/spec.hpp"
#include "subdiv/tolerance.hpp"

namespace subdiv::host {

namespace {

// The largest |a - b|; infinite when the sizes differ or a value is NaN.
double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return INFINITY;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double d = std::abs(a[i] - b[i]);
    if (std::isnan(d)) return INFINITY;
    worst = std::max(worst, d);
  }
  return worst;
}

const std::vector<double>& coords_of(const JobResult& result, std::size_t level) {
  return std::visit(
      [&](const auto& levels) -> const std::vector<double>& { return levels[level].coords; },
      result.levels);
}

}  // namespace

int run_check(const CheckCommand& command, std::FILE* out) {
  SpecOptions spec_options;
  spec_options.levels = command.levels;
  spec_options.allow_non_affine = command.allow_non_affine;
  const Job job = parse_spec_file(command.spec, spec_options);
  const MemoryLimit limit = resolve_memory_limit(command.engine.memory_limit);
  // Both backends' results are held at once, every level of each.
  check_size(job, command.engine.precision, Backend::Cpu, true, limit.bytes / 2,
             limit.source + ", halved: check holds both backends' results");

  RefineOptions options;
  options.levels = job.levels;
  options.precision = command.engine.precision;
  options.all_levels = true;
  options.allow_non_affine = command.allow_non_affine;
  options.memory_limit = limit.bytes / 2;

  EngineSettings cpu_settings = command.engine;
  cpu_settings.backend = Backend::Cpu;
  EngineSettings gpu_settings = command.engine;
  gpu_settings.backend = Backend::Vulkan;
  Refiner gpu = make_refiner(gpu_settings);
  Refiner cpu = make_refiner(cpu_settings);
  const JobResult expected = run_job(cpu, job, options);
  const JobResult actual = run_job(gpu, job, options);

  const double growth = job.growth();
  const double max_abs = job.max_abs_input();
  std::fprintf(out, "spec: %s (%s, %d levels, %s)\n", job.label.c_str(), job.scheme_name().c_str(),
               job.levels, precision_name(command.engine.precision));
  std::fprintf(out, "device: %s\n", describe_backend(gpu).c_str());
  std::fprintf(out,
               "tolerance: 4 (level + 1) eps growth^level max|input|, growth %.6g, "
               "max|input| %.6g\n",
               growth, max_abs);
  std::fprintf(out, "%-6s %14s %14s %14s  %s\n", "level", "points", "max error", "tolerance",
               "status");
  int over = 0;
  const std::size_t levels = std::min(expected.level_count(), actual.level_count());
  for (std::size_t l = 0; l < levels; ++l) {
    const std::vector<double>& reference = coords_of(expected, l);
    const std::vector<double>& result = coords_of(actual, l);
    const double error = max_difference(reference, result);
    const double allowed =
        tolerance(command.engine.precision, static_cast<int>(l), growth, max_abs);
    const bool ok = error <= allowed;
    over += ok ? 0 : 1;
    std::fprintf(out, "%-6zu %14zu %14.6g %14.6g  %s\n", l,
                 reference.size() / static_cast<std::size_t>(job.dim()), error, allowed,
                 ok ? "ok" : (reference.size() != result.size() ? "OVER (sizes differ)" : "OVER"));
  }
  if (expected.level_count() != actual.level_count()) {
    std::fprintf(out, "the backends returned %zu and %zu levels\n", expected.level_count(),
                 actual.level_count());
    ++over;
  }
  check_validation(gpu);
  if (over > 0) {
    std::fprintf(out, "%d of %zu levels over tolerance\n", over, levels);
    return 1;
  }
  std::fprintf(out, "all %zu levels within tolerance\n", levels);
  return 0;
}

}  // namespace subdiv::host
