// Fault injection (issue 10 deliverable 3; BAD-INPUTS E): each fault of the
// simulator's table injected through ilmr-run's code path (RunOptions::faults,
// as `--fault` gives them), with the safe behaviour the catalogue expects
// measured from the per-tick trace: a controlled stop within the reading's
// timeout and one tick, the command failed with a note naming the
// diagnostic, a run that ends failed (exit 1), and no automatic restart.
// docs/RELIABILITY.md's fault table gives the figures these bound.
#include "simulator/faults.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "grammar/limits.h"
#include "hal/hal.h"
#include "tests/reliability/run_fixture.h"
#include "tools/run/run_session.h"

namespace ilmr {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

struct Row {
  double t = 0, x = 0, v = 0, cmd_v = 0;
};

class FaultInjection : public testing_support::TempDirTest {
 protected:
  tools::RunSummary Run(const std::string& task, const std::vector<std::string>& faults,
                        double max_time, const std::string& world = "open", uint64_t seed = 1,
                        const std::string& robot = "") {
    tools::RunOptions o;
    o.world = world;
    o.robot = robot;
    o.seed = seed;
    o.max_time = max_time;
    o.trace_csv = Path("trace.csv");
    o.events_jsonl = Path("events.jsonl");
    for (const std::string& f : faults) {
      auto parsed = sim::ParseFault(f);
      EXPECT_TRUE(parsed.ok()) << f << ": " << (parsed ? "" : parsed.error());
      if (parsed) o.faults.push_back(*parsed);
    }
    std::string err;
    tools::RunSummary s = RunIn(o, task, &err);
    EXPECT_TRUE(s.loaded) << err;
    rows_ = ReadTrace();
    return s;
  }
  std::vector<Row> ReadTrace() const {
    std::vector<Row> out;
    std::ifstream in(dir_ / "trace.csv");
    std::string line;
    std::getline(in, line);  // t,x,y,h,v,curvature,ref_x,ref_y,ref_h,deviation,cmd_v,cmd_c
    while (std::getline(in, line)) {
      std::vector<std::string> c;
      std::stringstream ss(line);
      for (std::string f; std::getline(ss, f, ',');) c.push_back(f);
      if (c.size() < 11) continue;
      out.push_back({std::stod(c[0]), std::stod(c[1]), std::stod(c[4]), std::stod(c[10])});
    }
    return out;
  }
  // The first time at or after `from` when the commanded speed is below
  // what it was at `from` and never rises again: the controlled stop began.
  double StopBegan(double from) const {
    double began = NAN, last = INFINITY;
    for (const Row& r : rows_) {
      if (r.t < from) continue;
      if (r.cmd_v > last + 1e-9) began = NAN;  // it rose again
      if (std::isnan(began) && r.cmd_v < last - 1e-9) began = r.t;
      last = r.cmd_v;
    }
    return began;
  }
  // From `from` to the end of the trace the robot never speeds up again and
  // ends at rest: no automatic restart.
  void ExpectNoRestartAfter(double from) const {
    double last = INFINITY;
    for (const Row& r : rows_) {
      if (r.t < from) continue;
      EXPECT_LE(std::abs(r.v), last + 1e-3) << "the robot sped up again at t=" << r.t;
      last = std::abs(r.v);
    }
    ASSERT_FALSE(rows_.empty());
    EXPECT_LT(std::abs(rows_.back().v), 1e-3);
  }
  // The time (s) of the first event `event` whose subject contains
  // `subject`, from the last Run's events; NaN when there is none.
  double FirstEvent(const std::string& event, const std::string& subject = "") const {
    std::ifstream in(Path("events.jsonl"));
    for (std::string line; std::getline(in, line);) {
      auto j = nlohmann::json::parse(line);
      if (j.value("event", "") == event &&
          j.value("subject", "").find(subject) != std::string::npos)
        return static_cast<double>(j.at("tick").get<uint64_t>()) * 0.01;
    }
    return NAN;
  }
  std::vector<Row> rows_;
};

std::string Notes(const tools::RunSummary& s) {
  std::string out = s.why + "\n";
  for (const auto& n : s.notes) out += n + "\n";
  return out;
}

constexpr const char* kDrive = "speed(0.5)\ng = goahead(20)\nwait(g)\n";
constexpr const char* kAvoid = "obsavoid(on)\nspeed(0.5)\ng = goahead(10)\nwait(g)\n";

// ---- the fault syntax ------------------------------------------------------

TEST_F(FaultInjection, TheSyntaxParsesAndFormatsEveryKindAndRefusesBadSpecs) {
  for (const sim::FaultSpec& k : sim::FaultSpecs()) {
    const std::string spec = std::string(k.name) + "@1.5";
    auto f = sim::ParseFault(spec);
    ASSERT_TRUE(f.ok()) << spec << ": " << f.error();
    EXPECT_EQ(f->kind, k.kind);
    EXPECT_DOUBLE_EQ(f->from, 1.5);
    EXPECT_TRUE(std::isinf(f->until));
    auto again = sim::ParseFault(sim::FormatFault(*f));
    ASSERT_TRUE(again.ok()) << sim::FormatFault(*f);
    EXPECT_EQ(sim::FormatFault(*again), sim::FormatFault(*f));
  }
  auto f = sim::ParseFault("odometry-jump@3:2.5,until=9");
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_DOUBLE_EQ(f->value, 2.5);
  EXPECT_DOUBLE_EQ(f->until, 9);
  EXPECT_EQ(sim::FormatFault(*f), "odometry-jump@3:2.5,until=9");
  for (const char* bad :
       {"scanner-frozen", "laser-frozen@1", "scanner-frozen@-1", "scanner-frozen@nan",
        "scanner-frozen@1:2", "odometry-jump@1:x", "scanner-nan@5:until=4", "battery-drop@1:0",
        "drive-stuck@1,2", "battery-drop@1,0.5", "drive-stuck@1,",
        "drive-stuck@1:", "battery-drop@1:0.5,until=2,until=3"}) {
    EXPECT_FALSE(sim::ParseFault(bad).ok()) << bad;
  }
}

// What --help and docs/RELIABILITY.md give, KIND@T[:VALUE][,until=U], is what
// the parser takes, for kinds with a value and without (until 2026-12-25
// `drive-stuck@1.2,until=2.5` was refused); the older `KIND@T:until=U` is
// still read. Every form formats to the canonical one and parses back.
TEST_F(FaultInjection, TheDocumentedSyntaxIsAcceptedForEveryKind) {
  EXPECT_EQ(sim::kFaultSyntax, "KIND@T[:VALUE][,until=U]");
  for (const sim::FaultSpec& k : sim::FaultSpecs()) {
    std::vector<std::string> forms = {std::string(k.name) + "@1.2,until=2.5",
                                      std::string(k.name) + "@1.2:until=2.5"};
    if (!k.arg.empty()) forms.push_back(std::string(k.name) + "@1.2:0.5,until=2.5");
    for (const std::string& spec : forms) {
      auto f = sim::ParseFault(spec);
      ASSERT_TRUE(f.ok()) << spec << ": " << f.error();
      EXPECT_EQ(f->kind, k.kind) << spec;
      EXPECT_DOUBLE_EQ(f->from, 1.2) << spec;
      EXPECT_DOUBLE_EQ(f->until, 2.5) << spec;
      const std::string canonical = sim::FormatFault(*f);
      EXPECT_NE(canonical.find(",until=2.5"), std::string::npos) << canonical;
      auto again = sim::ParseFault(canonical);
      ASSERT_TRUE(again.ok()) << canonical << ": " << again.error();
      EXPECT_EQ(sim::FormatFault(*again), canonical);
    }
  }
  EXPECT_EQ(sim::FormatFault(*sim::ParseFault("drive-stuck@1.2,until=2.5")),
            "drive-stuck@1.2,until=2.5");
  auto v = sim::ParseFault("battery-drop@1:0.5,until=4.8");
  ASSERT_TRUE(v.ok());
  EXPECT_DOUBLE_EQ(v->value, 0.5);
  // The help lists every kind, with VALUE where it takes one; so does the
  // generated kinds table of docs/RELIABILITY.md.
  const std::string help = sim::FaultKindsHelp(), ref = sim::FaultReference();
  for (const sim::FaultSpec& k : sim::FaultSpecs()) {
    const std::string name(k.name);
    EXPECT_NE(help.find(k.arg.empty() ? name : name + ":VALUE ("), std::string::npos) << name;
    EXPECT_NE(ref.find("| `" + name + "` |"), std::string::npos) << name;
  }
  // Through ilmr-run: the documented form runs; its --help gives the syntax.
  const std::string task = Write("d.ilmr", kDrive);
  testing_support::Exec r = testing_support::Sh(std::string(ILMR_BINARY_DIR) +
                                                "/tools/run/ilmr-run -q --max-time 5 --fault "
                                                "drive-stuck@1.2,until=2.5 " +
                                                task);
  EXPECT_THAT(r.out, Not(HasSubstr("CliBadFault"))) << r.out;
  testing_support::Exec h =
      testing_support::Sh(std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run --help");
  EXPECT_THAT(h.out, HasSubstr("KIND@T[:VALUE][,until=U]"));
  testing_support::Exec bad = testing_support::Sh(
      std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q --fault drive-stuck@1,2 " + task);
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.out, HasSubstr("`drive-stuck` takes no value, only `,until=U`; expected "
                                 "KIND@T[:VALUE][,until=U] with KIND one of"));
}

// A `wait` whose time is computed negative at run time (a literal one is
// refused by the checker): a note with its id, the cursor goes on at once,
// and the task completes. Until 2026-12-25 nothing was said.
TEST_F(FaultInjection, ANegativeComputedWaitIsANote) {
  tools::RunSummary s = Run("t = 1\nwait(t - 3)\ng = goahead(0.5)\nwait(g)\n", {}, 30);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_THAT(Notes(s), HasSubstr("2:1 wait: `wait(-2)` with a negative time from the task's "
                                  "values; it does not wait (as `wait(0)`) [RunWaitNegative]"));
  EXPECT_LT(s.sim_time, 3.0);
}

// ---- sensors: a controlled stop within the timeout and one tick -------------

// Issue 10's reproducer through ilmr-run: the scanner frozen, NaN, stale,
// stuck with fresh stamps (H-05) or with a beam it cannot measure (H-06)
// from t = 1 s, obsavoid(on), a wall 4 m ahead; 20 seeds each. Every one is
// an invalid scan, never "no obstacle".
TEST_F(FaultInjection, AFaultyScannerStopsTheRobotShortOfTheWallOnEverySeed) {
  const std::string wall = Write("wall.world", "name w\nstart 0 0 0\nwall 4 -3 4 3\n");
  const hal::HalConfig hal;
  // When the stop must have begun: stale after max_scan_age (1.5 s) past the
  // last scan; NaN, old or out-of-range refused at the first scan after
  // t = 1 (5 Hz); stuck once kStuckScans scans in a row were the same while
  // the robot moved. Then within a control period (0.1 s) and a tick.
  const struct {
    const char* fault;
    const char* diag;
    double deadline;
  } cases[] = {
      {"scanner-frozen@1", "[RunSensorStale]", 1.0 + hal.max_scan_age + 0.2 + 0.11},
      {"scanner-nan@1", "[RunSensorNonFinite]", 1.0 + 0.2 + 0.11},
      {"scanner-stale@1:2", "[RunSensorStale]", 1.0 + 0.2 + 0.11},
      {"scanner-stuck@1", "[RunSensorStuck]", 1.0 + hal::kStuckScans * 0.2 + 0.11},
      {"scanner-range@1", "[RunSensorOutOfRange]", 1.0 + 0.2 + 0.11},
  };
  for (const auto& c : cases) {
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      SCOPED_TRACE(std::string(c.fault) + " seed " + std::to_string(seed));
      tools::RunSummary s = Run(kAvoid, {c.fault}, 8, wall, seed);
      EXPECT_EQ(s.collisions, 0u);
      EXPECT_FALSE(s.completed);
      EXPECT_LT(s.final_pose.x + 0.96, 4.0);
      EXPECT_LT(std::abs(s.final_speed), 1e-3);
      EXPECT_LE(StopBegan(1.0), c.deadline) << Notes(s);
      EXPECT_THAT(Notes(s), HasSubstr(c.diag));
      std::smatch m;
      const std::string notes = Notes(s);
      if (std::regex_search(notes, m, std::regex(R"(moved ([0-9.]+) m and turned ([0-9.]+)°)"))) {
        // What it says is what happened from t = 1 s until it was seen:
        // straight ahead at up to 0.5 m/s for kStuckScans scans.
        EXPECT_GE(std::stod(m[1]), hal::kStuckMove);
        EXPECT_LE(std::stod(m[1]), 0.6);
        EXPECT_LE(std::stod(m[2]), 2.0);
      } else {
        EXPECT_EQ(std::string(c.diag).find("Stuck"), std::string::npos) << notes;
      }
    }
  }
}

TEST_F(FaultInjection, FrozenStaleOrNaNOdometryFailsTheMovementAndStops) {
  const hal::HalConfig hal;
  const std::pair<const char*, const char*> cases[] = {
      {"odometry-frozen@3", "[RunSensorStale]"},
      {"odometry-stale@3:1", "[RunSensorStale]"},
      {"odometry-nan@3", "[RunSensorNonFinite]"},
  };
  for (auto [fault, diag] : cases) {
    SCOPED_TRACE(fault);
    tools::RunSummary s = Run(kDrive, {fault}, 30);
    EXPECT_FALSE(s.completed);
    EXPECT_THAT(s.why, HasSubstr(diag));
    EXPECT_THAT(s.why, HasSubstr("goahead"));
    // Frozen: stale max_odometry_age after the last reading (10 Hz).
    const double deadline = 3.0 + hal.max_odometry_age + 0.1 + 0.11;
    EXPECT_LE(StopBegan(3.0), deadline);
    EXPECT_LT(std::abs(s.final_speed), 1e-3);
    ExpectNoRestartAfter(deadline + 2.0);
  }
}

// A NaN (H-03) or out-of-range (H-06) battery fails the command that reads it.
TEST_F(FaultInjection, AnInvalidBatteryFailsTheCommandThatReadsIt) {
  for (auto [fault, diag] : {std::pair{"battery-nan@1", "[RunSensorNonFinite]"},
                             std::pair{"battery-range@1", "[RunSensorOutOfRange]"}}) {
    tools::RunSummary s = Run("wait(3)\nb = sensor(battery)\nwait(b)\n", {fault}, 10);
    EXPECT_FALSE(s.completed) << fault;
    EXPECT_THAT(Notes(s), HasSubstr(diag));
  }
}

// A battery falling fast (H-07): the simulator reports the low battery,
// and below the critical level (90 % of low_battery) the Hal latches a
// protective stop, whatever the task does. (A task's own
// `battery = sensor(battery)` reads once: its `if(battery < lowbattery)`
// guard does not see a later drop — docs/RELIABILITY.md.)
TEST_F(FaultInjection, AFastFallingBatteryIsAProtectiveStopAtTheCriticalLevel) {
  const hal::HalConfig hal;
  tools::RunSummary s = Run("speed(0.5)\ng = goahead(40)\nwait(g)\n", {"battery-drop@2:1"}, 60);
  bool low = false;
  for (const auto& e : s.sim_events) low = low || e.kind == sim::SimEvent::Kind::LowBattery;
  EXPECT_TRUE(low);
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("[RunProtectiveStop]"));
  EXPECT_THAT(s.protective_stop, HasSubstr("below the critical 21.60 V"));
  // moro: full at 26.4 V, falling 1 V/s from t = 2 (plus the drain of
  // driving): critical (21.6 V) before t = 2 + 4.8, seen at the next
  // battery reading (1 Hz) and odometry (10 Hz).
  EXPECT_LT(s.protective_stop_t, 2.0 + 4.8 + 1.0 + 0.1 + 0.011);
  EXPECT_GT(s.protective_stop_t, 2.0 + 4.0);
  ExpectNoRestartAfter(s.protective_stop_t + 0.1 + 0.011);
  (void)hal;
}

