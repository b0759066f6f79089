#include "cli/library_words.hpp"

#include <string_view>

namespace subdiv::host {

namespace {

struct Word {
  std::string_view library, cli;
};
// RefineOptions and RefinerOptions fields, and the enum values that set them.
constexpr Word kWords[] = {
    {"Precision::F32", "--precision f32"},
    {"Backend::Cpu", "--backend cpu"},
    {"allow_non_affine", "--allow-non-affine"},
    {"memory_limit", "--memory-limit"},
};

}  // namespace

std::string in_cli_words(std::string message) {
  for (const Word& word : kWords)
    for (std::size_t at = message.find(word.library); at != std::string::npos;
         at = message.find(word.library, at + word.cli.size()))
      message.replace(at, word.library.size(), word.cli);
  return message;
}

}  // namespace subdiv::host
