// subdiv refine: one spec, refined, written to one file (or stdout).
#include <cstdio>
#include <string>
#include <utility>

#include "cli/progress.hpp"
#include "commands/commands.hpp"
#include "inputs/float32_values.hpp"
#include "inputs/job.hpp"
#include "inputs/sizes.hpp"
#include "inputs/spec.hpp"
#include "outputs/number_format.hpp"
#include "outputs/output_estimate.hpp"
#include "outputs/output_file.hpp"
#include "outputs/output_format.hpp"
#include "outputs/ply_writer.hpp"
#include "outputs/result_writer.hpp"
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

void check_validation(const Refiner& refiner) {
  const ValidationReport report = refiner.validation_report();
  if (report.errors + report.warnings == 0) return;
  throw DeviceError("Vulkan validation reported " + std::to_string(report.errors) +
                    " error(s) and " + std::to_string(report.warnings) +
                    " warning(s); the first: " +
                    (report.messages.empty() ? std::string("?") : report.messages.front()));
}

const char* precision_name(Precision precision) {
  return precision == Precision::F64 ? "f64" : "f32";
}

std::uint64_t default_chunk_points(const Refiner& refiner) {
  const bool gpu = refiner.device() != nullptr && refiner.device()->type != "cpu";
  return std::uint64_t{1} << (gpu ? 26 : 20);
}

std::string describe_backend(const Refiner& refiner) {
  if (refiner.backend() == Backend::Cpu || refiner.device() == nullptr)
    return "the CPU reference (double precision)";
  const DeviceInfo& device = *refiner.device();
  return device.name + " [" + device.type + ", " + device.driver + "]";
}

namespace {

// What a plan counts, per family: the inputs, and each level's two count columns.
struct PlanColumns {
  std::size_t inputs = 0;
  const char* input_word = "";
  const char* first = "";
  const char* second = "";
};
PlanColumns plan_columns(const CurveJob& curves) {
  return {curves.batch.curve_count(), "curve(s)", "points", ""};
}
PlanColumns plan_columns(const PieceJob& pieces) {
  return {pieces.batch.piece_count(), "root piece(s)", "pieces", "vertices"};
}
std::pair<std::string, std::string> level_counts(const CurveJob&, const JobSummary::Level& level) {
  return {std::to_string(level.points), ""};
}
std::pair<std::string, std::string> level_counts(const PieceJob&, const JobSummary::Level& level) {
  return {std::to_string(level.pieces), std::to_string(level.points)};
}

// The plan of a job, as --dry-run prints it.
void print_plan(std::FILE* out, Refiner& refiner, const Job& job, const RefineOptions& options,
                Format format, const EngineSettings& engine, const std::string& output) {
  const PlanColumns columns = job.visit([](const auto& f) { return plan_columns(f); });
  const JobSummary summary = summarize_job(refiner, job, options);
  std::fprintf(out, "plan for %s: %s, %d level(s), %zu %s of dimension %d, %s on %s\n",
               job.label.c_str(), job.scheme_name().c_str(), job.levels, columns.inputs,
               columns.input_word, job.dim(), precision_name(engine.precision),
               summary.device.c_str());
  std::fprintf(out, "%5s  %14s  %14s  %14s  %10s  %8s\n", "level", columns.first, columns.second,
               "bytes", "dispatches", "chunks");
  for (std::size_t l = 0; l < summary.levels.size(); ++l) {
    const JobSummary::Level& level = summary.levels[l];
    const auto [first, second] = job.visit([&](const auto& f) { return level_counts(f, level); });
    std::fprintf(
        out, "%5zu  %14s  %14s  %14s  %10llu  %8llu%s\n", l, first.c_str(), second.c_str(),
        format_bytes(static_cast<double>(level.bytes)).c_str(),
        static_cast<unsigned long long>(level.dispatches),
        static_cast<unsigned long long>(level.chunks),
        level.fused ? "  (fused: made in one dispatch with a later level, never held)" : "");
  }
  const JobSummary::Level& last = summary.levels.back();
  if (summary.chunks > 1 || summary.split_level > 0)
    std::fprintf(out,
                 "streamed: levels 0 to %d whole, then %llu chunks of at most %llu output "
                 "points (the bytes of the chunked levels are the whole level's, their "
                 "dispatches one chunk's)\n",
                 summary.split_level, static_cast<unsigned long long>(summary.chunks),
                 static_cast<unsigned long long>(summary.chunk_points));
  std::fprintf(out, "%s: %s\n", refiner.device() ? "device memory" : "memory",
               format_bytes(static_cast<double>(summary.device_bytes)).c_str());
  if (!summary.kernel.empty()) std::fprintf(out, "kernel: %s\n", summary.kernel.c_str());
  // The whole process: the job's data, and what the driver and the compile hold before it.
  const std::string limit = format_bytes(static_cast<double>(*options.memory_limit));
  const std::string data = format_bytes(static_cast<double>(
      summary.process_peak_bytes - summary.driver_bytes - summary.compile_bytes));
  if (summary.kernels.empty())
    std::fprintf(out, "peak memory: %s, the job's data, results and input included (limit %s)\n",
                 data.c_str(), limit.c_str());
  else
    std::fprintf(out,
                 "peak memory: %s for the whole process: the job's data %s (results and input "
                 "included), the Vulkan driver %s and compiling %s %s (limit %s)\n",
                 format_bytes(static_cast<double>(summary.process_peak_bytes)).c_str(),
                 data.c_str(), format_bytes(static_cast<double>(summary.driver_bytes)).c_str(),
                 summary.kernels.c_str(),
                 format_bytes(static_cast<double>(summary.compile_bytes)).c_str(), limit.c_str());
  const bool binary64 = engine.precision == Precision::F64;
  const OutputEstimate size =
      estimate_output(job, format, round_trip_digits(engine.precision), binary64 ? 8 : 4,
                      options.all_levels && format == Format::Csv, options.indexed);
  std::fprintf(out, "output: %llu points as %s, %s%s (%s)\n",
               static_cast<unsigned long long>(last.points), format_name(format),
               size.exact ? "" : "about ", format_bytes(size.bytes).c_str(), size.basis.c_str());
  if (const std::optional<double> free = free_space_for(output); free && size.bytes > *free)
    std::fprintf(out, "warning: the output (%s%s) exceeds the free space for %s (%s)\n",
                 size.exact ? "" : "about ", format_bytes(size.bytes).c_str(), output.c_str(),
                 format_bytes(*free).c_str());
}

}  // namespace

