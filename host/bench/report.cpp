#include "bench/report.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

#include "commit.hpp"  // SUBDIV_COMMIT, generated at build time
#include "subdiv/refine.hpp"

#ifndef SUBDIV_BUILD_TYPE
#define SUBDIV_BUILD_TYPE "unknown"
#endif

namespace subdiv::host {

namespace {

using nlohmann::json;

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
          {"xvec4", 5, false},        {"xexpand", 7, false},
          {"xmemcpy", 7, false},      {"cpu ms", 9, false},
          {"speed-up", 8, false},     {"verified", 8, true}};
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
          timed ? fixed(r.ratio_expand, 2) : "-",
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
  j["ratio_to_expand_shader"] = timed ? optional_number(r.ratio_expand) : json(nullptr);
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
  j["expand_shader_gbps"] = c.best_expand.gbps;
  j["expand_shader_best"] = c.best_expand.name;
  j["copy_shader_by"] = c.best_by_gpu ? "gpu" : "wall";
  j["source_bytes"] = c.bytes;
  for (const DeviceCeiling& d : c.device) {
    j[d.name + "_gbps"] = d.gbps;
    j[d.name + "_gpu_gbps"] = d.gpu_gbps > 0 ? json(d.gpu_gbps) : json(nullptr);
  }
  return j;
}

}  // namespace

void print_title(std::FILE* out, const BenchCommand& command, const DeviceInfo& device,
                 const HostProcessor& processor) {
  std::fprintf(out, "subdiv bench%s: %s [%s, %s], %s build, commit %s\n",
               command.quick ? " --quick" : "", device.name.c_str(), device.type.c_str(),
               device.driver.c_str(), SUBDIV_BUILD_TYPE, SUBDIV_COMMIT);
  std::fprintf(out, "host: %s\n", to_string(processor).c_str());
  std::fflush(out);
}

void print_ceilings(std::FILE* out, const BenchCommand& command, const Ceilings& ceilings) {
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
  std::fprintf(out, "  best copy shader: %s, %.2f GB/s by %s time (of vec4s: %s, %.2f)\n",
               ceilings.best.name.c_str(), ceilings.best.gbps,
               ceilings.best_by_gpu ? "GPU" : "wall", ceilings.best_vec4.name.c_str(),
               ceilings.best_vec4.gbps);
  if (ceilings.best.gbps > 0)
    std::fprintf(out, "  best 1:2 expand shader: %s, %.2f GB/s, %.2f of the best copy\n\n",
                 ceilings.best_expand.name.c_str(), ceilings.best_expand.gbps,
                 ceilings.best_expand.gbps / ceilings.best.gbps);
  else
    std::fprintf(out, "\n");
}

CaseTable::CaseTable(const std::vector<const BenchCase*>& cases) {
  for (const BenchCase* c : cases)
    name_width_ = std::max(name_width_, static_cast<int>(c->name.size()));
}

void CaseTable::print_titles(std::FILE* out) const {
  const std::vector<Column> cols = columns(name_width_);
  std::vector<std::string> titles;
  for (const Column& col : cols) titles.push_back(col.title);
  print_row(out, cols, titles);
}

void CaseTable::print(std::FILE* out, const CaseResult& r) const {
  print_row(out, columns(name_width_), row_cells(r));
}

Tally tally(const std::vector<CaseResult>& results) {
  Tally t;
  for (const CaseResult& r : results) {
    if (r.status == "failed") ++t.failed;
    if (r.status == "error") ++t.errors;
  }
  return t;
}

void print_notes(std::FILE* out, const BenchCommand& command, const Ceilings& ceilings,
                 const std::vector<CaseResult>& results, double total_s) {
  std::fprintf(
      out,
      "\nwall: submit to fence (latency: the Refiner::refine call; cli: process start to "
      "exit), median of %d runs after a warm-up (cases a target compares, the four maps' "
      "forms and the batch with its long curve, take turns run by run); Mpts/s and GB/s from "
      "the median GPU time where there are timestamps, else wall; GB/s counts the logical "
      "bytes every level reads and writes; bar: GB/s of the best copy shader of the sweep "
      "(%s, of any access: vec4, 64-bit words, texels in, dvec4, dvec4 texels in), run in turn "
      "with the case's runs; xcopy: to the bar (%s time); xvec4: to the sweep's best that "
      "moves vec4s as four floats; xexpand: to the sweep's best 1:2 expand shader, the "
      "shape of a level (it reads half what it writes); xmemcpy: to "
      "memcpy on %u threads; cpu ms: the double-precision CPU reference, one run of the "
      "whole job (~: estimated from 1/16 of the job, sampled cases); speed-up: cpu ms / wall ms; "
      "full: every output point checked against the reference within "
      "subdiv::tolerance.\n",
      command.runs, ceilings.best.name.c_str(), ceilings.best_by_gpu ? "GPU" : "wall",
      ceilings.host.threads);
  int sampled = 0;
  for (const CaseResult& r : results) {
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
      tally(results).failed,
      static_cast<int>(std::count_if(results.begin(), results.end(), [](const CaseResult& r) {
        return r.status == "skipped" || r.status == "error";
      })));
}

std::string report_json(const BenchCommand& command, const DeviceInfo& device,
                        const HostProcessor& processor, const Ceilings& ceilings,
                        const std::vector<CaseResult>& results, double total_s) {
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
  return j.dump(2) + "\n";
}

}  // namespace subdiv::host
