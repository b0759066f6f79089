// A spec's "scheme" field read into the engine's schemes; every error names the field.
#pragma once

#include <string>

#include "inputs/json_field.hpp"
#include "inputs/spec.hpp"
#include "subdiv/scheme.hpp"

namespace subdiv::host {

// bspline (degree), chaikin, four-point, mask (mask, denominator); `type` is the scheme's type.
MaskScheme parse_mask_scheme(const Field& scheme, const std::string& type,
                             const SpecOptions& options);
// ifs: maps + denominator, stacked {rows, maps} + denominator, or preset + form.
IfsScheme parse_ifs_scheme(const Field& scheme, const SpecOptions& options);
// bezier: degree and split.
IfsScheme parse_bezier_scheme(const Field& scheme);

}  // namespace subdiv::host
