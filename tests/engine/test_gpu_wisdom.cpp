// Wisdom: tune() measures the kernel variants the device has and keeps the fastest beside the
// pipeline cache; a Refiner made there takes it (SUBDIV_TUNE=0 ignores it), wisdom kept for
// another device or host is none, and the variant chosen computes the same bits as the defaults.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "subdiv/tune.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

using ::testing::HasSubstr;

RefinerOptions validated_in(const std::filesystem::path& cache) {
  RefinerOptions options;
  options.validation = true;
  options.pipeline_cache_dir = cache.string();
  return options;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(Wisdom, TuneKeepsTheFastestVariantAndARefinerTakesIt) {
  const std::filesystem::path cache = temp_dir() / "cache";
  const TuneResult result = tune(validated_in(cache));
  ASSERT_FALSE(result.variants.empty());
  EXPECT_EQ(result.variants.front().name, "vec4");  // every device has it
  for (const TuneResult::Variant& v : result.variants) {
    EXPECT_GT(v.mask_ms, 0) << v.name;
    EXPECT_GT(v.ifs_ms, 0) << v.name;
  }
  // The chosen one has the least time over both jobs.
  double best = 1e300;
  std::string fastest;
  for (const TuneResult::Variant& v : result.variants)
    if (v.mask_ms + v.ifs_ms < best) {
      best = v.mask_ms + v.ifs_ms;
      fastest = v.name;
    }
  EXPECT_EQ(result.chosen, fastest);
  ASSERT_TRUE(std::filesystem::exists(result.wisdom_file)) << result.wisdom_file;
  EXPECT_THAT(read_file(result.wisdom_file), HasSubstr("device = " + result.device));
  // The thresholds: what a compile costs over what it saves a point, kept with the variants.
  for (const TuneResult::Threshold& t : {result.unroll, result.fuse}) {
    EXPECT_GE(t.compile_ms, 0);
    EXPECT_GE(t.from, 4096u);
  }
  EXPECT_THAT(read_file(result.wisdom_file),
              HasSubstr("unroll_from = " + std::to_string(result.unroll.from)));
  EXPECT_THAT(read_file(result.wisdom_file),
              HasSubstr("fuse_masks_from = " + std::to_string(result.fuse.from)));

  const Refiner tuned(validated_in(cache));
  EXPECT_THAT(tuned.kernel_policy(), HasSubstr("(wisdom " + result.wisdom_file));
  {
    const ScopedEnv off("SUBDIV_TUNE", "0");
    const Refiner untuned(validated_in(cache));
    EXPECT_THAT(untuned.kernel_policy(), HasSubstr("(built-in defaults)"));
  }
  const Refiner elsewhere(validated_in(temp_dir() / "empty"));
  EXPECT_THAT(elsewhere.kernel_policy(), HasSubstr("(built-in defaults)"));
  EXPECT_EQ(tuned.validation_report().errors, 0);
}

TEST(Wisdom, WisdomOfAnotherDeviceIsNone) {
  const std::filesystem::path cache = temp_dir() / "cache";
  const TuneResult result = tune(validated_in(cache));
  std::string text = read_file(result.wisdom_file);
  const std::size_t at = text.find("device = ");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 9, "another ");
  std::ofstream(result.wisdom_file) << text;
  const Refiner refiner(validated_in(cache));
  EXPECT_THAT(refiner.kernel_policy(), HasSubstr("(built-in defaults)"));
}

TEST(Wisdom, TheChosenVariantComputesTheDefaultsBits) {
  const std::uint64_t seed = fresh_seed();
  SCOPED_TRACE(seed_note(seed));
  std::mt19937_64 rng(seed);
  const CurveBatch input = random_curves(rng, 2, 7, 5, 300, 0.5, 0.0, 10.0);
  RefineOptions options;
  options.levels = 3;
  const std::filesystem::path cache = temp_dir() / "cache";
  tune(validated_in(cache));
  Refiner tuned(validated_in(cache));
  Refiner defaults(validated_in(temp_dir() / "empty"));
  EXPECT_EQ(tuned.refine(MaskScheme::bspline(3), input, options).last().coords,
            defaults.refine(MaskScheme::bspline(3), input, options).last().coords);
}

TEST(Wisdom, TheCliTunesAndSaysWhatItKept) {
  const std::filesystem::path home = temp_dir();
  const CliResult r = run_cli({"tune"}, {}, {"XDG_CACHE_HOME=" + home.string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("variant"));
  EXPECT_THAT(r.out, HasSubstr("fastest"));
  EXPECT_THAT(r.out, HasSubstr("unrolled mask kernel: compiling "));
  EXPECT_THAT(r.out, HasSubstr("kept: " + (home / "subdiv").string() + "/wisdom-"));
}

}  // namespace
}  // namespace subdiv::test
