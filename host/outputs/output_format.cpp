#include "outputs/output_format.hpp"

#include <cctype>
#include <filesystem>
#include <stdexcept>

#include "outputs/csv_writer.hpp"
#include "outputs/npy_writer.hpp"
#include "outputs/obj_writer.hpp"
#include "outputs/ply_writer.hpp"
#include "outputs/raw_writer.hpp"
#include "outputs/result_writer.hpp"
#include "outputs/svg_writer.hpp"
#include "subdiv/error.hpp"

namespace subdiv::host {

namespace {

constexpr const char* kFormatNames = "csv, svg, obj, npy, ply or raw";

std::optional<Format> parse_format(std::string name) {
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (name == "csv") return Format::Csv;
  if (name == "svg") return Format::Svg;
  if (name == "obj") return Format::Obj;
  if (name == "npy") return Format::Npy;
  if (name == "ply") return Format::Ply;
  if (name == "raw") return Format::Raw;
  return std::nullopt;
}

}  // namespace

Format choose_format(const std::string& output, const std::optional<std::string>& format) {
  if (format) {
    if (const auto chosen = parse_format(*format)) return *chosen;
    throw InputError("--format: expected " + std::string(kFormatNames) + ", got '" + *format + "'");
  }
  if (output == "-") return Format::Csv;
  std::string extension = std::filesystem::path(output).extension().string();
  if (!extension.empty()) extension.erase(0, 1);
  if (const auto chosen = parse_format(extension)) return *chosen;
  throw InputError("-o " + output + ": cannot tell the format from the extension " +
                   (extension.empty() ? std::string("(none)") : "'." + extension + "'") +
                   "; use .csv, .svg, .obj, .npy, .ply or .raw, or give --format");
}

const char* format_name(Format format) {
  switch (format) {
    case Format::Csv:
      return "csv";
    case Format::Svg:
      return "svg";
    case Format::Obj:
      return "obj";
    case Format::Npy:
      return "npy";
    case Format::Ply:
      return "ply";
    case Format::Raw:
      return "raw";
  }
  return "?";
}

std::vector<std::string> output_paths(const std::string& path, Format format, const Job& job) {
  const bool offsets = job.visit([](const auto& family) { return family.kOffsetsFile; });
  std::vector<std::string> paths{path};
  if (format == Format::Npy && offsets) {
    if (path == "-")
      throw InputError(
          "-o -: npy curves need a file name (the offsets go to a second file, "
          "out.offsets.npy)");
    paths.push_back(npy_offsets_path(path));
  } else if (format == Format::Raw) {
    if (path == "-")
      throw InputError("-o -: the raw format needs a file name (its JSON sidecar goes beside it)");
    if (offsets) paths.push_back(raw_offsets_path(path));
    paths.push_back(raw_sidecar_path(path));
  }
  return paths;
}

OutputFiles::OutputFiles(const std::string& path, Format format, const Job& job) {
  const std::vector<std::string> paths = output_paths(path, format, job);
  // Checked before anything is opened: opening a FIFO waits for its reader.
  if (paths.size() > 1 && target_kind(path) == TargetKind::Stream)
    throw InputError("-o " + path + ": " + format_name(format) + " output of " +
                     job.visit([](const auto& family) { return family.kInputs; }) + " is " +
                     std::to_string(paths.size()) + " files (" + paths[1] +
                     " beside it); a device, FIFO or socket takes only one: give a file name");
  for (const std::string& name : paths) files_.push_back(std::make_unique<OutputFile>(name));
}

std::string OutputFiles::label(std::size_t i) const {
  return files_.at(i)->is_stdout() ? std::string("stdout") : files_.at(i)->path();
}

void OutputFiles::commit() {
  std::vector<OutputFile*> order;
  for (std::size_t i = 1; i < files_.size(); ++i) order.push_back(files_[i].get());
  order.push_back(files_.front().get());  // the main file last
  OutputFile::commit_all(order);
}

void write_result(const OutputFiles& files, Format format, const Job& job, const JobResult& result,
                  const NumberSettings& numbers, bool all_levels) {
  if (all_levels && format != Format::Csv)
    throw InputError(std::string("--all-levels: only CSV output holds every level, not ") +
                     format_name(format));
  if (all_levels || !streams(format)) {
    write_result(files.stream(0), format, job, result, numbers.digits, all_levels);
    return;
  }
  // The last level through the format's streaming writer, in one part.
  const std::unique_ptr<ResultWriter> writer = make_result_writer(files, format, job, numbers);
  visit_result(job, result, [&](const auto& family, const auto& levels) {
    writer->begin(layout_of(family, levels.back()));
    writer->write(levels.back().coords);
  });
  writer->finish();
}

void write_result(std::FILE* out, Format format, const Job& job, const JobResult& result,
                  int digits, bool all_levels) {
  switch (format) {
    case Format::Csv:
      write_csv(out, job, result, digits, all_levels);
      return;
    case Format::Svg:
      write_svg(out, job, result);
      return;
    case Format::Obj:
      write_obj(out, job, result, digits);
      return;
    default:
      throw std::logic_error(std::string("write_result: ") + format_name(format) +
                             " needs OutputFiles");
  }
}

}  // namespace subdiv::host
