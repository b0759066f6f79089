// Outputs that never destroy what is not theirs: devices, FIFOs, sockets and descriptors are
// written straight into; symlinks are followed and stay links; no output may be an input; a
// killed run leaves nothing behind; no result is ever inf or NaN; --precision is honoured.
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using subdiv::test::CliResult;
using subdiv::test::names_in;
using subdiv::test::read_file;
using subdiv::test::run_cli;
using subdiv::test::temp_dir;
using subdiv::test::write_file;

// A closed square refined twice by the cubic B-spline: 16 points.
const char* const kSquare = R"({"scheme": {"type": "bspline", "degree": 3}, "levels": 2,
    "curves": [{"closed": true, "points": [[0,0],[1,0],[1,1],[0,1]]}]})";

// The CSV of kSquare, as written to a plain file.
std::string square_csv(const fs::path& dir) {
  const CliResult r = run_cli({"refine", "s.json", "-o", "plain.csv"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = read_file(dir / "plain.csv");
  fs::remove(dir / "plain.csv");
  return csv;
}

// Reads everything from `fd` until end of file.
std::string read_all(int fd) {
  std::string text;
  char buffer[4096];
  ssize_t n;
  while ((n = ::read(fd, buffer, sizeof buffer)) > 0)
    text.append(buffer, static_cast<std::size_t>(n));
  return text;
}

// Runs the CLI with `keep` left open across exec (a pipe's end, as a process substitution
// hands one over); returns the exit code.
int run_with_descriptor(const std::vector<std::string>& args, const fs::path& cwd, int keep) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    ::fcntl(keep, F_SETFD, 0);
    std::vector<std::string> copy = args;
    std::string program = SUBDIV_CLI;
    std::vector<char*> argv{program.data()};
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Outputs, DevNullStaysADevice) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", kSquare);
  struct stat before {};
  ASSERT_EQ(::stat("/dev/null", &before), 0);
  const CliResult r = run_cli({"refine", "s.json", "-o", "/dev/null", "--format", "csv"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  struct stat after {};
  ASSERT_EQ(::stat("/dev/null", &after), 0);
  EXPECT_TRUE(S_ISCHR(after.st_mode));
  EXPECT_EQ(after.st_rdev, before.st_rdev);
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"s.json"}));
}

TEST(Outputs, DevStdoutWritesIntoTheDescriptor) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", kSquare);
  const std::string csv = square_csv(dir);
  const CliResult r = run_cli({"refine", "s.json", "-o", "/dev/stdout", "--format", "csv"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, csv);
  EXPECT_EQ(csv.substr(0, 16), "curve,index,x,y\n");
}

// `-o >(gzip > x.gz)`: the shell hands over a pipe as /dev/fd/N.
TEST(Outputs, ProcessSubstitutionPipe) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", kSquare);
  const std::string csv = square_csv(dir);
  int ends[2];
  ASSERT_EQ(::pipe2(ends, O_CLOEXEC), 0);
  std::string got;
  std::thread reader([&] { got = read_all(ends[0]); });
  const int code = run_with_descriptor(
      {"refine", "s.json", "-o", "/dev/fd/" + std::to_string(ends[1]), "--format", "csv"}, dir,
      ends[1]);
  ::close(ends[1]);
  reader.join();
  ::close(ends[0]);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(got, csv);
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"s.json"}));
}

TEST(Outputs, FifoGetsTheOutputAndStaysAFifo) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", kSquare);
  const std::string csv = square_csv(dir);
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] {
    const int fd = ::open((dir / "pipe").c_str(), O_RDONLY);
    got = read_all(fd);
    ::close(fd);
  });
  const CliResult r = run_cli({"refine", "s.json", "-o", "pipe", "--format", "csv"}, dir);
  reader.join();
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(got, csv);
  EXPECT_TRUE(fs::is_fifo(dir / "pipe"));
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"pipe", "s.json"}));
}