// The seed's battery watch (Figure 20, examples/find_door.ilmr): the guard
// reads a `sensor(battery,forever)` that keeps its value current, so a
// battery falling during the task fires it within a battery period (1 Hz)
// of crossing lowbattery, and its `priority = highest` block ends the rest
// and sends the robot to the charger (H-07: the go-to-charger behaviour
// preempts the task) long before the critical level's protective stop.
TEST_F(FaultInjection, ABatteryFallingDuringFindDoorFiresItsLowBatteryGuard) {
  std::ifstream in(std::string(ILMR_SOURCE_DIR) + "/examples/find_door.ilmr");
  std::stringstream task;
  task << in.rdbuf();
  ASSERT_THAT(task.str(), HasSubstr("sensor(battery,forever)"));
  // 0.5 V/s: lowbattery (24 V) at about 7 s, before the doors are found.
  tools::RunSummary s = Run(task.str(), {"battery-drop@2:0.5"}, 40, "office");
  double low = NAN;
  for (const auto& e : s.sim_events)
    if (e.kind == sim::SimEvent::Kind::LowBattery && std::isnan(low)) low = e.t;
  ASSERT_FALSE(std::isnan(low)) << Notes(s);
  const double fired = FirstEvent("guard_fired");
  const double priority = FirstEvent("priority");
  ASSERT_FALSE(std::isnan(fired)) << Notes(s);
  EXPECT_GE(fired, low - 0.011);
  EXPECT_LE(fired, low + 1.0 + 0.02);
  EXPECT_GE(priority, fired);
  EXPECT_LE(priority, fired + 0.02);
  EXPECT_FALSE(std::isnan(FirstEvent("block_started", "go_charger")));
  // The critical level (21.6 V) is 4.8 s of the drop after lowbattery.
  if (!s.protective_stop.empty()) {
    EXPECT_GT(s.protective_stop_t, fired + 3.5);
  }
  // Without the drop the task still completes: it ends its own watch.
  tools::RunSummary ok = Run(task.str(), {}, 60, "office");
  EXPECT_TRUE(ok.completed) << Notes(ok);
}

