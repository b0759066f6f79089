#include "cli/cli.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <map>
#include <new>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli_text.hpp"
#include "cli/host_error.hpp"
#include "cli/host_settings.hpp"
#include "cli/library_words.hpp"
#include "commands/commands.hpp"
#include "commit.hpp"  // SUBDIV_COMMIT, generated at build time
#include "inputs/json_field.hpp"
#include "outputs/output_file.hpp"
#include "subdiv/device.hpp"
#include "subdiv/error.hpp"
#include "subdiv/refine.hpp"

namespace subdiv::host {

namespace {

int report(const std::string& message, int code) {
  std::fprintf(stderr, "subdiv: error: %s\n", one_line(message).c_str());
  return code;
}

// --backend, --precision, --device and --memory-limit, bound to `settings`.
void add_engine_options(CLI::App* command, EngineSettings& settings, std::string& backend,
                        std::string& precision, bool with_backend) {
  if (with_backend)
    command->add_option("--backend", backend, "vulkan (default) or cpu (the double reference)")
        ->check(CLI::IsMember({"vulkan", "cpu"}));
  command
      ->add_option("--precision", precision,
                   "f32 or f64 (needs shaderFloat64 on Vulkan); default f32 on Vulkan, f64 "
                   "on the CPU reference (f32 there rounds its results to float32)")
      ->check(CLI::IsMember({"f32", "f64"}));
  command->add_option("--device", settings.device,
                      "device index or name substring (default: SUBDIV_DEVICE, else discrete, "
                      "integrated, virtual, CPU)");
  command->add_option("--memory-limit", settings.memory_limit,
                      "the most a job may hold, e.g. 512M or 2G (powers of 1024; default half "
                      "the RAM)");
}

void apply_engine_names(EngineSettings& settings, const std::string& backend,
                        const std::string& precision) {
  settings.backend = backend == "cpu" ? Backend::Cpu : Backend::Vulkan;
  // Unset, the precision is the backend's own: float32 on Vulkan, the reference's double on CPU.
  const bool f64 = precision.empty() ? settings.backend == Backend::Cpu : precision == "f64";
  settings.precision = f64 ? Precision::F64 : Precision::F32;
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i)
    text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return text;
}

// After a parse error: the command or long option argv names that does not exist, and the one
// meant, if close. (CLI11 reports the first missing requirement instead, "A subcommand is
// required" for `subdiv refin`.) The program's own options (--help, --version) take no values.
std::optional<std::string> typo(const CLI::App& app, int argc, char** argv) {
  int i = 1;
  for (; i < argc && argv[i][0] == '-'; ++i) {
    const std::string arg = argv[i];
    if (!arg.starts_with("--") || arg == "--help" || arg == "--version") continue;
    const std::string guess = nearest(arg.substr(2), {"help", "version"});
    return "unknown option '" + arg + "'; " +
           (guess.empty() ? "see subdiv --help" : "did you mean '--" + guess + "'?");
  }
  if (i >= argc) return std::nullopt;
  const std::string name = argv[i];
  std::vector<std::string> commands;
  const CLI::App* command = nullptr;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    commands.push_back(sub->get_name());
    if (sub->get_name() == name) command = sub;
  }
  if (!command) {
    const std::string guess = nearest(name, commands);
    return "unknown command '" + name + "'; " +
           (guess.empty() ? "expected " + joined(commands) + " (see subdiv --help)"
                          : "did you mean '" + guess + "'?");
  }
  for (++i; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (!arg.starts_with("--")) continue;
    const std::size_t equals = arg.find('=');
    const std::string option = arg.substr(2, equals == std::string::npos ? equals : equals - 2);
    std::vector<std::string> options;
    const CLI::Option* found = nullptr;
    for (const CLI::Option* o : command->get_options())
      for (const std::string& long_name : o->get_lnames()) {
        options.push_back(long_name);
        if (long_name == option) found = o;
      }
    if (!found) {
      const std::string guess = nearest(option, options);
      return "unknown option '--" + option + "' for subdiv " + name + "; " +
             (guess.empty() ? "see subdiv help " + name : "did you mean '--" + guess + "'?");
    }
    if (found->get_type_size_max() > 0 && equals == std::string::npos) ++i;  // its value
  }
  return std::nullopt;
}

