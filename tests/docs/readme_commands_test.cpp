// README.md's commands run as written (issue 28, item 6): every command line
// of its ```sh blocks, from a folder of its own whose `build`, `examples`
// and `grammar` are the build tree's and the source tree's, so what a
// command writes (out.svg, square.ilmrb, run.csv) lands there and is removed
// with it. Each must exit 0. Not run here, each for a reason said below:
// the setup scripts and the build and test commands (CI runs them itself;
// they install packages and would run this test again), and the ROS 2
// pair, which needs a DDS network and a second process (the ros2 suite and
// `ros2.e2e.*` run them over loopback).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "grammar/result.h"
#include "tests/common/temp_dir.h"

namespace ilmr {
namespace {

namespace fs = std::filesystem;

// The command lines of the ```sh blocks: continuations joined, comments cut.
std::vector<std::string> ShellCommands(const std::string& md) {
  std::vector<std::string> out;
  const std::regex fence("```sh\\n([\\s\\S]*?)```");
  for (std::sregex_iterator it(md.begin(), md.end(), fence), end; it != end; ++it) {
    const std::string block = (*it)[1].str();
    std::string line, joined;
    for (size_t i = 0; i <= block.size(); ++i) {
      if (i < block.size() && block[i] != '\n') {
        line += block[i];
        continue;
      }
      if (const size_t hash = line.find(" #"); hash != std::string::npos) line.resize(hash);
      while (!line.empty() && line.back() == ' ') line.pop_back();
      if (!line.empty() && line.back() == '\\') {
        line.pop_back();
        joined += line;
      } else {
        joined += line;
        size_t start = joined.find_first_not_of(' ');
        if (start != std::string::npos) out.push_back(joined.substr(start));
        joined.clear();
      }
      line.clear();
    }
  }
  return out;
}

// Why a command is not run here, or empty: only the tools' own command
// lines (`build/…`) are.
std::string NotRunHere(const std::string& cmd) {
  if (cmd.rfind("bash scripts/", 0) == 0) return "a setup script (installs packages)";
  if (cmd.rfind("cmake ", 0) == 0 || cmd.rfind("ctest ", 0) == 0)
    return "the build and the test run themselves (CI runs them)";
  if (cmd.find("ros2") != std::string::npos || cmd.find("ilmr-sim-node") != std::string::npos)
    return "needs a DDS network and the simulator node (the ros2 suite runs it)";
  if (cmd.rfind("build/", 0) != 0) return "not a command of the tools";
  // The benchmarks are an option of the build (ILMR_BUILD_BENCH; the
  // sanitizer build leaves them out): a tree without them cannot run theirs.
  if (cmd.rfind("build/bench/", 0) == 0) {
    const std::string program =
        cmd.substr(6, cmd.find(' ') == std::string::npos ? std::string::npos : cmd.find(' ') - 6);
    if (!fs::exists(fs::path(ILMR_BINARY_DIR) / program))
      return "the benchmarks are not built here (ILMR_BUILD_BENCH=OFF)";
  }
  return {};
}

int RunIn(const std::string& cmd, const fs::path& cwd, std::string* output) {
  const std::string full = "cd '" + cwd.string() + "' && timeout 300 sh -c '" + cmd + "' 2>&1";
  FILE* p = popen(full.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) output->append(buf, n);
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(ReadmeCommands, EveryCommandRunsAsWritten) {
  auto readme = ReadFile(ILMR_SOURCE_DIR "/README.md");
  ASSERT_TRUE(readme.ok()) << readme.error();
  const std::vector<std::string> commands = ShellCommands(*readme);
  ASSERT_GE(commands.size(), 8u) << "the README's command blocks were not found";
  test::TempDir dir("ilmr-readme");
  fs::create_directory_symlink(ILMR_BINARY_DIR, dir.Path() / "build");
  fs::create_directory_symlink(ILMR_SOURCE_DIR "/examples", dir.Path() / "examples");
  fs::create_directory_symlink(ILMR_SOURCE_DIR "/grammar", dir.Path() / "grammar");
  int ran = 0;
  for (const std::string& cmd : commands) {
    SCOPED_TRACE(cmd);
    if (const std::string why = NotRunHere(cmd); !why.empty()) {
      RecordProperty("not_run", cmd + ": " + why);
      continue;
    }
    ASSERT_EQ(cmd.find('\''), std::string::npos) << "quote it for sh -c";
    std::string output;
    EXPECT_EQ(RunIn(cmd, dir.Path(), &output), 0) << output;
    ++ran;
  }
  EXPECT_GE(ran, 7);
  // What the commands said they would write is there.
  for (const char* f : {"out.svg", "square.ilmrb", "run.csv", "run.jsonl", "run.json"})
    EXPECT_TRUE(fs::exists(dir.Path() / f)) << f;
}

}  // namespace
}  // namespace ilmr