int run_refine(const RefineCommand& command, std::FILE* out) {
  SpecOptions spec_options;
  spec_options.levels = command.levels;
  spec_options.allow_non_affine = command.allow_non_affine;
  const Job job = parse_spec_file(command.spec, spec_options);
  const Format format = choose_format(command.output, command.format);
  if (command.all_levels && format != Format::Csv)
    throw InputError(std::string("--all-levels: only CSV output holds every level, not ") +
                     format_name(format));
  if (command.indexed) {
    if (!job.visit([](const auto& f) { return f.kIndexedMesh; }))
      throw InputError("--indexed: an indexed mesh is for fractals and Bezier pieces, not curves");
    if (format != Format::Ply)
      throw InputError(std::string("--indexed: writes PLY meshes only, not ") +
                       format_name(format));
  }
  // Before anything runs: no output may replace an input, and float32 takes only what it holds.
  check_not_an_input(output_paths(command.output, format, job), job.inputs);
  const EngineSettings& engine = command.engine;
  if (engine.precision == Precision::F32) check_float32_inputs(job);
  const MemoryLimit limit = resolve_memory_limit(engine.memory_limit);
  // SVG, OBJ and --all-levels hold the whole result; the other formats stream it within the
  // memory limit, and the engine says up front when a job cannot fit even in chunks.
  const bool streamed = !command.all_levels && !command.indexed && streams(format);
  if (!streamed)
    check_size(job, engine.precision, engine.backend, command.all_levels, limit.bytes,
               limit.source);

  RefineOptions options;
  options.levels = job.levels;
  options.precision = engine.precision;
  options.all_levels = command.all_levels;
  options.allow_non_affine = command.allow_non_affine;
  options.memory_limit = limit.bytes;
  options.limit_covers_process = true;  // the driver and the kernels' compile count too
  if (command.dry_run) {
    Refiner refiner = make_refiner(engine);
    options.max_chunk_points = command.chunk_points.value_or(default_chunk_points(refiner));
    // A job written whole is planned whole (all_levels plans it so; the device holds every
    // level either way).
    RefineOptions planned = options;
    planned.all_levels = planned.all_levels || (!streamed && !command.indexed);
    planned.indexed = command.indexed;
    print_plan(out, refiner, job, planned, format, engine, command.output);
    check_validation(refiner);
    return 0;
  }
  // Before the run, so that a bad path fails early; every file of the output is a temporary
  // one until the whole output is written.
  OutputFiles output(command.output, format, job);
  Refiner refiner = make_refiner(engine);
  options.max_chunk_points = command.chunk_points.value_or(default_chunk_points(refiner));
  NumberSettings numbers;
  numbers.digits = round_trip_digits(engine.precision);
  numbers.precision = engine.precision;
  // f32 from the CPU reference: its doubles rounded to float32, as the user asked.
  const bool round = engine.backend == Backend::Cpu && engine.precision == Precision::F32;
  if (streamed) {
    const std::unique_ptr<ResultWriter> writer = make_result_writer(output, format, job, numbers);
    Progress progress(stderr, Progress::wanted(command.quiet, command.output == "-"),
                      command.host.progress_after_s);
    ProgressSink sink(*writer, progress);
    Float32Rounding rounding(sink);
    stream_job(refiner, job, options, round ? static_cast<ResultSink&>(rounding) : sink);
    writer->finish();
    progress.finish();
  } else if (command.indexed) {
    IndexedPieces mesh = indexed_job(refiner, job, options);
    if (round) round_to_float32(mesh.coords);
    write_ply_indexed(output.stream(0), mesh, numbers.precision, output.label(0),
                      job.as<PieceJob>().piece);
  } else {
    JobResult result = run_job(refiner, job, options);
    if (round) round_to_float32(result);
    write_result(output, format, job, result, numbers, command.all_levels);
  }
  check_validation(refiner);
  output.commit();
  return 0;
}

}  // namespace subdiv::host
