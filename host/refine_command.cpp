// subdiv refine: one spec, refined, written to one file (or stdout).
#include <cstdio>

#include "commands.hpp"
#include "job.hpp"
#include "number_format.hpp"
#include "output_file.hpp"
#include "output_format.hpp"
#include "sizes.hpp"
#include "spec.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

RefinerOptions refiner_options(const EngineSettings& settings) {
  RefinerOptions options;
  options.backend = settings.backend;
  options.device = settings.device;
  options.need_float64 = settings.precision == Precision::F64;
  return options;
}

Refiner make_refiner(const EngineSettings& settings) {
  try {
    return Refiner(refiner_options(settings));
  } catch (const DeviceError& e) {
    if (settings.backend != Backend::Vulkan) throw;
    throw DeviceError(std::string(e.what()) + " (--backend cpu runs without Vulkan)");
  }
}

const char* precision_name(Precision precision) {
  return precision == Precision::F64 ? "f64" : "f32";
}

std::string describe_backend(const Refiner& refiner) {
  if (refiner.backend() == Backend::Cpu || refiner.device() == nullptr)
    return "the CPU reference (double precision)";
  const DeviceInfo& device = *refiner.device();
  return device.name + " [" + device.type + ", " + device.driver + "]";
}

int run_refine(const RefineCommand& command) {
  SpecOptions spec_options;
  spec_options.levels = command.levels;
  spec_options.allow_non_affine = command.allow_non_affine;
  const Job job = parse_spec_file(command.spec, spec_options);
  const Format format = choose_format(command.output, command.format);
  if (command.all_levels && format != Format::Csv)
    throw InputError(std::string("--all-levels: only CSV output holds every level, not ") +
                     format_name(format));
  const EngineSettings& engine = command.engine;
  const MemoryLimit limit = resolve_memory_limit(engine.memory_limit);
  check_size(job, engine.precision, engine.backend, command.all_levels, limit.bytes, limit.source);

  // Before the run, so that a bad path fails early; every file of the output is a temporary
  // one until the whole output is written.
  OutputFiles output(command.output, format, job.family);
  Refiner refiner = make_refiner(engine);
  RefineOptions options;
  options.levels = job.levels;
  options.precision = engine.precision;
  options.all_levels = command.all_levels;
  options.allow_non_affine = command.allow_non_affine;
  options.memory_limit = limit.bytes;
  const JobResult result = run_job(refiner, job, options);
  NumberSettings numbers;
  numbers.digits = round_trip_digits(engine.precision, engine.backend);
  // The binary formats hold the numbers as the job computed them: the CPU reference in double.
  numbers.precision = engine.backend == Backend::Cpu ? Precision::F64 : engine.precision;
  write_result(output, format, job, result, numbers, command.all_levels);
  output.commit();
  return 0;
}

}  // namespace subdiv::host
