// libFuzzer harness: the spec parser (JSON, schemes, levels, inline points and pieces). Data
// files named by a spec are looked up in tests/fuzz/data, which holds one of each kind. A bad
// spec must end in InputError (exit 2 in the CLI); anything else (another exception, a crash, a
// sanitizer report, a hang) is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "inputs/spec.hpp"
#include "subdiv/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    subdiv::host::parse_spec_text(text, "spec.json", SUBDIV_FUZZ_DATA_DIR);
  } catch (const subdiv::InputError&) {
  }
  return 0;
}
