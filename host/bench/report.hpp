// subdiv bench's report: the header and the ceilings, one table row per case as it finishes,
// the notes and the tally after the table, and the same numbers as JSON (--json).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "bench/host_ceilings.hpp"
#include "bench/timing.hpp"
#include "commands/commands.hpp"
#include "subdiv/device.hpp"

namespace subdiv::host {

// The first lines: the device, the build and the host.
void print_title(std::FILE* out, const BenchCommand& command, const DeviceInfo& device,
                 const HostProcessor& processor);
// The ceilings, and the best copy shader (the bar).
void print_ceilings(std::FILE* out, const BenchCommand& command, const Ceilings& ceilings);

// The table of cases: titles first, then a row per case.
class CaseTable {
 public:
  explicit CaseTable(const std::vector<const BenchCase*>& cases);
  void print_titles(std::FILE* out) const;
  void print(std::FILE* out, const CaseResult& r) const;

 private:
  int name_width_ = 4;
};

struct Tally {
  int failed = 0;  // verification failed
  int errors = 0;  // the device failed
};
Tally tally(const std::vector<CaseResult>& results);

// After the table: what the columns mean, why cases did not run, which samples were checked,
// and the counts.
void print_notes(std::FILE* out, const BenchCommand& command, const Ceilings& ceilings,
                 const std::vector<CaseResult>& results, double total_s);

// The whole run as a JSON document.
std::string report_json(const BenchCommand& command, const DeviceInfo& device,
                        const HostProcessor& processor, const Ceilings& ceilings,
                        const std::vector<CaseResult>& results, double total_s);

}  // namespace subdiv::host
