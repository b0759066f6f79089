// Reading a whole input file, with a one-line error that says why it could not be read.
#pragma once

#include <filesystem>
#include <string>

namespace subdiv::host {

// The file's bytes. Throws InputError "PATH: cannot read WHAT: REASON" otherwise.
std::string read_text_file(const std::filesystem::path& path, const std::string& what);

}  // namespace subdiv::host
