// The size of a job's output in its format, before it runs (for --dry-run), and the free space
// where it would go.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "inputs/job.hpp"
#include "outputs/output_format.hpp"

namespace subdiv::host {

struct OutputEstimate {
  double bytes = 0;    // every file of the output together (a double: it may pass 2^64)
  bool exact = false;  // binary formats: their bytes are known; text ones are estimated
  std::string basis;   // how the text's size was estimated, for --dry-run
};

// The text formats count each number as `digits` significant digits plus 3 characters (a
// sign, a point, a leading 0 or an exponent: "%.9g" of a coordinate takes 10 to 15), and the
// indices, separators and markup exactly or by the writers' layout; OBJ as if no point were
// shared. Round numbers (dyadic fractions, integers) print shorter and OBJ shares equal
// points, so a text output can be smaller than this, down to about half. `scalar_bytes`: of
// the binary formats' numbers (4 for float32, 8 for float64).
OutputEstimate estimate_output(const Job& job, Format format, int digits, int scalar_bytes,
                               bool all_levels, bool indexed);

// The bytes free to an unprivileged user in the folder a file at `path` goes to (statvfs);
// nothing for stdout ("-") or a target that is not a regular file (a device, a FIFO: the
// output does not take room in a filesystem), or when the folder cannot be asked.
std::optional<double> free_space_for(const std::string& path);

}  // namespace subdiv::host