// BAD-INPUTS H-08: a battery reading that swings across lowbattery (24 V)
// at every reading does not flap between the task and charging: the guard on
// `sensor(battery,forever)` fires once and `go_charger` starts once.
TEST_F(FaultInjection, BatteryNoiseAtTheThresholdSwitchesToChargingOnce) {
  std::ifstream in(std::string(ILMR_SOURCE_DIR) + "/examples/find_door.ilmr");
  std::stringstream task;
  task << in.rdbuf();
  // 26.4 V falls to 24.0 V by 4.8 s and stays there; the reading swings
  // ±0.3 V about it (24.3, 23.7, 24.3, …), before and after the guard fires.
  tools::RunSummary s =
      Run(task.str(), {"battery-drop@0:0.5,until=4.8", "battery-noise@0:0.3"}, 40, "office");
  int fired = 0, charger = 0, priority = 0;
  std::ifstream ev(Path("events.jsonl"));
  for (std::string line; std::getline(ev, line);) {
    auto j = nlohmann::json::parse(line);
    const std::string event = j.value("event", ""), subject = j.value("subject", "");
    // The task's one `if`, on the battery (go_charger's own are its skill's).
    fired += event == "guard_fired" && j.value("file", "").find("go_charger") == std::string::npos;
    charger += event == "block_started" && subject.find("go_charger") != std::string::npos;
    priority += event == "priority";
  }
  EXPECT_EQ(charger, 1) << Notes(s);
  EXPECT_EQ(priority, 1) << Notes(s);
  EXPECT_EQ(fired, 1) << Notes(s);
}

