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
#include <optional>
#include <sstream>
#include <string>

#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "simulator/world.h"
#include "tests/common/temp_dir.h"
#include "tools/run/run_session.h"

namespace ilmr::testing_support {

// A folder of its own for each test (tests/common/temp_dir.h), removed
// after it.
class TempDirTest : public ::testing::Test {
 protected:
  std::string Path(const std::string& name) const { return tmp_.File(name); }
  std::string Write(const std::string& name, const std::string& text) const {
    return tmp_.Write(name, text);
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
  test::TempDir tmp_{"ilmr-reliability"};
  const std::filesystem::path dir_ = tmp_.Path();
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

// What a loader reported: the sources it read and its diagnostics.
struct Diagnosed {
  SourceManager sm;
  DiagnosticEngine diags;
  bool Has(DiagId id) const {
    for (const auto& d : diags.All())
      if (d.id == id) return true;
    return false;
  }
  std::string Text() const {
    std::string out;
    for (const auto& d : diags.All()) out += FormatText(sm, d) + "\n";
    return out;
  }
};

// A world as sim::LoadWorld gave it, with the diagnostics it reported.
struct LoadedWorld : Diagnosed {
  std::optional<sim::World> world;
};

}  // namespace ilmr::testing_support
