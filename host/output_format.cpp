#include "output_format.hpp"

#include <cctype>
#include <filesystem>

#include "csv_writer.hpp"
#include "obj_writer.hpp"
#include "subdiv/error.hpp"
#include "svg_writer.hpp"

namespace subdiv::host {

namespace {

std::optional<Format> parse_format(std::string name) {
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (name == "csv") return Format::Csv;
  if (name == "svg") return Format::Svg;
  if (name == "obj") return Format::Obj;
  return std::nullopt;
}

}  // namespace

Format choose_format(const std::string& output, const std::optional<std::string>& format) {
  if (format) {
    if (const auto chosen = parse_format(*format)) return *chosen;
    throw InputError("--format: expected csv, svg or obj, got '" + *format + "'");
  }
  if (output == "-") return Format::Csv;
  std::string extension = std::filesystem::path(output).extension().string();
  if (!extension.empty()) extension.erase(0, 1);
  if (const auto chosen = parse_format(extension)) return *chosen;
  throw InputError("-o " + output + ": cannot tell the format from the extension " +
                   (extension.empty() ? std::string("(none)") : "'." + extension + "'") +
                   "; use .csv, .svg or .obj, or give --format");
}

const char* format_name(Format format) {
  switch (format) {
    case Format::Csv:
      return "csv";
    case Format::Svg:
      return "svg";
    case Format::Obj:
      return "obj";
  }
  return "?";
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
  }
}

}  // namespace subdiv::host
