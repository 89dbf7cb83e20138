// BAD-INPUTS T-11: an allocation that fails at allocation N, for every N
// (SQLite's and Lua's fault-point loop). This binary replaces the global
// operator new with one that can be told to fail the Nth allocation of the
// test's thread — once (transient) or from then on (persistent) — and runs
// each path a user runs (compile, image load, robot model, world, a
// simulated run) once per fault point. What must hold at every point:
//   - no crash, no other exception than std::bad_alloc, no hang;
//   - a result is either the result without the fault or the failure is
//     said (std::bad_alloc out of the library; a run says RunAborted and
//     its robot was brought to rest) — never a different result in silence;
//   - after the fault nothing is left broken: the same call without a fault
//     gives the reference result again;
//   - no leak (the sanitizer run's LeakSanitizer checks this binary too).
// The tools' mains turn a std::bad_alloc into `out of memory; stopped
// [CliOutOfMemory]`, exit 2 (ReportOutOfMemory, which allocates nothing).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "../common/source_files.h"
#include "bytecode/compile.h"
#include "bytecode/image.h"
#include "bytecode/verify.h"
#include "model/robot_model.h"
#include "simulator/world.h"
#include "tools/cli_checks.h"
#include "tools/run/run_session.h"

namespace {

// The fault point of this thread: 0 = none; N = the Nth allocation from now
// fails. Persistent: every allocation after it fails too.
thread_local long t_countdown = 0;
thread_local bool t_persistent = false;
thread_local bool t_failing = false;
thread_local long t_allocations = 0;

}  // namespace