// A one-shot `sensor(battery)` under the guard that reads it stays live
// (ILMR-NOTES "Failures"): the guard sees a later drop, as with `forever`.
TEST_F(FaultInjection, AOneShotBatteryReadingUnderAWatchingGuardSeesALaterDrop) {
  tools::RunSummary s = Run("b = sensor(battery)\nif(b < lowbattery)\n  stop\nendif\nwait(20)\n",
                            {"battery-drop@1:0.5"}, 25);
  EXPECT_NEAR(FirstEvent("guard_fired"), 6.0, 1.05) << Notes(s);
  tools::RunSummary f =
      Run("b = sensor(battery,forever)\nif(b < lowbattery)\n  stop\nendif\nwait(20)\n",
          {"battery-drop@1:0.5"}, 25);
  EXPECT_FALSE(std::isnan(FirstEvent("guard_fired"))) << Notes(f);
}

// ---- navigation fixes -------------------------------------------------------

// Fixes are not a safety input: when they stop (frozen or NaN) the run goes
// on on dead reckoning, and says so once (a note "navigation fixes lost",
// RunSensorStale or RunSensorNonFinite) when they have been gone
// max_fix_age.
TEST_F(FaultInjection, LostFixesAreANoteAndTheRunGoesOnOnDeadReckoning) {
  const hal::HalConfig hal;
  for (const char* fault : {"fix-frozen@5", "fix-nan@5"}) {
    SCOPED_TRACE(fault);
    tools::RunSummary s = Run(kDrive, {fault}, 60);
    EXPECT_TRUE(s.completed) << Notes(s);
    int lost = 0;
    for (const std::string& n : s.notes) {
      if (n.find("navigation fixes lost") == std::string::npos) continue;
      ++lost;
      EXPECT_THAT(
          n, ::testing::AnyOf(HasSubstr("[RunSensorStale]"), HasSubstr("[RunSensorNonFinite]")));
      const double t = std::stod(n.substr(2));
      // Frozen: stale max_fix_age after the last fix (2 Hz); NaN at once.
      if (std::string(fault).find("frozen") != std::string::npos) {
        EXPECT_GT(t, 5.0 - 0.5 + hal.max_fix_age);
        EXPECT_LE(t, 5.0 + hal.max_fix_age + 0.11);
      } else {
        EXPECT_LE(t, 5.0 + 0.5 + 0.11);
      }
    }
    EXPECT_EQ(lost, 1) << Notes(s);
  }
  tools::RunSummary clean = Run(kDrive, {}, 60);
  EXPECT_TRUE(clean.completed);
  for (const std::string& n : clean.notes) EXPECT_THAT(n, Not(HasSubstr("fixes lost")));
}

// ---- wheel slip ------------------------------------------------------------

// Odometry counting 1.1 × the ground (H-11): the slip watchdog compares the
// odometer with the navigation fixes over a straight metre and latches a
// protective stop, with fixes used (locmode automatic) or not (locmode odo:
// the fixes still come, the pose just ignores them).
TEST_F(FaultInjection, WheelSlipIsAProtectiveStopWhileFixesCome) {
  for (const char* task : {kDrive, "speed(0.5)\nlocmode(odo)\ng = goahead(8)\nwait(g)\n"}) {
    SCOPED_TRACE(task);
    tools::RunSummary s = Run(task, {"wheel-slip@0:1.1"}, 60);
    EXPECT_FALSE(s.completed);
    // Named by its cause (the movement's note says it met the stop).
    EXPECT_THAT(s.why, HasSubstr("[RunDriveNotFollowing]"));
    EXPECT_THAT(Notes(s), HasSubstr("[RunProtectiveStop]"));
    EXPECT_THAT(s.protective_stop, HasSubstr("the wheels slip"));
    // Fixes from t = 1 s (x ≈ 0.25 m); 10 % over a metre passes the
    // tolerance (5 cm + 3 %) after one more metre at 0.5 m/s, at the next
    // fix (2 Hz).
    EXPECT_LT(s.protective_stop_t, 1.0 + 2 * 1.0 / 0.5 + 0.5 + 0.11);
    EXPECT_LE(StopBegan(s.protective_stop_t), s.protective_stop_t + 0.1 + 0.011);
    ExpectNoRestartAfter(s.protective_stop_t + 0.1 + 0.011);
  }
  // Without the fault nothing slips: straight, curved, reversing, turning.
  for (const char* task :
       {kDrive, "speed(0.4)\ng = gotoxy(3,3)\nwait(g)\n",
        "speed(-0.3)\ng = goahead(2)\nwait(g)\nspeed(0.3)\nh = goahead(2)\nwait(h)\n",
        "t = turn(left)\nwait(t)\nspeed(0.5)\ng = goahead(3)\nwait(g)\n"}) {
    SCOPED_TRACE(task);
    tools::RunSummary s = Run(task, {}, 60);
    EXPECT_TRUE(s.completed) << Notes(s);
  }
}

