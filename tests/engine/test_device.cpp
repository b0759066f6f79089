// Device selection (the builder's choice and its reasons), error text, device listing.
#include <gtest/gtest.h>

#include <cstdlib>

#include "subdiv/device.hpp"
#include "subdiv/error.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

DeviceInfo fake(int index, std::string name, std::string type, bool float64) {
  DeviceInfo d;
  d.index = index;
  d.name = std::move(name);
  d.type = std::move(type);
  d.float64 = float64;
  d.compute = true;
  return d;
}

const std::vector<DeviceInfo> kDevices = {
    fake(0, "llvmpipe (LLVM 15.0.6, 256 bits)", "cpu", true),
    fake(1, "Intel(R) UHD Graphics 620", "integrated", false),
    fake(2, "NVIDIA GeForce RTX 4090", "discrete", true),
};

TEST(DeviceSelection, PrefersDiscreteThenIntegratedThenCpu) {
  ::unsetenv("SUBDIV_DEVICE");
  const DeviceSelection all = DeviceSelector().choose(kDevices);
  ASSERT_TRUE(all.chosen);
  EXPECT_EQ(all.chosen->index, 2);
  const DeviceSelection no_discrete = DeviceSelector().choose({kDevices[0], kDevices[1]});
  EXPECT_EQ(no_discrete.chosen->index, 1);
  const DeviceSelection cpu_only = DeviceSelector().choose({kDevices[0]});
  EXPECT_EQ(cpu_only.chosen->index, 0);
}

TEST(DeviceSelection, ByIndexAndByNameSubstring) {
  ::unsetenv("SUBDIV_DEVICE");
  EXPECT_EQ(DeviceSelector().prefer("1").choose(kDevices).chosen->index, 1);
  EXPECT_EQ(DeviceSelector().prefer("LLVMPIPE").choose(kDevices).chosen->index, 0);
  ::setenv("SUBDIV_DEVICE", "uhd", 1);
  EXPECT_EQ(DeviceSelector().choose(kDevices).chosen->index, 1);
  EXPECT_EQ(DeviceSelector().prefer("0").choose(kDevices).chosen->index, 0);  // flag beats env
  ::unsetenv("SUBDIV_DEVICE");
}

TEST(DeviceSelection, RejectionsCarryTheirReasons) {
  ::unsetenv("SUBDIV_DEVICE");
  const DeviceSelection s = DeviceSelector().prefer("intel").require_float64().choose(kDevices);
  EXPECT_FALSE(s.chosen);
  ASSERT_EQ(s.rejected.size(), 3u);
  EXPECT_EQ(s.rejected[0].reason, "name does not contain 'intel'");
  EXPECT_EQ(s.rejected[1].reason, "no shaderFloat64");
  EXPECT_EQ(s.explain(),
            "no suitable Vulkan device: 0 'llvmpipe (LLVM 15.0.6, 256 bits)' (name does not "
            "contain 'intel'); 1 'Intel(R) UHD Graphics 620' (no shaderFloat64); 2 'NVIDIA "
            "GeForce RTX 4090' (name does not contain 'intel')");
  const DeviceSelection missing = DeviceSelector().prefer("7").choose(kDevices);
  EXPECT_FALSE(missing.chosen);
  EXPECT_EQ(missing.rejected[0].reason, "not device 7");
}

TEST(VulkanErrorText, NamesTheCallTheLocationAndTheResult) {
  const VulkanError e("vkAllocateMemory(device, &info, nullptr, &memory)", "buffers.cpp", 42, -2);
  EXPECT_STREQ(e.what(),
               "vkAllocateMemory(device, &info, nullptr, &memory) failed with "
               "VK_ERROR_OUT_OF_DEVICE_MEMORY (buffers.cpp:42)");
  EXPECT_EQ(e.result(), -2);
  EXPECT_EQ(e.kind(), ErrorKind::Device);
}

// On this machine and in CI the lavapipe driver is installed: listing must find it.
TEST(DeviceList, FindsAVulkanDeviceWithItsLimits) {
  const std::vector<DeviceInfo> devices = list_devices();
  ASSERT_FALSE(devices.empty());
  for (const DeviceInfo& d : devices) {
    std::printf("[ device   ] %d: %s, %s, %s\n", d.index, d.name.c_str(), d.type.c_str(),
                d.driver.c_str());
    EXPECT_GT(d.max_storage_buffer_range, 0u);
    EXPECT_GT(d.max_workgroup_count_x, 0u);
    EXPECT_GT(d.subgroup_size, 0u);
    EXPECT_GT(d.device_memory, 0u);
  }
}

}  // namespace
}  // namespace subdiv::test

namespace subdiv::test {
namespace {

// The pipeline cache is written when a Refiner ends and read by the next one, per device.
TEST(PipelineCache, IsKeptAcrossRefinersInItsFolder) {
  const std::filesystem::path dir = temp_dir() / "cache";
  RefinerOptions options;
  options.validation = true;
  options.pipeline_cache_dir = dir.string();
  CurveBatch curve;
  curve.add_curve(std::vector<double>{0, 0, 1, 0, 1, 1, 0, 1}, true);
  RefineOptions job;
  job.levels = 2;
  std::vector<double> first;
  {
    Refiner refiner(options);
    first = refiner.refine(MaskScheme::bspline(2), curve, job).last().coords;
    EXPECT_EQ(refiner.validation_report().errors, 0);
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) files.push_back(entry.path());
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].extension(), ".bin");
  EXPECT_EQ(files[0].filename().string().rfind("pipelines-", 0), 0u) << files[0];
  EXPECT_GE(std::filesystem::file_size(files[0]), 32u);  // at least the cache header

  Refiner again(options);  // loads the file
  EXPECT_EQ(again.refine(MaskScheme::bspline(2), curve, job).last().coords, first);
  const ValidationReport report = again.validation_report();
  EXPECT_EQ(report.errors + report.warnings, 0)
      << (report.messages.empty() ? "" : report.messages[0]);
}

}  // namespace
}  // namespace subdiv::test
