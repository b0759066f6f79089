// The command line's help and its answers to typos: `subdiv help [TOPIC]`, `--version` with the
// commit, and the command or option a mistyped one was meant to be.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "cli/cli_text.hpp"
#include "subdiv/refine.hpp"
#include "test_support.hpp"

namespace subdiv::test {
namespace {

namespace fs = std::filesystem;

// The output of a shell command, and its exit status.
std::string shell(const std::string& command, int* status = nullptr) {
  std::string out;
  if (std::FILE* pipe = ::popen(command.c_str(), "r")) {
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
      out.append(buffer, n);
    const int code = ::pclose(pipe);
    if (status) *status = code;
  }
  return out;
}

struct Typo {
  std::vector<std::string> args;
  std::string message;  // after "subdiv: error: "
};

TEST(Usage, TyposNameTheCommandOrOptionMeant) {
  const std::vector<Typo> typos{
      {{"refin"}, "unknown command 'refin'; did you mean 'refine'?"},
      {{"chek", "s.json"}, "unknown command 'chek'; did you mean 'check'?"},
      {{"ref", "s.json", "-o", "x.csv"}, "unknown command 'ref'; did you mean 'refine'?"},
      {{"frobnicate"},
       "unknown command 'frobnicate'; expected refine, check, devices, demo, bench, tune or help "
       "(see "
       "subdiv --help)"},
      {{"refine", "s.json", "-o", "x.csv", "--levl", "3"},
       "unknown option '--levl' for subdiv refine; did you mean '--levels'?"},
      {{"refine", "s.json", "--memory-limt=1G", "-o", "x.csv"},
       "unknown option '--memory-limt' for subdiv refine; did you mean '--memory-limit'?"},
      {{"check", "s.json", "--allow-nonaffine"},
       "unknown option '--allow-nonaffine' for subdiv check; did you mean '--allow-non-affine'?"},
      {{"refine", "s.json", "-o", "x.csv", "--frobnicate"},
       "unknown option '--frobnicate' for subdiv refine; see subdiv help refine"},
      {{"--versoin"}, "unknown option '--versoin'; did you mean '--version'?"},
      {{"--frobnicate", "refine"}, "unknown option '--frobnicate'; see subdiv --help"},
      {{"help", "refin"}, "unknown help topic 'refin'; did you mean 'refine'?"},
      {{"help", "specs"}, "unknown help topic 'specs'; did you mean 'spec'?"},
      {{"help", "frobnicate"},
       "unknown help topic 'frobnicate'; expected refine, check, devices, demo, bench, tune, help "
       "or spec"}};
  for (const Typo& typo : typos) {
    const CliResult r = run_cli(typo.args);
    EXPECT_EQ(r.exit_code, 2) << typo.message;
    EXPECT_EQ(r.err, "subdiv: error: " + typo.message + "\n");
    EXPECT_EQ(r.out, "");
  }
  // An option's value is not taken for an option, nor are the words after "--".
  const fs::path dir = temp_dir();
  const CliResult r = run_cli({"refine", "--output", "--levl", "--", "--nothing.json"}, dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.find("unknown option"), std::string::npos) << r.err;
}

TEST(Usage, HelpCommandGivesEachCommandsHelpAndTheSpecFormat) {
  const CliResult all = run_cli({"help"});
  EXPECT_EQ(all.exit_code, 0);
  EXPECT_EQ(all.out, run_cli({"--help"}).out);
  EXPECT_TRUE(HasSubstr(all.out, "The spec format: subdiv help spec."));
  for (const std::string command :
       {"refine", "check", "devices", "demo", "bench", "tune", "help"}) {
    const CliResult r = run_cli({"help", command});
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(r.out, run_cli({command, "--help"}).out) << command;
    EXPECT_TRUE(HasSubstr(r.out, "Usage: subdiv " + command + " [OPTIONS]")) << r.out;
  }
  EXPECT_TRUE(HasSubstr(run_cli({"refine", "--help"}).out,
                        "The spec format and the schemes: subdiv help spec."));
  const CliResult spec = run_cli({"help", "spec"});
  EXPECT_EQ(spec.exit_code, 0);
  EXPECT_EQ(spec.out, host::spec_help());
  for (const char* line :
       {"A spec is a JSON object:\n",
        "  \"levels\"       how many times to refine: 0 to 30 for curves, 0 to 64 for pieces\n",
        "  {\"type\": \"bspline\", \"degree\": 3}    B-spline of degree 0 to 60\n",
        "  \"batch\": {\"points\": \"p.npy\", \"offsets\": \"o.npy\", \"closed\": \"c.npy\"}",
        "  {\"type\": \"ifs\", \"preset\": \"sierpinski\"}   or \"four-thirds\"",
        "  {\"type\": \"bezier\", \"degree\": 3, \"split\": 0.3}\n",
        "  \"pieces_file\": \"r.npy\""})
    EXPECT_TRUE(HasSubstr(spec.out, line)) << line;
}

// The examples the spec help shows are specs the program takes.
TEST(Usage, SpecHelpExamplesRun) {
  const fs::path dir = temp_dir();
  write_file(dir / "curves.json",
             R"({"version": 1, "scheme": {"type": "mask", "mask": [-1,0,9,16,9,0,-1],
                 "denominator": 16}, "levels": 2,
                 "curves": [{"closed": true, "points": [[0,0],[1,2],[3,1],[4,4]]}]})");
  write_file(dir / "ifs.json",
             R"({"scheme": {"type": "ifs", "maps": [[[2,0,0],[1,1,0],[1,0,1]],
                 [[1,1,0],[0,2,0],[0,1,1]], [[1,0,1],[0,1,1],[0,0,2]]], "denominator": 2},
                 "levels": 2, "pieces": [[[0,0],[1,0],[0.5,0.866]]]})");
  write_file(dir / "bezier.json",
             R"({"scheme": {"type": "bezier", "degree": 3, "split": 0.3}, "levels": 2,
                 "pieces": [[[0,0],[1,2],[3,1],[4,4]]]})");
  for (const char* spec : {"curves.json", "ifs.json", "bezier.json"}) {
    const CliResult r = run_cli({"refine", spec, "-o", "out.csv", "--backend", "cpu"}, dir);
    EXPECT_EQ(r.exit_code, 0) << spec << ": " << r.err;
  }
}

