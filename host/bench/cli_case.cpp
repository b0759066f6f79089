#include "bench/cli_case.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli/host_error.hpp"

extern char** environ;

namespace subdiv::host {

namespace {

namespace fs = std::filesystem;

constexpr int kCliRuns = 10;

std::string read_whole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs this program with `args`, stdout to /dev/null and stderr to `err`; returns ms.
double run_self(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& err) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw RunTimeError("cli-refine-small: cannot find this program: " + ec.message());
  std::vector<std::string> argv_text{self.string()};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const fs::path previous = fs::current_path();
  fs::current_path(cwd);  // the child starts here (posix_spawn has no portable chdir action)
  const BenchClock::time_point t0 = BenchClock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, self.c_str(), &actions, nullptr, argv.data(), environ);
  int status = 0;
  if (spawned == 0) waitpid(pid, &status, 0);
  const double ms = ms_since(t0);
  fs::current_path(previous);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0)
    throw RunTimeError("cli-refine-small: cannot start " + self.string() + ": " +
                       std::strerror(spawned));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string message = read_whole(err);
    message = message.substr(0, message.find('\n'));
    throw RunTimeError(
        "cli-refine-small: subdiv " + args.front() + " exited with status " +
        std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)) +
        (message.empty() ? "" : ": " + message));
  }
  return ms;
}

// The curve of a one-curve CSV file ("curve,index,x,y" rows), as coordinates.
CurveBatch read_csv_curve(const fs::path& path, int dim) {
  std::istringstream in(read_whole(path));
  std::string line;
  std::getline(in, line);  // header
  std::vector<double> coords;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string field;
    for (int column = 0; std::getline(row, field, ','); ++column)
      if (column >= 2) coords.push_back(std::stod(field));
  }
  CurveBatch batch;
  batch.dim = dim;
  batch.add_curve(coords, false);
  return batch;
}

}  // namespace

void run_cli_case(const BenchCase& c, const std::string& device, CaseResult& r) {
  const MaskScheme scheme = mask_of(c);
  const CurveBatch input = curves_of(c, false);
  r.items = 1;
  r.points = mask_points(input, scheme.support(), c.levels);
  r.bytes_moved = mask_bytes(input, scheme.support(), c.levels, 4);
  const fs::path dir = fs::temp_directory_path() / ("subdiv-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  {
    std::ofstream spec(dir / "spec.json");
    spec << R"({"scheme": {"type": "bspline", "degree": )" << c.degree << R"(}, "levels": )"
         << c.levels << R"(, "curves": [{"closed": false, "points": [)";
    char number[40];
    for (std::size_t i = 0; i < input.point_count(); ++i) {
      spec << (i ? ", [" : "[");
      for (int d = 0; d < input.dim; ++d) {
        std::snprintf(number, sizeof number, "%.17g", input.coords[i * input.dim + d]);
        spec << (d ? ", " : "") << number;
      }
      spec << "]";
    }
    spec << "]}]}\n";
  }
  std::vector<std::string> args{"refine", "spec.json", "-o", "out.csv"};
  if (!device.empty()) args.insert(args.end(), {"--device", device});
  run_self(args, dir, dir / "err.txt");  // warms the pipeline cache
  r.verification = verify(scheme, input, read_csv_curve(dir / "out.csv", input.dim), c.levels,
                          Precision::F32, VerifyMode::Full);
  if (!r.verification.ok) {
    r.status = "failed";
    r.reason = r.verification.failure;
    return;
  }
  std::vector<double> wall, cpu;
  for (int i = 0; i < kCliRuns; ++i) wall.push_back(run_self(args, dir, dir / "err.txt"));
  std::vector<std::string> cpu_args{"refine", "spec.json", "-o", "out.csv", "--backend", "cpu"};
  run_self(cpu_args, dir, dir / "err.txt");
  for (int i = 0; i < kCliRuns; ++i) cpu.push_back(run_self(cpu_args, dir, dir / "err.txt"));
  r.runs = kCliRuns;
  r.wall = spread_of(wall);
  r.verification.cpu_ms = spread_of(cpu).median;
}

}  // namespace subdiv::host
