// Output formats, chosen by --format or by the output file's extension.
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include "job.hpp"

namespace subdiv::host {

enum class Format { Csv, Svg, Obj };

// --format wins; otherwise .csv / .svg / .obj (any case); "-" (stdout) is CSV.
// Throws InputError for an unknown extension or format name.
Format choose_format(const std::string& output, const std::optional<std::string>& format);

const char* format_name(Format format);

// Writes the result in the format. `digits` is the round-trip precision of the numbers.
void write_result(std::FILE* out, Format format, const Job& job, const JobResult& result,
                  int digits, bool all_levels);

}  // namespace subdiv::host