// `subdiv help [TOPIC]`: the program's help, a command's, or the spec format's.
int print_help(const CLI::App& app, const std::string& topic) {
  if (topic.empty()) {
    // Not app.help(): with `help` parsed, that would show the help command's own help.
    std::fputs(
        app.get_formatter()->make_help(&app, app.get_name(), CLI::AppFormatMode::Normal).c_str(),
        stdout);
    return 0;
  }
  if (topic == "spec") {
    std::fputs(spec_help().c_str(), stdout);
    return 0;
  }
  std::vector<std::string> topics;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == topic) {
      std::fputs(sub->help(app.get_name()).c_str(), stdout);
      return 0;
    }
    topics.push_back(sub->get_name());
  }
  topics.emplace_back("spec");
  const std::string guess = nearest(topic, topics);
  return report(
      "unknown help topic '" + topic + "'; " +
          (guess.empty() ? "expected " + joined(topics) : "did you mean '" + guess + "'?"),
      exit_code::bad_input);
}

}  // namespace

int run_cli(int argc, char** argv) {
  // The CLI's own environment variables, read once here and passed down (docs/settings.md).
  const HostSettings settings = HostSettings::from_environment();
  use_named_temporary_files(settings.named_temp);
  install_signal_handlers();

  CLI::App app{
      "subdiv: refine curves and fractals by subdivision on Vulkan compute shaders, "
      "with a double-precision CPU reference.",
      "subdiv"};
  app.set_version_flag("--version",
                       std::string("subdiv ") + subdiv::version() + " (commit " SUBDIV_COMMIT ")");
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 ok, 1 check found an error over tolerance, 2 bad input or usage, 3 device "
      "or run-time failure, 130/143 interrupted by SIGINT/SIGTERM. The spec format: subdiv "
      "help spec.");

  RefineCommand refine;
  refine.host = settings;
  std::string refine_backend = "vulkan", refine_precision, refine_format;
  int refine_levels = 0;
  CLI::App* refine_app =
      app.add_subcommand("refine", "refine a JSON spec and write CSV, SVG, OBJ, NPY, PLY or raw");
  refine_app->add_option("spec", refine.spec, "the JSON spec (subdiv help spec)")->required();
  refine_app->footer("The spec format and the schemes: subdiv help spec.");
  refine_app
      ->add_option("-o,--output", refine.output,
                   "output file (.csv, .svg, .obj; .npy, .ply, .raw in the job's precision, "
                   ".npy curves with out.offsets.npy, .raw with out.raw.json) or - for CSV on "
                   "stdout")
      ->required();
  CLI::Option* refine_levels_option =
      refine_app->add_option("--levels", refine_levels, "levels (overrides the spec's \"levels\")");
  CLI::Option* refine_format_option = refine_app->add_option(
      "--format", refine_format,
      "csv, svg, obj, npy, ply or raw (default: from the output's extension)");
  refine_format_option->check(CLI::IsMember({"csv", "svg", "obj", "npy", "ply", "raw"}));
  refine_app->add_flag("--allow-non-affine", refine.allow_non_affine,
                       "accept masks and maps that do not reproduce constants");
  refine_app->add_flag("--all-levels", refine.all_levels,
                       "write every level, the input first (CSV, with a leading level column)");
  refine_app->add_flag("--dry-run", refine.dry_run,
                       "print the plan (per level the points, bytes, dispatches and chunks; the "
                       "device memory, the peak memory, the output size) without running it or "
                       "writing a file");
  refine_app
      ->add_option("--chunk-points", refine.chunk_points,
                   "the most output points one chunk of a streamed output holds (default 2^20 "
                   "on CPU devices, 2^26 on GPUs; the memory limit may make chunks smaller)")
      ->check(CLI::Range(std::uint64_t{64}, std::uint64_t{1} << 40));
  refine_app->add_flag("--indexed", refine.indexed,
                       "fractals to PLY: an indexed mesh, each parent's distinct new points "
                       "once and the pieces by index (9 points per parent instead of 12 for "
                       "the four maps with thirds)");
  refine_app->add_flag("--quiet,-q", refine.quiet,
                       "no progress line on stderr (shown only on a terminal, for jobs over "
                       "about a second)");
  add_engine_options(refine_app, refine.engine, refine_backend, refine_precision, true);

  CheckCommand check;
  std::string check_precision = "f32", unused_backend;
  int check_levels = 0;
  CLI::App* check_app = app.add_subcommand(
      "check",
      "run a spec on the CPU reference and on Vulkan; per level, the max error against "
      "the tolerance (exit 1 when over)");
  check_app->add_option("spec", check.spec, "the JSON spec (subdiv help spec)")->required();
  CLI::Option* check_levels_option =
      check_app->add_option("--levels", check_levels, "levels (overrides the spec's \"levels\")");
  check_app->add_flag("--allow-non-affine", check.allow_non_affine,
                      "accept masks and maps that do not reproduce constants");
  add_engine_options(check_app, check.engine, unused_backend, check_precision, false);

  CLI::App* devices_app =
      app.add_subcommand("devices", "list the Vulkan devices and their key limits");

  DemoCommand demo;
  std::string demo_backend = "vulkan", demo_precision;
  CLI::App* demo_app = app.add_subcommand(
      "demo", "refine every example spec; write a CSV and an SVG of each into ./out/");
  demo_app->add_option("--examples", demo.examples,
                       "folder of example specs (default: found "
                       "next to the program)");
  demo_app->add_option("--out", demo.out_dir, "output folder (default: out)");
  add_engine_options(demo_app, demo.engine, demo_backend, demo_precision, true);

  BenchCommand bench;
  CLI::App* bench_app = app.add_subcommand(
      "bench",
      "measure the machine's ceilings, then refine benchmark cases: each checked against the CPU "
      "reference, then timed; one table (and --json)");
  bench_app->add_flag("--quick", bench.quick, "a handful of smaller cases (under a minute)");
  bench_app->add_option("--case", bench.cases, "run this case (a name or a glob; repeatable)");
  bench_app->add_flag("--list", bench.list, "print the case names and exit");
  bench_app->add_option("--json", bench.json, "also write every number to this JSON file");
  bench_app->add_option("--device", bench.device,
                        "device index or name substring (default: as for refine)");
  bench_app->add_option("--runs", bench.runs, "timed runs per case after the warm-up (default 5)")
      ->check(CLI::Range(1, 1000));
  bench_app
      ->add_option("--verify", bench.verify,
                   "auto (default: every point when the CPU reference takes under ~2 s, else a "
                   "seeded sample), full or sample")
      ->check(CLI::IsMember({"auto", "full", "sample"}));

  TuneCommand tune;
  CLI::App* tune_app = app.add_subcommand(
      "tune",
      "measure which kernel variants are fastest on this device and keep them as wisdom, which "
      "later runs on the same device, driver and processor take (SUBDIV_TUNE=0 ignores it)");
  tune_app->add_option("--device", tune.device,
                       "device index or name substring (default: as for refine)");

  std::string help_topic;
  CLI::App* help_app = app.add_subcommand(
      "help",
      "this help, a command's (subdiv help refine) or the spec format's (subdiv help spec)");
  help_app->add_option("topic", help_topic, "a command, or spec");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    if (const auto message = typo(app, argc, argv)) return report(*message, exit_code::bad_input);
    return report(std::string(e.what()) + " (see subdiv --help)", exit_code::bad_input);
  }
  if (help_app->parsed()) return print_help(app, help_topic);
  // Once, before any Vulkan instance, in place of the driver's own lines.
  const bool vulkan = (refine_app->parsed() && refine_backend != "cpu") || check_app->parsed() ||
                      (demo_app->parsed() && demo_backend != "cpu") || bench_app->parsed() ||
                      devices_app->parsed() || tune_app->parsed();
  if (const std::string notice = vulkan ? driver_cache_notice() : ""; !notice.empty())
    std::fprintf(stderr, "subdiv: warning: %s\n", one_line(notice).c_str());

  try {
    if (refine_app->parsed()) {
      if (*refine_levels_option) refine.levels = refine_levels;
      if (*refine_format_option) refine.format = refine_format;
      apply_engine_names(refine.engine, refine_backend, refine_precision);
      return run_refine(refine);
    }
    if (check_app->parsed()) {
      if (*check_levels_option) check.levels = check_levels;
      apply_engine_names(check.engine, "vulkan", check_precision);
      return run_check(check, stdout);
    }
    if (demo_app->parsed()) {
      apply_engine_names(demo.engine, demo_backend, demo_precision);
      return run_demo(demo, argc > 0 ? argv[0] : nullptr, stdout);
    }
    if (bench_app->parsed()) return run_bench(bench, stdout);
    if (tune_app->parsed()) return run_tune(tune, stdout);
    return run_devices(stdout);
  } catch (const Error& e) {
    return report(in_cli_words(e.what()), exit_code_for(e.kind()));
  } catch (const std::bad_alloc&) {
    return report("out of memory", exit_code::runtime_failure);
  } catch (const std::exception& e) {
    return report(e.what(), exit_code::runtime_failure);
  }
}

}  // namespace subdiv::host