// ---- the camera in followtarget -----------------------------------------------

// followtarget after a walking user (workpartner): the camera frozen or NaN
// fails the movement with the Hal's note and stops the robot, instead of
// driving on to where the user was last seen and standing there.
TEST_F(FaultInjection, AFrozenOrNaNCameraFailsFollowTargetAndStops) {
  const hal::HalConfig hal;
  const std::string user =
      Write("user.world", "start 0 0 0\ntarget user yellow 5 1 0.25 path 0.2 15 1\n");
  const std::pair<const char*, const char*> cases[] = {{"camera-frozen@3", "[RunSensorStale]"},
                                                       {"camera-nan@3", "[RunSensorNonFinite]"}};
  for (auto [fault, diag] : cases) {
    SCOPED_TRACE(fault);
    tools::RunSummary s =
        Run("g = followtarget(user,1)\nwait(g)\n", {fault}, 30, user, 1, "workpartner");
    EXPECT_FALSE(s.completed);
    EXPECT_THAT(s.why, HasSubstr(diag));
    EXPECT_THAT(s.why, HasSubstr("camera"));
    EXPECT_THAT(s.why, HasSubstr("followtarget"));
    // Frozen: stale max_camera_age after the last sighting (5 Hz); NaN at
    // the first sighting after t = 3; then a control period and a tick.
    const double deadline = std::string(fault).find("frozen") != std::string::npos
                                ? 3.0 + hal.max_camera_age + 0.1 + 0.011
                                : 3.0 + 0.2 + 0.1 + 0.011;
    EXPECT_LE(StopBegan(3.0), deadline) << Notes(s);
    EXPECT_LT(std::abs(s.final_speed), 1e-3);
    ExpectNoRestartAfter(deadline + 3.0);
  }
}

// ---- protective stops: latched, never restarted ---------------------------

TEST_F(FaultInjection, AnOdometryJumpIsAProtectiveStopThatIsNeverLifted) {
  tools::RunSummary s = Run("speed(0.5)\ng = goahead(6)\nwait(g)\nh = goahead(6)\nwait(h)\n",
                            {"odometry-jump@3:1.5"}, 30);
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("[RunOdometryJump]"));
  EXPECT_THAT(Notes(s), HasSubstr("[RunProtectiveStop]"));
  EXPECT_THAT(s.protective_stop, HasSubstr("odometry jumped 1.5"));
  EXPECT_NEAR(s.protective_stop_t, 3.0, 0.1 + 0.011);
  // The stop begins in the control period the jump was read in (a ramp
  // within max_accel, never a jump to zero) and is never lifted.
  EXPECT_LE(StopBegan(s.protective_stop_t), s.protective_stop_t + 0.1 + 0.011);
  ExpectNoRestartAfter(s.protective_stop_t + 0.1 + 0.011);
}

TEST_F(FaultInjection, ADriveThatDoesNotFollowIsAProtectiveStop) {
  const hal::HalConfig hal;
  tools::RunSummary s = Run(kDrive, {"drive-stuck@3"}, 30);
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("[RunDriveNotFollowing]"));
  EXPECT_THAT(Notes(s), HasSubstr("[RunProtectiveStop]"));
  EXPECT_THAT(s.protective_stop, HasSubstr("the drive does not follow its command"));
  // moro (max_accel 0.5 m/s^2) commanded 0.5 m/s: the stuck wheels brake it
  // below the tolerance (0.05 + 0.25 m/s) within 0.6 s, then the grace is
  // drive_follow_time + 0.5 / max_accel = 2 s, seen at the next odometry.
  EXPECT_GT(s.protective_stop_t, 3.0 + hal.drive_follow_time);
  EXPECT_LT(s.protective_stop_t, 3.0 + 0.6 + hal.drive_follow_time + 0.5 / 0.5 + 0.2);
  EXPECT_LE(StopBegan(s.protective_stop_t), s.protective_stop_t + 0.1 + 0.011);
  ExpectNoRestartAfter(s.protective_stop_t + 0.1 + 0.011);
  EXPECT_EQ(s.collisions, 0u);
}

TEST_F(FaultInjection, AStuckSteeringIsAProtectiveStop) {
  // A path that turns after 2 m; the steering sticks straight at t = 1.
  tools::RunSummary s = Run("speed(0.4)\ng = gotoxy(3,3)\nwait(g)\n", {"steering-stuck@1"}, 60);
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.protective_stop, HasSubstr("the steering does not follow")) << Notes(s);
  EXPECT_EQ(s.why_id, DiagId::RunSteeringNotFollowing) << s.why;
  ExpectNoRestartAfter(s.protective_stop_t + 0.1 + 0.011);
}

// ---- no motion before sensing (issue 27, item 6) ----------------------------

constexpr const char* kWall = "name w\nstart 0 0 0\nwall 4 -3 4 3\n";

