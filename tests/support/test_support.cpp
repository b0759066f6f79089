#include "test_support.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string_view>

namespace subdiv::test {

std::uint64_t fresh_seed() {
  if (const char* env = std::getenv("SUBDIV_TEST_SEED")) return std::strtoull(env, nullptr, 10);
  std::random_device device;
  return (static_cast<std::uint64_t>(device()) << 32) ^ device();
}

std::string seed_note(std::uint64_t seed) {
  return "seed " + std::to_string(seed) + " (rerun with SUBDIV_TEST_SEED=" + std::to_string(seed) +
         ")";
}

CurveBatch random_curves(std::mt19937_64& rng, int dim, int count, int min_points, int max_points,
                         double closed_fraction, double centre, double scale) {
  CurveBatch batch;
  batch.dim = dim;
  std::uniform_int_distribution<int> size(min_points, max_points);
  std::uniform_real_distribution<double> coord(centre - scale, centre + scale);
  std::bernoulli_distribution closed(closed_fraction);
  for (int c = 0; c < count; ++c) {
    std::vector<double> coords(static_cast<std::size_t>(size(rng)) * dim);
    for (double& x : coords) x = coord(rng);
    batch.add_curve(coords, closed(rng));
  }
  return batch;
}

PieceBatch random_pieces(std::mt19937_64& rng, int dim, int tuple_size, int count, double centre,
                         double scale) {
  PieceBatch batch;
  batch.dim = dim;
  batch.tuple_size = tuple_size;
  std::uniform_real_distribution<double> coord(centre - scale, centre + scale);
  batch.coords.resize(static_cast<std::size_t>(count) * tuple_size * dim);
  for (double& x : batch.coords) x = coord(rng);
  return batch;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    const double d = std::abs(a[i] - b[i]);
    worst = std::isnan(d) ? INFINITY : std::max(worst, d);
  }
  return worst;
}

double max_abs(const std::vector<double>& a) {
  double worst = 0;
  for (double x : a) worst = std::max(worst, std::abs(x));
  return worst;
}

namespace {

// The SUBDIV_* variables set now, sorted: what a Refiner's settings are read from.
std::string subdiv_environment() {
  std::vector<std::string> set;
  for (char** e = environ; *e; ++e)
    if (std::string_view(*e).starts_with("SUBDIV_")) set.emplace_back(*e);
  std::sort(set.begin(), set.end());
  std::string key;
  for (const std::string& s : set) key += s + "\n";
  return key;
}

// The process's GPU Refiners, by the environment they were made in; they live for the process.
std::map<std::string, std::unique_ptr<Refiner>>& gpu_refiners() {
  static auto* refiners = new std::map<std::string, std::unique_ptr<Refiner>>;  // never freed
  return *refiners;
}

}  // namespace

Refiner& GpuTest::gpu() {
  std::unique_ptr<Refiner>& refiner = gpu_refiners()[subdiv_environment()];
  if (!refiner) {
    RefinerOptions options;
    options.validation = true;
    const char* sync = std::getenv("SUBDIV_SYNC_VALIDATION");
    options.sync_validation = sync && std::string(sync) == "1";
    options.pipeline_cache_dir = "-";
    refiner = std::make_unique<Refiner>(options);
    if (gpu_refiners().size() == 1)
      std::printf("[ gpu      ] device: %s (%s)\n", refiner->device()->name.c_str(),
                  refiner->device()->driver.c_str());
  }
  return *refiner;
}

void GpuTest::SetUp() {
  try {
    gpu();
  } catch (const std::exception& e) {
    FAIL() << "no usable Vulkan device for the GPU tests: " << e.what();
  }
  before_.clear();
  for (const auto& [key, refiner] : gpu_refiners()) before_[key] = refiner->validation_report();
}

void GpuTest::TearDown() {
  for (const auto& [key, refiner] : gpu_refiners()) {
    const ValidationReport after = refiner->validation_report();
    const ValidationReport before = before_.count(key) ? before_[key] : ValidationReport{};
    std::string messages;
    for (std::size_t i = before.messages.size(); i < after.messages.size(); ++i)
      messages += after.messages[i] + "\n";
    EXPECT_EQ(after.errors - before.errors, 0) << messages;
    EXPECT_EQ(after.warnings - before.warnings, 0) << messages;
  }
}

CliResult run_cli(const std::vector<std::string>& args, const std::filesystem::path& cwd,
                  const std::vector<std::string>& env) {
  const std::filesystem::path dir = temp_dir();
  const auto out_path = dir / "stdout.txt";
  const auto err_path = dir / "stderr.txt";
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    // Every run is validated (the CLI then fails on any validation message) unless the caller
    // sets SUBDIV_VALIDATION itself.
    ::setenv("SUBDIV_VALIDATION", "1", 1);
    for (const auto& kv : env) ::putenv(const_cast<char*>(kv.c_str()));
    std::vector<char*> argv;
    std::string program = SUBDIV_CLI;
    argv.push_back(program.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage usage {};
  ::wait4(pid, &status, 0, &usage);
  CliResult result;
  result.peak_rss_kib = usage.ru_maxrss;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = read_file(out_path);
  result.err = read_file(err_path);
  return result;
}

std::filesystem::path temp_dir() {
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  for (char& ch : name)
    if (ch == '/') ch = '_';
  auto dir = std::filesystem::path(SUBDIV_BINARY_DIR) / "Testing" / "tmp" /
             (name + "." + std::to_string(::getpid()) + "." + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path write_file(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> names_in(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace subdiv::test
