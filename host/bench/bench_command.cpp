// subdiv bench: the machine's ceilings, then every case prepared once, checked against the CPU
// reference, and timed; one table, and optionally the same numbers as JSON.
#include <fnmatch.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "bench/cases.hpp"
#include "bench/host_ceilings.hpp"
#include "bench/report.hpp"
#include "bench/timing.hpp"
#include "bench/verification.hpp"
#include "cli/host_error.hpp"
#include "commands/commands.hpp"
#include "outputs/output_file.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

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
  const BenchClock::time_point start = BenchClock::now();
  const HostProcessor processor = describe_host_processor();
  print_title(out, command, device, processor);
  // The variants every case runs, and whether wisdom chose them (subdiv tune).
  std::fprintf(out, "kernels: %s\n", refiner.kernel_policy().c_str());

  const Ceilings ceilings = measure_ceilings(refiner, command.quick, command.runs);
  print_ceilings(out, command, ceilings);

  // The bar, held for the whole run: it takes turns with every family's runs (run_cases). Only
  // mask and IFS cases have a ratio to it.
  std::optional<PreparedJob> bar;
  const bool any_ratio = std::any_of(cases.begin(), cases.end(), [](const BenchCase* c) {
    return c->kind == CaseKind::Mask || c->kind == CaseKind::Ifs;
  });
  if (any_ratio && !ceilings.best.name.empty())
    bar.emplace(refiner.prepare_ceiling(ceilings.best.name, ceilings.bytes));

  const CaseTable table(cases);
  table.print_titles(out);

  std::vector<CaseResult> results;
  for (std::size_t first = 0; first < cases.size();) {
    // The case and the ones right after it of its family, timed together.
    std::size_t last = first + 1;
    while (last < cases.size() && !cases[first]->family.empty() &&
           cases[last]->family == cases[first]->family)
      ++last;
    run_cases(refiner, cases, first, last, command, ceilings, bar, mode, results);
    for (std::size_t k = results.size() - (last - first); k < results.size(); ++k)
      table.print(out, results[k]);
    first = last;
  }
  const double total_s = ms_since(start) / 1000;
  print_notes(out, command, ceilings, results, total_s);

  if (json_file) {
    const std::string text = report_json(command, device, processor, ceilings, results, total_s);
    std::fwrite(text.data(), 1, text.size(), json_file->stream());
    json_file->commit();
  }
  check_validation(refiner);
  const Tally t = tally(results);
  if (t.failed > 0) return exit_code::over_tolerance;
  if (t.errors > 0) return exit_code::runtime_failure;
  return 0;
}

}  // namespace subdiv::host