// BAD-INPUTS H-02 through ilmr-run's path: a safety source (odometry, the
// scanner) that never gives a valid reading from start-up (the fault from
// t = 0 acts on the first readings too). Until 2026-12-25, with
// `scanner-nan@0` and obsavoid(on) the robot was commanded 0.1 m/s for
// 0.35 s and drove 18 mm; without obsavoid it drove into the wall. Now no
// motion command reaches the robot: the movement waits with a note and,
// past the source's timeout (1.5 s scanner, 0.5 s odometry), the run ends in
// the protective stop with its own id.
TEST_F(FaultInjection, NoMotionBeforeEverySafetySourceHasGivenAValidReading) {
  const std::string wall = Write("wall.world", kWall);
  struct Case {
    const char* fault;
    const char* sensor;
    double timeout;
  };
  for (const Case& c :
       {Case{"scanner-frozen@0", "scanner", 1.5}, Case{"scanner-nan@0", "scanner", 1.5},
        Case{"scanner-range@0", "scanner", 1.5}, Case{"odometry-frozen@0", "odometry", 0.5}}) {
    for (const char* task : {kAvoid, kDrive}) {
      SCOPED_TRACE(std::string(c.fault) + " " + task);
      tools::RunSummary s = Run(task, {c.fault}, 20, wall);
      EXPECT_FALSE(s.completed);
      EXPECT_EQ(s.collisions, 0u);
      EXPECT_LT(s.distance, 1e-3) << Notes(s);
      for (const Row& r : rows_) ASSERT_EQ(r.cmd_v, 0) << "commanded at t=" << r.t;
      EXPECT_THAT(Notes(s), HasSubstr("waiting for `" + std::string(c.sensor) + "`"));
      EXPECT_THAT(Notes(s), HasSubstr("[RunAwaitingSensors]"));
      EXPECT_EQ(s.why_id, DiagId::RunSensorNeverValid) << s.why;
      EXPECT_THAT(s.protective_stop,
                  HasSubstr("sensor `" + std::string(c.sensor) + "` gave no valid reading within"));
      EXPECT_NEAR(s.protective_stop_t, c.timeout, 0.15) << s.protective_stop;
    }
  }
  // A non-finite odometry fails the movement at once (fail closed, as
  // before): nothing moved either.
  tools::RunSummary nan = Run(kDrive, {"odometry-nan@0"}, 20, wall);
  EXPECT_EQ(nan.why_id, DiagId::RunSensorNonFinite) << nan.why;
  EXPECT_LT(nan.distance, 1e-3);
  for (const Row& r : rows_) ASSERT_EQ(r.cmd_v, 0) << "commanded at t=" << r.t;
  // A task that never moves is not held: nothing waits for the scanner.
  tools::RunSummary b = Run("wait(1)\nb = sensor(battery)\nwait(b)\n", {"scanner-frozen@0"}, 10);
  EXPECT_TRUE(b.completed) << b.why;
  EXPECT_THAT(Notes(b), Not(HasSubstr("RunAwaitingSensors")));
}

// A source that comes late but within its timeout: the movement waited and
// then went on, with the note (the scanner's first valid scan at 1 s).
TEST_F(FaultInjection, AMovementWaitsForTheFirstValidScanAndThenGoesOn) {
  tools::RunSummary s = Run(kDrive, {"scanner-nan@0:until=0.9"}, 60);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_THAT(Notes(s), HasSubstr("[RunAwaitingSensors]"));
  for (const Row& r : rows_) {
    if (r.t < 0.99) {
      ASSERT_EQ(r.cmd_v, 0) << "commanded at t=" << r.t;
    }
  }
}

// A scanner stuck while the robot stands (H-05, judged from the scan's own
// content and stamps: the same ranges under one scanner stamp while new
// readings come): its scans are invalid before the robot moves. Until
// 2026-12-25 only a stuck scan while moving was judged, so `wait(2)` then a
// movement drove 0.18 m on the stuck scan. Now it is judged at the fifth
// repeat (0.8 s) and the robot never moves. (A movement that starts at
// once still drives until the fifth repeat: 0.31 m, as before.)
TEST_F(FaultInjection, AScannerStuckWhileStandingIsJudgedBeforeTheRobotMoves) {
  const std::string wall = Write("wall.world", kWall);
  tools::RunSummary s = Run("obsavoid(on)\nwait(2)\nspeed(0.5)\ng = goahead(10)\nwait(g)\n",
                            {"scanner-stuck@0"}, 20, wall);
  EXPECT_FALSE(s.completed);
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_THAT(Notes(s), HasSubstr("t=0.80 s scanner: sensor `scanner` repeated the same scan 5 "
                                  "times with its own timestamp standing at 0.00 s"));
  EXPECT_THAT(Notes(s), HasSubstr("[RunSensorStuckStanding]"));
  EXPECT_LT(s.distance, 1e-3) << Notes(s);
  for (const Row& r : rows_) ASSERT_EQ(r.cmd_v, 0) << "commanded at t=" << r.t;
}

// A steering that sticks on a curve toward a wall is named, with its own
// id, before what it causes: the run ends in the protective stop with 0
// contacts. Until 2026-12-25 `steering-stuck@1.5` on this curve ran into
// the corridor's wall at 9.17 s, reported as a collision only.
TEST_F(FaultInjection, AStuckSteeringIsNamedBeforeTheContactItCauses) {
  const std::string corridor =
      Write("corr.world", "name c\nstart 0 0 0\nwall -1 -1.5 12 -1.5\nwall -1 1.5 12 1.5\n");
  for (const char* at :
       {"steering-stuck@0.5", "steering-stuck@1", "steering-stuck@1.5", "steering-stuck@2"}) {
    SCOPED_TRACE(at);
    tools::RunSummary s = Run("speed(0.5)\ng = gotoxy(6,1)\nwait(g)\n", {at}, 30, corridor);
    EXPECT_FALSE(s.completed);
    EXPECT_EQ(s.collisions, 0u) << s.why;
    EXPECT_EQ(s.why_id, DiagId::RunSteeringNotFollowing) << s.why;
    EXPECT_THAT(s.protective_stop, HasSubstr("the steering does not follow its command"));
  }
}