TEST(Outputs, UnixSocketGetsTheOutput) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", kSquare);
  const std::string csv = square_csv(dir);
  const int server = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(server, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string path = (dir / "sock").string();
  ASSERT_LT(path.size(), sizeof address.sun_path);
  std::copy(path.begin(), path.end(), address.sun_path);
  ASSERT_EQ(::bind(server, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(server, 1), 0);
  std::string got;
  std::thread reader([&] {
    const int client = ::accept(server, nullptr, nullptr);
    got = read_all(client);
    ::close(client);
  });
  const CliResult r = run_cli({"refine", "s.json", "-o", "sock", "--format", "csv"}, dir);
  reader.join();
  ::close(server);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(got, csv);
  EXPECT_TRUE(fs::is_socket(dir / "sock"));
}

// An output of several files cannot go into one stream: refused before anything runs.
TEST(Outputs, SeveralFilesIntoADeviceAreRefused) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", kSquare);
  CliResult r = run_cli({"refine", "s.json", "-o", "/dev/null", "--format", "npy"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: -o /dev/null: npy output of curves is 2 files "
            "(/dev/null.offsets.npy beside it); a device, FIFO or socket takes only one: give a "
            "file name\n");
  r = run_cli({"refine", "s.json", "-o", "/dev/stdout", "--format", "raw"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(subdiv::test::HasSubstr(r.err, "raw output of curves is 3 files"));
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists("/dev/null.offsets.npy"));
}

TEST(Outputs, SymlinksAreFollowedAndStayLinks) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", kSquare);
  const std::string csv = square_csv(dir);
  fs::create_directory(dir / "data");
  write_file(dir / "data" / "real.csv", "old\n");
  fs::create_symlink("data/real.csv", dir / "link.csv");
  fs::create_symlink("link.csv", dir / "chain.csv");  // a link to a link
  CliResult r = run_cli({"refine", "s.json", "-o", "chain.csv"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "chain.csv"));
  EXPECT_TRUE(fs::is_symlink(dir / "link.csv"));
  EXPECT_EQ(read_file(dir / "data" / "real.csv"), csv);
  // A dangling link: its target is created, the link kept.
  fs::create_symlink("data/new.csv", dir / "dangling.csv");
  r = run_cli({"refine", "s.json", "-o", "dangling.csv"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "dangling.csv"));
  EXPECT_EQ(read_file(dir / "data" / "new.csv"), csv);
  EXPECT_EQ(names_in(dir / "data"), (std::vector<std::string>{"new.csv", "real.csv"}));
}

TEST(Outputs, NeverAnInput) {
  const fs::path dir = temp_dir();
  write_file(dir / "s.json", kSquare);
  CliResult r = run_cli({"refine", "s.json", "-o", "s.json", "--format", "csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: -o s.json: is the same file as the spec (s.json); choose another "
            "output\n");
  EXPECT_EQ(read_file(dir / "s.json"), kSquare);
  // Through a link, and a points file.
  fs::create_symlink("s.json", dir / "alias.csv");
  r = run_cli({"refine", "s.json", "-o", "alias.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(subdiv::test::HasSubstr(r.err, "is the same file as the spec (s.json)"));
  write_file(dir / "sub" / "pts.csv", "0 0\n1 0\n1 1\n0 1\n");
  write_file(dir / "p.json", R"({"scheme": {"type": "chaikin"}, "levels": 1,
      "curves": [{"closed": true, "points": [[0,0],[1,0],[1,1]]},
                 {"closed": true, "points_file": "sub/pts.csv"}]})");
  r = run_cli({"refine", "p.json", "-o", "sub/pts.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: -o sub/pts.csv: is the same file as curves[1].points_file "
            "(sub/pts.csv); choose another output\n");
  EXPECT_EQ(read_file(dir / "sub" / "pts.csv"), "0 0\n1 0\n1 1\n0 1\n");
  // A companion file of the output (out.offsets.npy) that is an input of a batch.
  r = run_cli({"refine", "s.json", "-o", "mk.npy"}, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  write_file(dir / "b.json", R"({"scheme": {"type": "chaikin"}, "levels": 1,
      "batch": {"points": "mk.npy", "offsets": "mk.offsets.npy"}})");
  const std::string offsets = read_file(dir / "mk.offsets.npy");
  r = run_cli({"refine", "b.json", "-o", "mk.npy"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(subdiv::test::HasSubstr(r.err, "-o mk.npy: is the same file as batch.points"));
  r = run_cli({"refine", "b.json", "-o", "x.npy", "--format", "npy"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  fs::rename(dir / "x.npy", dir / "mk2.npy");
  EXPECT_EQ(read_file(dir / "mk.offsets.npy"), offsets);
}

// The unnamed temporary file: while a long job writes, the folder holds nothing new, and a
// SIGKILL leaves nothing behind; SIGTERM too (exit 143).
class KilledMidRun : public ::testing::TestWithParam<int> {};

TEST_P(KilledMidRun, LeavesNothingBehind) {
  const fs::path dir = temp_dir();
  // 4 * 2^20 points: seconds of work on the CPU reference.
  write_file(dir / "long.json", R"({"scheme": {"type": "bspline", "degree": 3}, "levels": 20,
      "curves": [{"closed": true, "points": [[0],[1],[1],[0]]}]})");
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(126);
    ::execl(SUBDIV_CLI, SUBDIV_CLI, "refine", "long.json", "-o", "out.csv", "--backend", "cpu",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"long.json"}));
  ::kill(pid, GetParam());
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (GetParam() == SIGKILL) {
    EXPECT_TRUE(WIFSIGNALED(status));
  } else {
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + GetParam());
  }
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"long.json"}));
}

INSTANTIATE_TEST_SUITE_P(Signals, KilledMidRun, ::testing::Values(SIGKILL, SIGTERM));

// --- no non-finite results --------------------------------------------------------------------

TEST(Outputs, Float32InputsMustFit) {
  const fs::path dir = temp_dir();
  write_file(dir / "big.json", R"({"scheme": {"type": "bspline", "degree": 3}, "levels": 2,
      "curves": [{"closed": true, "points": [[0,0],[1e39,0],[1,1],[0,1]]}]})");
  CliResult r = run_cli({"refine", "big.json", "-o", "out.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: big.json: curves[0].points[1][0]: 1e+39 does not fit float32 "
            "(largest 3.40282347e+38); use --precision f64\n");
  r = run_cli({"refine", "big.json", "-o", "out.npy", "--backend", "cpu", "--precision", "f32"},
              dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(subdiv::test::HasSubstr(r.err, "curves[0].points[1][0]: 1e+39 does not fit"));
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"big.json"}));
  // A points file and a fractal's pieces are named their own way.
  write_file(dir / "pts.csv", "0 0\n1 0\n-2e39 1\n");
  write_file(dir / "f.json", R"({"scheme": {"type": "chaikin"}, "levels": 1,
      "curves": [{"closed": true, "points_file": "pts.csv"}]})");
  r = run_cli({"refine", "f.json", "-o", "out.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(subdiv::test::HasSubstr(
      r.err,
      "f.json: curves[0].points_file (pts.csv): point 3, coordinate 1: -2e+39 does not fit"));
  write_file(dir / "t.json", R"({"scheme": {"type": "ifs", "preset": "sierpinski"}, "levels": 1,
      "pieces": [[[0,0],[1,0],[0,1]], [[0,0],[1,5e38],[0,1]]]})");
  r = run_cli({"refine", "t.json", "-o", "out.csv"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(subdiv::test::HasSubstr(r.err, "t.json: pieces[1][1][1]: 5e+38 does not fit"));
  r = run_cli({"refine", "big.json", "-o", "out.csv", "--precision", "f64"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// A mask that quadruples the values each level: 1e37 leaves float32's range at level 3.
const char* const kGrowing = R"({"scheme": {"type": "mask", "mask": [2,4,2]}, "levels": 5,
    "curves": [{"closed": true, "points": [[0,0],[1,0],[1,1],[0,1]]},
               {"closed": true, "points": [[0,0],[1e37,0],[1,1],[0,1]]}]})";

class Overflow : public ::testing::TestWithParam<std::vector<std::string>> {};

TEST_P(Overflow, IsRefusedAndWritesNothing) {
  const fs::path dir = temp_dir();
  write_file(dir / "g.json", kGrowing);
  std::vector<std::string> args{"refine", "g.json", "--allow-non-affine"};
  args.insert(args.end(), GetParam().begin(), GetParam().end());
  const CliResult r = run_cli(args, dir);
  EXPECT_EQ(r.exit_code, 2);
  // Every level returned (--all-levels) shows level 3 itself; otherwise the last one does, and
  // the reference finds where the values left the range.
  const bool every = std::find(args.begin(), args.end(), "--all-levels") != args.end();
  EXPECT_TRUE(subdiv::test::HasSubstr(
      r.err,
      std::string("subdiv: error: g.json: curves[1]: level ") + (every ? "3" : "5") + " holds "));
  EXPECT_TRUE(subdiv::test::HasSubstr(
      r.err, std::string(", beyond float32's range (3.40282347e+38)") +
                 (every ? "" : "; its values overflow on the way, from level 3") +
                 "; precision f64 holds them, or scale the input down\n"));
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"g.json"}));
}

