#include "subdiv/tune.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <random>

#include "family/curves.hpp"
#include "family/pieces.hpp"
#include "family_jobs.hpp"
#include "settings.hpp"
#include "subdiv/error.hpp"
#include "vulkan/backend.hpp"
#include "vulkan/wisdom.hpp"

namespace subdiv {

namespace {

constexpr int kRuns = 7;

// The median wall time of a prepared job's runs, after one to warm up.
double median_ms(PreparedRun& run) {
  run.run();
  std::vector<double> times;
  for (int i = 0; i < kRuns; ++i) times.push_back(run.run().wall_ms);
  std::nth_element(times.begin(), times.begin() + kRuns / 2, times.end());
  return times[kRuns / 2];
}

CurveBatch tuning_curves() {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  CurveBatch batch;
  batch.dim = 2;
  std::vector<double> points(2 * 4096);
  for (int c = 0; c < 128; ++c) {  // 128 open curves of 4096 points: 2^20 outputs at one level
    for (double& x : points) x = coordinate(rng);
    batch.add_curve(points, false);
  }
  return batch;
}

PieceBatch tuning_pieces() {
  PieceBatch batch;
  batch.dim = 2;
  batch.tuple_size = 3;
  for (int p = 0; p < (1 << 16); ++p)  // 2^16 triangles, 3 x 2^16 after one level
    batch.coords.insert(batch.coords.end(), {0.0, 0.0, 1.0, 0.0, 0.5, 0.8660254037844386});
  return batch;
}

// 128 open curves of 256 points: 2^20 outputs over four levels of a cubic.
CurveBatch fusion_curves() {
  CurveBatch batch = tuning_curves();
  CurveBatch small;
  small.dim = batch.dim;
  for (std::size_t c = 0; c < batch.curve_count(); ++c) {
    const std::span<const double> curve = batch.curve(c);
    small.add_curve(std::vector<double>(curve.begin(), curve.begin() + 2 * 256), false);
  }
  return small;
}

enum class Toggle { Unroll, Fuse };

// A job prepared in a backend of its own (no pipeline cache: its compile counts) with the
// kernel toggled off and on; the prepare time's difference is the compile, the run's the gain.
TuneResult::Threshold threshold(RefinerOptions options, Settings settings, const MaskScheme& scheme,
                                const CurveBatch& batch, int levels, Toggle toggle) {
  options.pipeline_cache_dir = "-";
  RefineOptions job;
  job.levels = levels;
  double prepare_ms[2] = {0, 0}, run_ms[2] = {0, 0};
  for (int on = 0; on < 2; ++on) {
    if (toggle == Toggle::Unroll) {
      settings.unroll_from = on ? 0 : ~std::uint64_t{0} >> 2;
      settings.fuse_masks = false;
    } else {
      settings.unroll_from = 0;
      settings.fuse_masks = on != 0;
    }
    vk::VulkanBackend backend(options, settings);
    const auto start = std::chrono::steady_clock::now();
    auto prepared = FamilyJobs<Curves>(backend).prepare(scheme, batch, job, true);
    prepare_ms[on] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    run_ms[on] = median_ms(*prepared.run);
  }
  double points = 0;  // outputs over all levels
  for (int l = 1; l <= levels; ++l) points += Curves::outputs(scheme, batch, l);
  TuneResult::Threshold t;
  t.compile_ms = std::max(0.0, prepare_ms[1] - prepare_ms[0]);
  t.saved_ns_per_point = (run_ms[0] - run_ms[1]) * 1e6 / points;
  const double from = t.saved_ns_per_point > 0 ? t.compile_ms * 1e6 / t.saved_ns_per_point : 0x1p62;
  t.from = static_cast<std::uint64_t>(std::clamp(from, 4096.0, 0x1p62));
  return t;
}

}  // namespace

TuneResult tune(const RefinerOptions& options) {
  if (options.backend != Backend::Vulkan) throw InputError("tune: Vulkan devices only");
  Settings settings = Settings::from_environment();
  settings.tune = false;  // measured from the defaults, not from earlier wisdom
  const CurveBatch curves = tuning_curves();
  const PieceBatch pieces = tuning_pieces();
  const MaskScheme cubic = MaskScheme::bspline(3);
  const IfsScheme sierpinski = IfsScheme::sierpinski();
  RefineOptions one_level;
  one_level.levels = 1;

  TuneResult result;
  result.host = vk::host_processor();
  std::string cache_dir;
  DeviceInfo device;
  const struct {
    const char* name;
    bool words64, texel_input;
  } variants[] = {{"vec4", false, false}, {"u64x2", true, false}, {"u64x2_texel", true, true}};
  double best = 0;
  for (const auto& v : variants) {
    settings.words64 = v.words64;
    settings.texel_input = v.texel_input;
    vk::VulkanBackend backend(options, settings);
    if (backend.words64() != v.words64 || backend.texel_input() != v.texel_input) continue;
    device = backend.info();
    cache_dir = backend.cache_dir();
    TuneResult::Variant measured{v.name, v.words64, v.texel_input, 0, 0};
    auto curve_job = FamilyJobs<Curves>(backend).prepare(cubic, curves, one_level, true);
    measured.mask_ms = median_ms(*curve_job.run);
    auto piece_job = FamilyJobs<Pieces>(backend).prepare(sierpinski, pieces, one_level, true);
    measured.ifs_ms = median_ms(*piece_job.run);
    const double total = measured.mask_ms + measured.ifs_ms;
    if (result.chosen.empty() || total < best) {
      best = total;
      result.chosen = v.name;
    }
    result.variants.push_back(measured);
  }
  result.device = device.name;
  vk::Wisdom wisdom;
  for (const TuneResult::Variant& v : result.variants)
    if (v.name == result.chosen) {
      settings.words64 = v.words64;
      settings.texel_input = v.texel_input;
    }
  result.unroll = threshold(options, settings, cubic, curves, 1, Toggle::Unroll);
  result.fuse = threshold(options, settings, cubic, fusion_curves(), 4, Toggle::Fuse);
  wisdom.unroll_from = result.unroll.from;
  wisdom.fuse_masks_from = result.fuse.from;
  for (const TuneResult::Variant& v : result.variants) {
    char line[96];
    std::snprintf(line, sizeof line, "%s%s %.2f+%.2f ms", wisdom.measured.empty() ? "" : ", ",
                  v.name.c_str(), v.mask_ms, v.ifs_ms);
    wisdom.measured += line;
    if (v.name == result.chosen) {
      wisdom.words64 = v.words64;
      wisdom.texel_input = v.texel_input;
    }
  }
  wisdom.measured = result.chosen + " fastest of " + wisdom.measured;
  if (!cache_dir.empty()) {
    vk::save_wisdom(cache_dir, wisdom, device);
    result.wisdom_file = vk::wisdom_path(cache_dir, device);
  }
  return result;
}

}  // namespace subdiv