// GCC warns on free() of memory from a replaced operator new; both sides
// are malloc/free here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  ++t_allocations;
  if (t_failing || (t_countdown > 0 && --t_countdown == 0)) {
    t_failing = t_persistent;
    throw std::bad_alloc();
  }
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) {
  return ::operator new(n);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace ilmr {
namespace {

// Arms the fault point for one call and disarms it after, however it ends.
class FaultAt {
 public:
  FaultAt(long n, bool persistent) {
    t_countdown = n;
    t_persistent = persistent;
    t_failing = false;
  }
  ~FaultAt() {
    t_countdown = 0;
    t_persistent = false;
    t_failing = false;
  }
  FaultAt(const FaultAt&) = delete;
  FaultAt& operator=(const FaultAt&) = delete;
};

// How many allocations `f` makes without a fault.
template <typename F>
long AllocationsOf(F&& f) {
  const long before = t_allocations;
  f();
  return t_allocations - before;
}

// The fault points to try out of `total`: every one up to `all`, then
// `sampled` more spread evenly over the rest (the same ones every run).
std::vector<long> FaultPoints(long total, long all, long sampled) {
  std::vector<long> out;
  for (long n = 1; n <= std::min(total, all); ++n) out.push_back(n);
  if (total > all) {
    for (long k = 1; k <= sampled; ++k) out.push_back(all + (total - all) * k / (sampled + 1));
  }
  return out;
}

// Runs `attempt` with the fault at each point, transient and persistent:
// it either throws std::bad_alloc or returns what `reference` returns.
// Then once more without a fault: the reference again.
template <typename R, typename F>
void EveryFaultPoint(const R& reference, F&& attempt, long all, long sampled, const char* what) {
  const long total = AllocationsOf([&] { (void)attempt(); });
  ASSERT_GT(total, 0) << what;
  long failed = 0, unaffected = 0;
  for (bool persistent : {false, true}) {
    for (long n : FaultPoints(total, all, sampled)) {
      bool threw = false;
      std::optional<R> got;
      {
        FaultAt fault(n, persistent);
        try {
          got = attempt();
        } catch (const std::bad_alloc&) {
          threw = true;
        }
      }
      if (threw) {
        ++failed;
      } else {
        ++unaffected;
        EXPECT_TRUE(*got == reference)
            << what << ": allocation " << n << (persistent ? " on" : " once")
            << " failed and the result changed without a word";
      }
      EXPECT_TRUE(attempt() == reference) << what << ": broken after the fault at " << n;
      if (::testing::Test::HasFailure()) return;
    }
  }
  EXPECT_GT(failed, 0) << what << ": no fault point reached an allocation";
  ::testing::Test::RecordProperty(std::string(what) + "_allocations", std::to_string(total));
}

std::string Example(const char* name) {
  return (test::SourceDir() / "examples" / name).string();
}

// The compile pipeline (`ilmrc compile`): the program, or "" with an error.
struct Compiled {
  std::optional<Program> program;
  size_t diagnostics = 0;
  bool operator==(const Compiled&) const = default;
};
// (The text is read before: the test's own ReadText goes through a stream,
// which swallows a failed allocation into a short read.)
Compiled CompileText(const std::string& path, const std::string& text) {
  SourceManager sm;
  DiagnosticEngine diags;
  CompileOptions opts;
  opts.skill_dirs = {(test::SourceDir() / "stdlib_skills").string()};
  auto p = CompileSource(sm.Add(path, text), opts, sm, diags);
  Compiled c;
  if (p) c.program = std::move(*p);
  c.diagnostics = diags.All().size();
  return c;
}

TEST(OutOfMemory, CompileFailsCleanlyAtEveryAllocation) {
  for (const char* task : {"fig27_concurrent_doors.ilmr", "test4_obsavoid.ilmr"}) {
    const std::string path = Example(task);
    const std::string text = test::ReadText(path);
    const Compiled ref = CompileText(path, text);
    ASSERT_TRUE(ref.program.has_value()) << task;
    EveryFaultPoint(
        ref, [&] { return CompileText(path, text); }, 4000, 0, task);
  }
}

// An image read and verified (`ilmr-run x.ilmrb`, `ilmrc disasm`).
TEST(OutOfMemory, ImageLoadFailsCleanlyAtEveryAllocation) {
  const std::string path = Example("fig27_concurrent_doors.ilmr");
  const Compiled c = CompileText(path, test::ReadText(path));
  ASSERT_TRUE(c.program.has_value());
  const std::vector<uint8_t> bytes = WriteImage(*c.program);
  auto load = [&]() -> std::string {
    auto p = ReadImage(bytes);
    if (!p) return "refused: " + p.error();
    auto v = Verify(*p);
    return v ? "verified" : "unverified: " + v.error();
  };
  EveryFaultPoint(std::string("verified"), load, 2000, 0, "image");
}

TEST(OutOfMemory, RobotModelAndWorldFailCleanlyAtEveryAllocation) {
  const std::string ini = test::ReadText(test::SourceDir() / "model/models/workpartner.ini");
  auto model = [&]() -> uint64_t {
    SourceManager sm;
    DiagnosticEngine diags;
    return ParseRobotModel(sm, sm.Add("workpartner.ini", ini), diags).Fingerprint() +
           diags.All().size();
  };
  EveryFaultPoint(model(), model, 3000, 0, "robot model");

  const std::string text = test::ReadText(test::SourceDir() / "simulator/worlds/office.world");
  auto world = [&]() -> std::vector<size_t> {
    SourceManager sm;
    DiagnosticEngine diags;
    sim::World w = sim::ParseWorld(sm, sm.Add("office.world", text), diags);
    return {w.walls.size(), w.doors.size(), w.boxes.size(), w.targets.size(), diags.All().size()};
  };
  EveryFaultPoint(world(), world, 3000, 0, "world");
}

// A simulated run (`ilmr-run`): a fault while loading is a std::bad_alloc
// out of RunTask (the main says CliOutOfMemory); a fault inside a tick ends
// the run as RunAborted with the robot brought to rest — never a run that
// goes on as if nothing happened, never a crash.
struct RunOutcome {
  bool completed = false;
  double sim_time = 0;
  double x = 0, y = 0;
  bool operator==(const RunOutcome&) const = default;
};

TEST(OutOfMemory, ARunThatRunsOutOfMemoryStopsTheRobotAndSaysSo) {
  tools::RunOptions opts;
  opts.task = Example("test4_obsavoid.ilmr");
  opts.max_time = 60;
  opts.progress = tools::RunOptions::Progress::None;
  std::string last_why;
  double last_speed = 0;
  auto run = [&]() -> RunOutcome {
    std::ostringstream err;
    tools::RunSummary s = tools::RunTask(opts, err);
    last_why = s.why;
    last_speed = s.final_speed;
    return {s.completed, s.sim_time, s.final_pose.x, s.final_pose.y};
  };
  const RunOutcome ref = run();
  ASSERT_TRUE(ref.completed) << last_why;
  const long total = AllocationsOf(run);
  ASSERT_GT(total, 1000);
  int aborted = 0, refused = 0;
  for (long n : FaultPoints(total, 1000, 500)) {
    bool threw = false;
    RunOutcome got;
    {
      FaultAt fault(n, false);
      try {
        got = run();
      } catch (const std::bad_alloc&) {
        threw = true;
      }
    }
    if (threw) {
      ++refused;
    } else if (!(got == ref)) {
      ++aborted;
      EXPECT_FALSE(got.completed) << "allocation " << n;
      EXPECT_NE(last_why.find("[RunAborted]"), std::string::npos)
          << "allocation " << n << ": the run changed and said " << last_why;
      EXPECT_NE(last_why.find("out of memory"), std::string::npos) << last_why;
      EXPECT_LT(std::fabs(last_speed), 1e-3) << "allocation " << n << ": the robot is not at rest";
    }
    if (HasFailure()) return;
  }
  EXPECT_TRUE(run() == ref);
  EXPECT_GT(aborted, 0) << "no fault point was inside a tick";
  EXPECT_GT(refused, 0) << "no fault point was in loading";
  RecordProperty("run_allocations", std::to_string(total));
}

// The last guard of ilmrc's and ilmr-run's mains allocates nothing: it
// works with every allocation failing.
TEST(OutOfMemory, TheToolsLastGuardNeedsNoMemory) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  int code = 0;
  {
    FaultAt fault(1, true);
    code = tools::ReportOutOfMemory("ilmrc", f);
  }
  EXPECT_EQ(code, 2);
  std::rewind(f);
  char buf[256] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  EXPECT_EQ(std::string(buf, n), "ilmrc: error: out of memory; stopped [CliOutOfMemory]\n");
}

}  // namespace
}  // namespace ilmr