INSTANTIATE_TEST_SUITE_P(
    Jobs, Overflow,
    ::testing::Values(std::vector<std::string>{"-o", "out.csv"},  // streamed
                      std::vector<std::string>{"-o", "out.svg"},  // whole
                      std::vector<std::string>{"-o", "out.npy", "--chunk-points", "64"},
                      std::vector<std::string>{"-o", "out.csv", "--all-levels"},
                      std::vector<std::string>{"-o", "out.ply", "--backend", "cpu", "--precision",
                                               "f32"}),
    [](const auto& info) { return "case" + std::to_string(info.index); });

TEST(Outputs, Float64HoldsWhatFloat32Cannot) {
  const fs::path dir = temp_dir();
  write_file(dir / "g.json", kGrowing);
  const CliResult r =
      run_cli({"refine", "g.json", "--allow-non-affine", "-o", "out.csv", "--backend", "cpu"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;  // the CPU reference's own precision is f64
  EXPECT_TRUE(subdiv::test::HasSubstr(read_file(dir / "out.csv"), "e+40"));
}

// Finite points whose span a double cannot hold: the SVG's frame would be inf (its height an
// int cast of NaN, undefined behaviour), so the picture is refused and nothing written.
TEST(Outputs, SvgRefusesASpanBeyondDouble) {
  const fs::path dir = temp_dir();
  write_file(dir / "h.json", R"({"scheme": {"type": "bspline", "degree": 1}, "levels": 1,
      "curves": [{"points": [[-1.7e308,0],[1.7e308,1e308]]}]})");
  CliResult r = run_cli({"refine", "h.json", "-o", "h.svg", "--precision", "f64"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "subdiv: error: h.json: the points span more than a double holds (x -1.7e+308 to "
            "1.7e+308, y 0 to 1e+308), which no SVG viewBox can frame; scale the input or write "
            "another format\n");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"h.json"}));
  r = run_cli({"refine", "h.json", "-o", "h.csv", "--precision", "f64"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// --backend cpu --precision f32: the reference's doubles rounded to float32, in every format.
TEST(Outputs, CpuFloat32IsRoundedToFloat32) {
  const fs::path dir = temp_dir();
  write_file(dir / "l.json", R"({"scheme": {"type": "chaikin"}, "levels": 0,
      "curves": [{"closed": true, "points": [[0.1,0.2],[1,0],[1,1]]}]})");
  CliResult r =
      run_cli({"refine", "l.json", "-o", "-", "--backend", "cpu", "--precision", "f32"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "curve,index,x,y\n0,0,0.100000001,0.200000003\n0,1,1,0\n0,2,1,1\n");
  r = run_cli({"refine", "l.json", "-o", "-", "--backend", "cpu"}, dir);
  EXPECT_EQ(r.out,
            "curve,index,x,y\n0,0,0.10000000000000001,0.20000000000000001\n0,1,1,0\n0,2,1,1\n");
  r = run_cli({"refine", "l.json", "-o", "out.npy", "--backend", "cpu", "--precision", "f32"}, dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(subdiv::test::HasSubstr(read_file(dir / "out.npy"), "'descr': '<f4'"));
}

}  // namespace
