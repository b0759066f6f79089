// What a planner reports in place of a plan beyond its limits: why, and the bytes it would
// need. Whether a job fits, streams or how small its chunks must be is decided from these
// values; only callers that cannot go on turn one into a CapacityError.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>

#include "subdiv/error.hpp"

namespace subdiv {

struct PlanRefusal {
  std::string why;
  std::uint64_t needed = 0;
};

template <typename Plan>
using PlanOutcome = std::variant<Plan, PlanRefusal>;

// The plan, or CapacityError with the refusal's message and bytes.
template <typename Plan>
Plan plan_or_throw(PlanOutcome<Plan>&& outcome) {
  if (const auto* refusal = std::get_if<PlanRefusal>(&outcome))
    throw CapacityError(refusal->why, refusal->needed);
  return std::get<Plan>(std::move(outcome));
}

}  // namespace subdiv