TEST(Usage, VersionNamesTheCommit) {
  const CliResult r = run_cli({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  std::smatch match;
  ASSERT_TRUE(std::regex_match(r.out, match,
                               std::regex("subdiv ([0-9.]+) \\(commit ([0-9a-f]{7,40})"
                                          "(-dirty)?\\)\n")))
      << r.out;
  EXPECT_EQ(match[1].str(), subdiv::version());
  // The commit is one of the source tree's (this build is from a git checkout).
  int status = -1;
  shell("git -C '" SUBDIV_SOURCE_DIR "' cat-file -e " + match[2].str() + "^{commit} 2>&1", &status);
  EXPECT_EQ(status, 0) << match[2].str();
}

// Built from a tree that is not a git checkout (a release tarball), the commit is "unknown".
TEST(Usage, VersionOutsideAGitCheckoutSaysUnknown) {
  char folder[] = "/tmp/subdiv-not-git-XXXXXX";
  ASSERT_NE(::mkdtemp(folder), nullptr);
  const fs::path dir = folder;
  int status = -1;
  const std::string out =
      shell("GIT_CEILING_DIRECTORIES=/tmp '" SUBDIV_CMAKE_COMMAND "' -DSOURCE_DIR='" +
                dir.string() + "' -DOUTPUT='" + (dir / "commit.hpp").string() +
                "' -P '" SUBDIV_SOURCE_DIR "/cmake/WriteCommit.cmake' 2>&1",
            &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_TRUE(HasSubstr(read_file(dir / "commit.hpp"), "#define SUBDIV_COMMIT \"unknown\"\n"));
  fs::remove_all(dir);
}

TEST(Usage, NearestName) {
  EXPECT_EQ(host::edit_distance("refin", "refine"), 1u);
  EXPECT_EQ(host::edit_distance("levl", "levels"), 2u);
  EXPECT_EQ(host::edit_distance("", "abc"), 3u);
  EXPECT_EQ(host::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(host::edit_distance("dmeo", "demo"), 1u);  // a swap is one edit
  const std::vector<std::string> names{"refine", "check", "devices", "demo", "bench"};
  EXPECT_EQ(host::nearest("refin", names), "refine");
  EXPECT_EQ(host::nearest("dmeo", names), "demo");
  EXPECT_EQ(host::nearest("dev", names), "devices");  // the only one it begins
  EXPECT_EQ(host::nearest("de", names), "");          // begins two
  EXPECT_EQ(host::nearest("x", names), "");
  EXPECT_EQ(host::nearest("frobnicate", names), "");
}

}  // namespace
}  // namespace subdiv::test
