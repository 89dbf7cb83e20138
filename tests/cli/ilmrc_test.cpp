// ilmrc through its real binary: what a user or CI sees. Every valid example
// of grammar/examples checks clean; every invalid one reports the id its
// first-line expectation names, at that line; exit codes are 0/1/2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "grammar/result.h"
#include "tests/common/temp_dir.h"

namespace fs = std::filesystem;
using ilmr::test::TempDir;

namespace {

struct CliRun {
  int status = -1;
  std::string out;  // stdout and stderr together
};

CliRun Ilmrc(const std::string& args) {
  std::string cmd = std::string(ILMR_BINARY_DIR) + "/tools/ilmrc " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string Src(const std::string& rel) {
  return std::string(ILMR_SOURCE_DIR) + "/" + rel;
}

std::vector<fs::path> Files(const std::string& dir, const std::string& prefix = "") {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(Src(dir))) {
    if (e.path().extension() == ".ilmr" && e.path().filename().string().rfind(prefix, 0) == 0)
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Ilmrc, EveryValidExampleChecksClean) {
  auto files = Files("grammar/examples/valid");
  ASSERT_GE(files.size(), 5u);
  for (const auto& f : files) {
    CliRun r = Ilmrc("check " + f.string());
    EXPECT_EQ(r.status, 0) << f << "\n" << r.out;
    EXPECT_NE(r.out.find(": 0 errors, 0 warnings"), std::string::npos) << f << "\n" << r.out;
  }
}

TEST(Ilmrc, EveryBundledExampleTaskChecksClean) {
  for (const auto& f : Files("examples")) {
    CliRun r = Ilmrc("check " + f.string());
    EXPECT_EQ(r.status, 0) << f << "\n" << r.out;
    // Also: prose such as "Robot: moro." in a comment is not a robot directive.
    EXPECT_NE(r.out.find(": 0 errors, 0 warnings"), std::string::npos) << f << "\n" << r.out;
  }
}

TEST(Ilmrc, EveryInvalidExampleReportsTheErrorItIsNamedFor) {
  auto files = Files("grammar/examples/invalid");
  ASSERT_GE(files.size(), 10u);
  std::regex expect(R"(expect error \[(\w+)\] line (\d+))");
  for (const auto& f : files) {
    auto text = ilmr::ReadFile(f.string());
    ASSERT_TRUE(text.ok()) << f;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(*text, m, expect))
        << f << " has no `// expect error [Id] line N`";
    CliRun r = Ilmrc("check " + f.string());
    EXPECT_EQ(r.status, 1) << f << "\n" << r.out;
    std::string want = f.filename().string() + ":" + m[2].str() + ":";
    bool found = false;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      if (line.find(want) != std::string::npos && line.find("error:") != std::string::npos &&
          line.find("[" + m[1].str() + "]") != std::string::npos)
        found = true;
    }
    EXPECT_TRUE(found) << f << ": expected [" << m[1] << "] at line " << m[2] << ", got\n" << r.out;
  }
}

TEST(Ilmrc, UnknownCommandPrintsFileLineColAndSuggestion) {
  const TempDir dir("ilmrc-cli");
  const fs::path tmp = dir.Write("unknown.ilmr", "speed(0.3)\n  goahed(3)\n");
  CliRun r = Ilmrc("check " + tmp.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find(tmp.string() + ":2:3: error: unknown command or skill `goahed`"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("did you mean `goahead`?"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[CheckUnknownCommand]"), std::string::npos) << r.out;

  CliRun j = Ilmrc("check --format json " + tmp.string());
  EXPECT_EQ(j.status, 1);
  // One JSON array on stdout; the run merges stderr's summary line into `out`.
  const size_t open = j.out.find('['), close = j.out.rfind(']');
  ASSERT_TRUE(open != std::string::npos && close != std::string::npos) << j.out;
  const auto all = nlohmann::json::parse(j.out.substr(open, close - open + 1));
  ASSERT_TRUE(all.is_array()) << j.out;
  ASSERT_EQ(all.size(), 1u) << j.out;
  EXPECT_EQ(all[0]["id"], "CheckUnknownCommand");
  EXPECT_EQ(all[0]["range"]["start"], (nlohmann::json{{"line", 2}, {"col", 3}}));
  EXPECT_EQ(all[0]["fixit"]["replacement"], "goahead");
}

TEST(Ilmrc, ExitCodesSeparateInputErrorsFromUsageErrors) {
  CliRun missing = Ilmrc("check /nonexistent/task.ilmr");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.out.find("cannot read `/nonexistent/task.ilmr`"), std::string::npos)
      << missing.out;
  EXPECT_NE(missing.out.find("[CliIo]"), std::string::npos) << missing.out;
  EXPECT_EQ(Ilmrc("check --format yaml " + Src("examples/square.ilmr")).status, 2);
  EXPECT_EQ(Ilmrc("frobnicate").status, 2);
  EXPECT_EQ(Ilmrc("check --robot nosuchrobot " + Src("examples/square.ilmr")).status, 2);
  EXPECT_EQ(Ilmrc("--help").status, 0);
}

TEST(Ilmrc, RobotOptionOverridesTheTasksComment) {
  const TempDir dir("ilmrc-cli");
  const fs::path tmp = dir.Write("robot.ilmr", "// robot: workpartner\nturn(d=90,c=0.6)\n");
  // 0.6 1/m is beyond Workpartner's 0.25 but within MoRo's 1.33.
  CliRun wp = Ilmrc("check " + tmp.string());
  EXPECT_EQ(wp.status, 1) << wp.out;
  EXPECT_NE(wp.out.find("[CheckCurvatureAboveMax]"), std::string::npos) << wp.out;
  EXPECT_EQ(Ilmrc("check --robot moro " + tmp.string()).status, 0);
}

TEST(Ilmrc, SkillsOptionTakesOneFolderAndLeavesTheTaskAPositional) {
  const TempDir dir("ilmrc-cli");
  dir.Write("skills/wiggle.ilmr", "Wiggle:\ngoahead(0.2)\ngoahead(-0.2)\n");
  const std::string task = dir.Write("wiggle.ilmr", "w = wiggle\nwait(w)\n");
  CliRun r = Ilmrc("check --skills " + dir.File("skills") + " " + task);
  EXPECT_EQ(r.status, 0) << r.out;
  CliRun without = Ilmrc("check " + task);
  EXPECT_EQ(without.status, 1) << without.out;
}

TEST(Ilmrc, CompileThenDisasmWorksOnEveryValidExample) {
  const TempDir dir("ilmrc-cli");
  for (const auto& f : Files("grammar/examples/valid")) {
    const std::string out = dir.File(f.stem().string() + ".ilmrb");
    CliRun c = Ilmrc("compile " + f.string() + " -o " + out);
    ASSERT_EQ(c.status, 0) << f << "\n" << c.out;
    CliRun d = Ilmrc("disasm " + out);
    EXPECT_EQ(d.status, 0) << f << "\n" << d.out;
    EXPECT_FALSE(d.out.empty());
  }
}

TEST(Ilmrc, DisasmRejectsAGarbageImage) {
  const TempDir dir("ilmrc-cli");
  const std::string tmp = dir.Write("garbage.ilmrb", "ILMRB\0garbage-that-is-not-an-image");
  CliRun r = Ilmrc("disasm " + tmp);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("[ImageInvalid]"), std::string::npos) << r.out;
}

}  // namespace
