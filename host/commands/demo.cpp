// subdiv demo: every examples/*.json refined on one Refiner, a CSV and an SVG of each in ./out/.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <vector>

#include "cli/host_error.hpp"
#include "commands/commands.hpp"
#include "inputs/float32_values.hpp"
#include "inputs/job.hpp"
#include "inputs/sizes.hpp"
#include "inputs/spec.hpp"
#include "outputs/number_format.hpp"
#include "outputs/output_file.hpp"
#include "outputs/output_format.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

namespace fs = std::filesystem;

bool holds_specs(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return false;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.path().extension() == ".json") return true;
  return false;
}

fs::path executable_path(const char* program) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) return self;
  return fs::absolute(program ? program : "subdiv", ec);
}

// The installed tree's share/subdiv/examples, else the source tree's examples/ above the
// program (a build tree inside the sources), else the source tree this program was built from.
fs::path find_examples(const char* program) {
  std::vector<fs::path> tried;
  const fs::path bin = executable_path(program).parent_path();
  const fs::path installed = bin / ".." / "share" / "subdiv" / "examples";
  tried.push_back(installed);
  if (holds_specs(installed)) return installed.lexically_normal();
  for (fs::path dir = bin; !dir.empty(); dir = dir.parent_path()) {
    if (holds_specs(dir / "examples") && fs::exists(dir / "host" / "main.cpp"))
      return dir / "examples";
    if (dir == dir.parent_path()) break;
  }
  const fs::path source = fs::path(SUBDIV_SOURCE_DIR) / "examples";
  tried.push_back(source);
  if (holds_specs(source)) return source;
  std::string list;
  for (const fs::path& p : tried)
    list += (list.empty() ? "" : ", ") + p.lexically_normal().string();
  throw RunTimeError("demo: no examples folder with .json specs found (looked in " + list +
                     "); give --examples DIR");
}

void write_one(const Job& job, const JobResult& result, const fs::path& path, Format format,
               int digits, std::FILE* out) {
  OutputFile file(path.string());
  write_result(file.stream(), format, job, result, digits, false);
  file.commit();
  std::fprintf(out, "wrote %s\n", path.string().c_str());
}

}  // namespace

int run_demo(const DemoCommand& command, const char* program, std::FILE* out) {
  const fs::path examples =
      command.examples.empty() ? find_examples(program) : fs::path(command.examples);
  if (!holds_specs(examples))
    throw InputError("--examples " + examples.string() + ": no .json specs in that folder");
  std::vector<fs::path> specs;
  for (const auto& entry : fs::directory_iterator(examples))
    if (entry.path().extension() == ".json") specs.push_back(entry.path());
  std::sort(specs.begin(), specs.end());

  std::error_code ec;
  fs::create_directories(command.out_dir, ec);
  if (ec || !fs::is_directory(command.out_dir))
    throw InputError("demo: cannot create the output folder " + command.out_dir + ": " +
                     ec.message());
  const EngineSettings& engine = command.engine;
  const MemoryLimit limit = resolve_memory_limit(engine.memory_limit);
  Refiner refiner = make_refiner(engine);  // one device and its pipelines for every example
  std::fprintf(out, "examples: %s\n", examples.string().c_str());
  std::fprintf(out, "device: %s\n", describe_backend(refiner).c_str());
  std::fflush(out);
  const int digits = round_trip_digits(engine.precision);
  for (const fs::path& spec : specs) {
    const Job job = parse_spec_file(spec);
    check_size(job, engine.precision, engine.backend, false, limit.bytes, limit.source);
    RefineOptions options;
    options.levels = job.levels;
    options.precision = engine.precision;
    options.memory_limit = limit.bytes;
    JobResult result = run_job(refiner, job, options);
    if (engine.backend == Backend::Cpu && engine.precision == Precision::F32)
      round_to_float32(result);
    const fs::path stem = fs::path(command.out_dir) / spec.stem();
    write_one(job, result, fs::path(stem).concat(".csv"), Format::Csv, digits, out);
    write_one(job, result, fs::path(stem).concat(".svg"), Format::Svg, digits, out);
    std::fflush(out);
  }
  check_validation(refiner);
  std::fprintf(out, "%zu examples refined on %s\n", specs.size(),
               describe_backend(refiner).c_str());
  return 0;
}

}  // namespace subdiv::host
