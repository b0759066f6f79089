// The benchmark ceilings run cleanly under validation (bindings within range, group counts
// within limits, even when those limits are lowered) and report positive throughputs, for
// every access width the device can do.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace subdiv::test {
namespace {

TEST_F(GpuTest, CeilingsAreMeasuredWithinTheDeviceLimits) {
  const ScopedEnv range("SUBDIV_MAX_STORAGE_RANGE", "1M");
  const ScopedEnv groups("SUBDIV_MAX_WORKGROUP_COUNT", "100");
  const std::vector<DeviceCeiling> ceilings = gpu().measure_ceilings(8u << 20, 3);
  // Per access: copies of 1, 4 and 16 per invocation, strided and contiguous, and the expand
  // shader; then vkCmdCopyBuffer.
  std::vector<std::string> accesses = {"vec4"};
  if (gpu().device()->int64) accesses.push_back("u64x2");
  if (gpu().device()->int64 && gpu().device()->texel_input) accesses.push_back("texel");
  if (gpu().device()->float64) accesses.push_back("dvec4");
  if (gpu().device()->float64 && gpu().device()->texel_input) accesses.push_back("dvec4_texel");
  ASSERT_EQ(ceilings.size(), 7 * accesses.size() + 1);
  for (std::size_t a = 0; a < accesses.size(); ++a) {
    EXPECT_EQ(ceilings[7 * a + 2].name, "copy_shader_4_" + accesses[a] + "_strided");
    EXPECT_EQ(ceilings[7 * a + 6].name,
              a == 0 ? std::string("expand_shader_1to2") : "expand_shader_1to2_" + accesses[a]);
    for (std::size_t i = 7 * a; i < 7 * a + 7; ++i) EXPECT_EQ(ceilings[i].access, accesses[a]);
  }
  for (const DeviceCeiling& c : ceilings) {
    std::printf("[ ceiling  ] %-32s %7.2f GB/s\n", c.name.c_str(), c.gbps);
    EXPECT_GT(c.gbps, 0.0) << c.name;
  }
  EXPECT_EQ(ceilings.back().name, "copy_buffer");
  // Bytes read + written by one run: twice the source for a copy, three times for the 1:2 expand.
  EXPECT_EQ(ceilings[2].bytes_moved, 2u * (8u << 20));
  EXPECT_EQ(ceilings[6].bytes_moved, 3u * (8u << 20));
  EXPECT_EQ(ceilings.back().bytes_moved, 2u * (8u << 20));
}

// The bar of `subdiv bench`, one ceiling shader as a job of its own, to run beside the cases.
TEST_F(GpuTest, OneCeilingShaderIsPreparedAsAJob) {
  const ScopedEnv range("SUBDIV_MAX_STORAGE_RANGE", "1M");
  const std::string name =
      gpu().device()->texel_input ? "expand_shader_1to2_texel" : "expand_shader_1to2";
  PreparedJob job = gpu().prepare_ceiling(name, (3u << 20) + 40);  // cut to whole 32 bytes
  // The source and the two-times-larger destination.
  EXPECT_EQ(job.device_bytes(), 3u * ((3u << 20) + 32));
  for (int i = 0; i < 2; ++i) {
    const RunTiming t = job.run();
    EXPECT_GT(t.wall_ms, 0.0);
    EXPECT_GT(t.gpu_ms, 0.0);  // lavapipe and the GPUs we know have timestamps
  }
  try {
    gpu().prepare_ceiling("copy_shader_3_vec4_strided", 1u << 20);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "no ceiling shader is named 'copy_shader_3_vec4_strided' on this device");
  }
}

}  // namespace
}  // namespace subdiv::test
