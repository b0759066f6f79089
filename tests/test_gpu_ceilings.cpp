// The benchmark ceilings run cleanly under validation (bindings within range, group counts
// within limits, even when those limits are lowered) and report positive throughputs.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace subdiv::test {
namespace {

TEST_F(GpuTest, CeilingsAreMeasuredWithinTheDeviceLimits) {
  const ScopedEnv range("SUBDIV_MAX_STORAGE_RANGE", "1M");
  const ScopedEnv groups("SUBDIV_MAX_WORKGROUP_COUNT", "100");
  const std::vector<DeviceCeiling> ceilings = gpu().measure_ceilings(8u << 20, 3);
  ASSERT_EQ(ceilings.size(), 8u);
  for (const DeviceCeiling& c : ceilings) {
    std::printf("[ ceiling  ] %-32s %7.2f GB/s\n", c.name.c_str(), c.gbps);
    EXPECT_GT(c.gbps, 0.0) << c.name;
  }
  EXPECT_EQ(ceilings.back().name, "copy_buffer");
}

}  // namespace
}  // namespace subdiv::test