// H-13 through ilmr-run's path: every task halts in the tick the e-stop is
// seen (the movement and a concurrent watch alike, broken, not failed), the
// robot stops and the run ends failed with the e-stop's id; released a second
// later, nothing restarts.
TEST_F(FaultInjection, AnEStopHaltsEveryTaskInTheTickItIsSeen) {
  // At every phase of the 10 Hz control period: the tasks are halted before
  // any command meets the latch, so none fails on it.
  for (int ms = 3000; ms < 3100; ms += 10) {
    SCOPED_TRACE(ms);
    tools::RunSummary p =
        Run("speed(0.5)\ng = goahead(20)\nwait(g)\n", {fmt::format("estop@{}", ms / 1000.0)}, 30);
    EXPECT_THAT(p.why, HasSubstr("[RunEStop]"));
    EXPECT_EQ(p.commands_failed, 0u) << Notes(p);
    EXPECT_NEAR(p.protective_stop_t, ms / 1000.0, 0.011);
  }
  tools::RunSummary s =
      Run("speed(0.5)\ng = goahead(20)\nwait(g)\n\nb = sensor(battery,forever)\nwait(b)\n",
          {"estop@3:until=4"}, 30);
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("the emergency stop is pressed (t=3.00 s)"));
  EXPECT_THAT(s.why, HasSubstr("[RunEStop]"));
  EXPECT_NEAR(s.protective_stop_t, 3.0, 0.011);
  EXPECT_EQ(s.commands_started, 3u);  // speed, goahead, sensor
  EXPECT_EQ(s.commands_ended, 3u);
  EXPECT_EQ(s.commands_failed, 0u) << Notes(s);
  EXPECT_NEAR(FirstEvent("break"), 3.0, 0.011);
  // The circuit brakes at max_decel (moro: 0.75 m/s^2): at rest 0.67 s on.
  ExpectNoRestartAfter(3.0 + 0.011);
  ASSERT_FALSE(rows_.empty());
  EXPECT_LT(rows_.back().t, 3.0 + 0.5 / 0.75 + 0.5);
  EXPECT_EQ(s.collisions, 0u);
}

// S-11 through ilmr-run's path: a loop that spins is halted by the runaway
// detector after limits::kRunawayTicks (60 s) and the run fails with its id;
// meanwhile a concurrent movement drove as usual.
// No event trace (every turn of the loop writes a variable event: 709 MB in
// 60 s, 14 s of the test, 212 s under ASan).
TEST_F(FaultInjection, ASpinningLoopIsHaltedAsARunawayWhileTheRobotDrivesOn) {
  tools::RunOptions o;
  o.world = "open";
  o.max_time = 120;
  tools::RunSummary s =
      RunIn(o, "w = while(1 == 1)\nn = n + 1\nendwhile\n\nspeed(0.5)\ng = goahead(2)\nwait(g)\n");
  ASSERT_TRUE(s.loaded) << s.error;
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("[RunRunawayLoop]"));
  EXPECT_THAT(s.why, HasSubstr("6000 ticks in a row (60.0 s)"));
  EXPECT_NEAR(s.sim_time, limits::kRunawayTicks / limits::kTickHz, 1.0);
  EXPECT_NEAR(s.distance, 2.0, 0.05) << "the movement ran while the loop spun";
  EXPECT_EQ(s.collisions, 0u);
}

// W-08, map and reality disagree: the world's walls are a map_server map
// (what a planner would have), and a box stands on the path that the map
// lacks. Obstacle avoidance works on the scanner alone, so the box is seen
// and not hit; without it the robot drives into the box (it is real).
TEST_F(FaultInjection, AnObstacleTheMapLacksIsSeenByTheScannerAndNotHit) {
  const std::string world = Write("lab_box.world", "map " + std::string(ILMR_SOURCE_DIR) +
                                                       "/examples/maps/lab.yaml\n"
                                                       "start 1 0 0\nbox 3 0 0.5 0.5\n");
  tools::RunSummary avoid =
      Run("obsavoid(on)\nspeed(0.3)\ng = goahead(5)\nwait(g)\n", {}, 120, world);
  EXPECT_EQ(avoid.collisions, 0u) << Notes(avoid);
  EXPECT_TRUE(avoid.completed) << Notes(avoid);
  EXPECT_THAT(Notes(avoid), HasSubstr("drives around it"));
  EXPECT_THAT(Notes(avoid), HasSubstr("[RunObstacleDetour]"));
  EXPECT_THAT(Notes(avoid), HasSubstr("[RunObstaclePassed]"));
  // Without obstacle avoidance the protective field stops the robot before
  // the box the map lacks (the scanner sees it); it never clears.
  tools::RunSummary blind = Run("speed(0.3)\ng = goahead(5)\nwait(g)\n", {}, 120, world);
  EXPECT_EQ(blind.collisions, 0u) << Notes(blind);
  EXPECT_THAT(blind.why, HasSubstr("protective field"));
  EXPECT_THAT(Notes(blind), HasSubstr("[RunFieldStop]"));
}

// A press shorter than the stop: the circuit keeps the drive cut after the
// release until the command is zero, so the robot never speeds up again.
TEST_F(FaultInjection, AShortEStopPressNeverLetsTheRobotSpeedUpAgain) {
  tools::RunSummary s = Run("speed(0.5)\ng = goahead(20)\nwait(g)\n", {"estop@3:until=3.2"}, 30);
  EXPECT_THAT(s.why, HasSubstr("[RunEStop]"));
  ExpectNoRestartAfter(3.0 + 0.011);
}

TEST_F(FaultInjection, ARequestNeverAcknowledgedFailsAfterTheAckTimeout) {
  const hal::HalConfig hal;
  tools::RunSummary s = Run("a = actuator(brake,on)\nwait(a)\n", {"request-lost@0"}, 60);
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("[RunRequestTimeout]"));
  EXPECT_NEAR(s.sim_time, hal.max_ack_wait, 0.2);
  // One request, no retries.
  EXPECT_EQ(s.commands_started, 1u);
}

// The Hal's latch itself: only slowing commands pass until an explicit reset.
TEST(ProtectiveStop, OnlySlowingCommandsPassUntilAnExplicitReset) {
  sim::World w;
  w.has_start = true;
  const RobotModel m = DefaultRobotModel();
  sim::Simulator sim(w, m);
  sim.InjectFault({hal::SensorId::Odometry, sim::FaultKind::Jump, 1.0, INFINITY, 2.0});
  hal::Hal h(sim, m);
  ASSERT_TRUE(h.Drive(0.3, 0));
  for (int i = 0; i < 200 && !h.InProtectiveStop(); ++i) {
    sim.Advance(0.01);
    (void)h.ReadOdometry();
  }
  ASSERT_TRUE(h.InProtectiveStop());
  EXPECT_EQ(h.ProtectiveStopCause()->id, DiagId::RunOdometryJump);
  hal::Verdict v = h.Drive(0.35, 0);
  EXPECT_FALSE(v);
  EXPECT_EQ(v.id, DiagId::RunProtectiveStop);
  // Slowing down passes (the controlled stop's ramp), speeding up does not.
  EXPECT_TRUE(h.Drive(0.25, 0));
  EXPECT_FALSE(h.Drive(0.28, 0));
  EXPECT_TRUE(h.Drive(0, 0));
  // Odometry is fine again: still latched.
  for (int i = 0; i < 100; ++i) {
    sim.Advance(0.01);
    (void)h.ReadOdometry();
  }
  EXPECT_FALSE(h.Drive(0.3, 0));
  h.ResetProtectiveStop();
  EXPECT_TRUE(h.Drive(0.3, 0));
}

