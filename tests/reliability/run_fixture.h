// What the reliability tests share: a private temporary folder per test
// (TempDirTest), a run of a task in a world through ilmr-run's own code
// path (RunIn), and a shell command under a time bound (Sh) for the tests
// that drive the real ilmrc and ilmr-run binaries.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tools/run/run_session.h"

namespace ilmr::testing_support {

// A folder of its own for each test, removed after it.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("ilmr_reliability_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  }
  // Runs `task` (written to task.ilmr) with the other options of `o`
  // through ilmr-run's code path; what it writes to stderr goes to `err`.
  tools::RunSummary RunIn(tools::RunOptions o, const std::string& task,
                          std::string* err = nullptr) {
    o.task = Write("task.ilmr", task);
    std::ostringstream out;
    tools::RunSummary s = tools::RunTask(o, out);
    if (err != nullptr) *err = out.str();
    return s;
  }
  std::filesystem::path dir_;
};

// A finished shell command: its exit status (-1: killed) and its stdout and
// stderr together.
struct Exec {
  int code = -1;
  std::string out;
};

// Runs `cmd` under `timeout seconds`, so a hang fails the test instead of
// the suite.
inline Exec Sh(const std::string& cmd, int seconds = 60) {
  Exec r;
  FILE* p = popen(("timeout " + std::to_string(seconds) + " " + cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace ilmr::testing_support
