// What the parts of test_plan (test_plan.<topic>.cpp, one executable) share.
#pragma once

#include <cstdint>

#include "plan.hpp"

namespace subdiv::test {

inline PlanLimits small_limits(std::uint64_t binding, std::uint32_t groups) {
  PlanLimits limits;
  limits.max_binding_bytes = binding;
  limits.max_groups = groups;
  limits.local_size = 64;
  limits.binding_alignment = 32;
  return limits;
}

}  // namespace subdiv::test
