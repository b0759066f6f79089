// subdiv bench's checks: a case's device result against the CPU reference, in full or on a
// seeded sample, with the reference's time for the whole job (measured or estimated).
#pragma once

#include <string>

#include "subdiv/geometry.hpp"
#include "subdiv/refine.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv::host {

// Auto: every point when the reference's estimated time is short (or the sample would be half
// the job), else the sample.
enum class VerifyMode { Auto, Full, Sample };

struct Verification {
  bool ok = false;
  bool sampled = false;
  std::string method;  // "every point" or what the sample was
  double max_error = 0;
  double tolerance = 0;
  std::string failure;  // why it failed
  double cpu_ms = 0;    // the reference's time for the whole job (measured or estimated)
  bool cpu_estimated = false;
};

// `gpu`: the last level the device returned for `input` refined `levels` times.
Verification verify(const MaskScheme& scheme, const CurveBatch& input, const CurveBatch& gpu,
                    int levels, Precision precision, VerifyMode mode);
Verification verify(const IfsScheme& scheme, const PieceBatch& input, const PieceBatch& gpu,
                    int levels, Precision precision, VerifyMode mode);

}  // namespace subdiv::host
