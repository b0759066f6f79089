// The reference's outer loop, for every family: level after level from the input, keeping each
// (the input first) or only the last.
#pragma once

#include <utility>
#include <vector>

namespace subdiv::reference {

// `next(previous)` makes a level from the one before.
template <typename Batch, typename Next>
std::vector<Batch> refine_levels(const Batch& input, int levels, bool all_levels, Next next) {
  std::vector<Batch> result;
  result.push_back(input);
  for (int l = 0; l < levels; ++l) {
    Batch level = next(result.back());
    if (all_levels)
      result.push_back(std::move(level));
    else
      result.back() = std::move(level);
  }
  return result;
}

}  // namespace subdiv::reference
