// The command line's texts beside its options (cli.cpp): the spec format in brief
// (`subdiv help spec`), and the name a mistyped command or option was most likely meant to be.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace subdiv::host {

// `subdiv help spec`: the fields of a spec and the schemes, in brief (README.md, "Specs").
std::string spec_help();

// The fewest insertions, deletions, substitutions and swaps of two neighbours from a to b (the
// optimal string alignment distance: "dmeo" is 1 from "demo").
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate `word` is most likely a typo of: the nearest within 2 edits (and fewer than half
// the letters of the longer of the two), else the only one it begins; empty when none is close.
std::string nearest(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace subdiv::host
