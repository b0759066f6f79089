// A file a job reads, named as messages name it, so that no output can ever replace it.
#pragma once

#include <filesystem>
#include <string>

namespace subdiv::host {

struct InputFile {
  std::string what;  // "the spec", "curves[2].points_file", "batch.offsets"
  std::filesystem::path path;
};

}  // namespace subdiv::host
