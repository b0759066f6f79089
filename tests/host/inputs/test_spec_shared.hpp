// What the parts of test_spec (test_spec.<topic>.cpp, one executable) share.
#pragma once

#include <string>

#include "inputs/job.hpp"
#include "inputs/spec.hpp"
#include "subdiv/error.hpp"
#include "test_support.hpp"

namespace subdiv::host::spec_test {

inline Job parse(const std::string& text, const SpecOptions& options = {}) {
  return parse_spec_text(text, "spec.json", subdiv::test::temp_dir(), options);
}

// The message of the InputError that parsing `text` throws ("" if none is thrown).
inline std::string error_of(const std::string& text, const SpecOptions& options = {}) {
  try {
    parse(text, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

inline const char* const kCurve = R"("curves": [{"points": [[0,0],[1,2],[3,1],[4,4]]}])";

inline std::string curve_spec(const std::string& scheme, const std::string& rest = kCurve) {
  return R"({"scheme": )" + scheme + R"(, "levels": 2, )" + rest + "}";
}

inline std::string ifs_spec(const std::string& scheme,
                            const std::string& pieces = R"([[[0,0],[1,0],[0,1]]])") {
  return R"({"scheme": )" + scheme + R"(, "levels": 3, "pieces": )" + pieces + "}";
}

}  // namespace subdiv::host::spec_test
