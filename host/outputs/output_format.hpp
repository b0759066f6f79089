// Output formats, chosen by --format or by the output file's extension, and the files each one
// writes: text (CSV, SVG, OBJ) and, for big data, binary in the job's precision (NumPy .npy,
// binary PLY, raw little-endian scalars with a JSON sidecar).
#pragma once

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "inputs/job.hpp"
#include "outputs/output_file.hpp"

namespace subdiv::host {

enum class Format { Csv, Svg, Obj, Npy, Ply, Raw };

// --format wins; otherwise .csv / .svg / .obj / .npy / .ply / .raw (any case); "-" (stdout) is
// CSV. Throws InputError for an unknown extension or format name.
Format choose_format(const std::string& output, const std::optional<std::string>& format);

const char* format_name(Format format);

// The files an output of the job in `format` consists of, the main one (`path`) first:
//   npy curves: path, then the offsets (npy_offsets_path: out.npy -> out.offsets.npy);
//   raw: path, the offsets for curves (raw_offsets_path: out.offsets.raw), the sidecar
//        (raw_sidecar_path: out.raw.json);
//   otherwise path alone.
// Throws InputError when the output needs more than one file and `path` is "-" (stdout).
std::vector<std::string> output_paths(const std::string& path, Format format, const Job& job);

// The files of one output, each an OutputFile (a temporary file until committed): opened before
// the run, so that a bad path fails early; committed together, the companions first and the
// main file last (OutputFile::commit_all), or, when destroyed uncommitted, none.
class OutputFiles {
 public:
  OutputFiles(const std::string& path, Format format, const Job& job);
  std::size_t size() const { return files_.size(); }
  std::FILE* stream(std::size_t i) const { return files_.at(i)->stream(); }
  // The file's name for messages ("stdout" for -).
  std::string label(std::size_t i) const;
  const std::string& path(std::size_t i) const { return files_.at(i)->path(); }
  void commit();

 private:
  std::vector<std::unique_ptr<OutputFile>> files_;
};

// How the numbers are written: `digits` significant digits in the text formats; the binary
// formats hold `precision`'s scalars (float32 or float64, as the job computed them).
struct NumberSettings {
  int digits = 17;
  Precision precision = Precision::F64;
};

// Writes the result into the output's files (streamed: nothing is copied whole). `all_levels`
// is for CSV only (InputError for any other format).
void write_result(const OutputFiles& files, Format format, const Job& job, const JobResult& result,
                  const NumberSettings& numbers, bool all_levels);

// A text format (CSV, SVG, OBJ) to one stream; std::logic_error for the binary formats.
void write_result(std::FILE* out, Format format, const Job& job, const JobResult& result,
                  int digits, bool all_levels);

}  // namespace subdiv::host