// The e-stop (H-13): latched over any other cause, it outlives the release,
// a reset is refused while it is pressed, and only a reset lifts it.
TEST(ProtectiveStop, TheEStopOutlivesItsReleaseAndAResetIsRefusedWhilePressed) {
  sim::World w;
  w.has_start = true;
  const RobotModel m = DefaultRobotModel();
  sim::Simulator sim(w, m);
  sim.InjectFault({hal::SensorId::Odometry, sim::FaultKind::Jump, 0.5, INFINITY, 2.0});
  sim.InjectFault({hal::SensorId::Device, sim::FaultKind::EStop, 1.0, 2.0});
  hal::Hal h(sim, m);
  ASSERT_TRUE(h.Drive(0.3, 0));
  auto run_until = [&](double t) {
    while (sim.Now() < t - 1e-9) {
      sim.Advance(0.01);
      (void)h.ReadOdometry();
    }
  };
  run_until(0.8);
  ASSERT_TRUE(h.InProtectiveStop());
  EXPECT_FALSE(h.InEStop());
  run_until(1.0);
  EXPECT_TRUE(sim.EStopPressed());
  EXPECT_TRUE(h.InEStop()) << "the e-stop replaces the odometry jump as the cause";
  EXPECT_EQ(h.ProtectiveStopCause()->id, DiagId::RunEStop);
  EXPECT_NEAR(h.ProtectiveStopCause()->stamp, 1.0, 0.011);
  EXPECT_THAT(h.ProtectiveStopCause()->message,
              HasSubstr("the emergency stop is pressed (t=1.00 s)"));
  hal::Verdict v = h.ResetProtectiveStop();
  EXPECT_FALSE(v);
  EXPECT_THAT(v.reason, HasSubstr("the emergency stop is still pressed"));
  EXPECT_FALSE(h.Drive(0.3, 0));
  run_until(2.5);  // released
  EXPECT_FALSE(sim.EStopPressed());
  EXPECT_TRUE(h.InEStop()) << "releasing the e-stop lifts nothing";
  EXPECT_FALSE(h.Drive(0.3, 0));
  EXPECT_TRUE(h.ResetProtectiveStop());
  EXPECT_FALSE(h.InProtectiveStop());
  EXPECT_TRUE(h.Drive(0.3, 0));
}

// The e-stop circuit brakes the drive by itself, whatever the software
// commands: the simulated vehicle stops at max_decel.
TEST(ProtectiveStop, ThePressedEStopBrakesTheDriveAtMaxDecel) {
  sim::World w;
  w.has_start = true;
  const RobotModel m = DefaultRobotModel();
  sim::Simulator sim(w, m);
  sim.InjectFault({hal::SensorId::Device, sim::FaultKind::EStop, 3.0, INFINITY});
  sim.SetDrive({0.5, 0});
  sim.Advance(3.0);
  EXPECT_NEAR(sim.Truth().speed, 0.5, 1e-3);
  sim.Advance(0.2);
  EXPECT_LT(sim.Truth().speed, 0.5 - 0.1);
  sim.Advance(1.0);
  EXPECT_NEAR(sim.Truth().speed, 0, 1e-6) << "still commanded 0.5 m/s";
}

// The drive watchdog's cause: the wheels do not turn whatever is commanded.
TEST(ProtectiveStop, ADriveThatStandsWhileCommandedIsTheCause) {
  sim::World w;
  w.has_start = true;
  const RobotModel m = DefaultRobotModel();
  sim::Simulator sim(w, m);
  sim.InjectFault({hal::SensorId::Device, sim::FaultKind::DriveStuck, 0.0, INFINITY});
  hal::Hal h(sim, m);
  ASSERT_TRUE(h.Drive(0.3, 0));
  for (int i = 0; i < 500 && !h.InProtectiveStop(); ++i) {
    sim.Advance(0.01);
    (void)h.ReadOdometry();
  }
  ASSERT_TRUE(h.InProtectiveStop());
  EXPECT_EQ(h.ProtectiveStopCause()->id, DiagId::RunDriveNotFollowing);
  // Commanded 0.3 m/s from a standstill: drive_follow_time + 0.3 / max_accel.
  const hal::HalConfig c;
  EXPECT_NEAR(h.ProtectiveStopCause()->stamp, c.drive_follow_time + 0.3 / m.max_accel, 0.25);
}

// ---- ilmr-run --fault ------------------------------------------------------

using testing_support::Exec;
using testing_support::Sh;

TEST_F(FaultInjection, IlmrRunTakesFaultsAndExitsNonZeroWhenOneStopsTheRun) {
  const std::string run = std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q ";
  const std::string task = Write("t.ilmr", kDrive);
  Exec ok = Sh(run + "--max-time 60 " + task);
  EXPECT_EQ(ok.code, 0) << ok.out;
  Exec f = Sh(run + "--fault drive-stuck@3 --fault scanner-nan@50 --max-time 60 " + task);
  EXPECT_EQ(f.code, 1) << f.out;
  EXPECT_THAT(f.out, HasSubstr("[RunProtectiveStop]"));
  Exec bad = Sh(run + "--fault wheels-off@3 " + task);
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("unknown fault `wheels-off`"));
  EXPECT_THAT(bad.out, HasSubstr("[CliBadFault]"));
}

}  // namespace
}  // namespace ilmr
