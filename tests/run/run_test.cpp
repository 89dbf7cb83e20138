// ilmr-run end to end: bundled examples and grammar examples in suitable
// worlds, exit codes (0 completed, 1 failed, 2 input errors), report fields,
// and the same seed giving the identical trace file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "bytecode/compile.h"
#include "model/robot_model.h"
#include "tests/common/temp_dir.h"
#include "tools/ilmrc_driver.h"
#include "tools/run/run_session.h"

namespace ilmr::tools {
namespace {

namespace fs = std::filesystem;

std::string Src(const std::string& rel) {
  return std::string(ILMR_SOURCE_DIR) + "/" + rel;
}

// The test process's folder for inputs and outputs, removed at exit.
const fs::path& TempDir() {
  static const test::TempDir dir("ilmr-run-tests");
  return dir.Path();
}

std::string Write(const std::string& name, const std::string& text) {
  fs::path p = TempDir() / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Exec {
  int code = -1;
  std::string out;
};

Exec RunCli(const std::string& args) {
  std::string cmd = std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q " + args + " 2>&1";
  Exec r;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

RunSummary RunLib(RunOptions o) {
  std::ostringstream err;
  RunSummary s = RunTask(o, err);
  EXPECT_TRUE(s.loaded) << err.str();
  return s;
}

TEST(RunSession, ShortTaskCompletesAndComesBack) {
  RunOptions o;
  o.task = Src("examples/short_task.ilmr");
  RunSummary s = RunLib(o);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_EQ(s.world, "open");
  EXPECT_EQ(s.robot, "moro");
  EXPECT_NEAR(s.final_pose.x, 0, 0.2);
  EXPECT_NEAR(s.final_pose.y, 0, 0.2);
  // Four 1.2 m straights and four quarter arcs of radius 2.
  EXPECT_NEAR(s.distance, 4 * 1.2 + 4 * 3.14159, 0.3);
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_LT(s.max_deviation, 0.1);
  EXPECT_EQ(s.commands_started, s.commands_ended);
  EXPECT_EQ(s.commands_started, 10u);
}

TEST(RunSession, WorldComment) {
  EXPECT_EQ(WorldComment("// robot: moro\n// World: Office\ngoahead(1)\n"), "office");
  EXPECT_EQ(WorldComment("// a task\n\n// world: yard\n"), "yard");
  EXPECT_EQ(WorldComment("goahead(1)\n// world: yard\n"), "");
  // Prose that mentions a world is not a directive.
  EXPECT_EQ(WorldComment("// drive through the world: yard or office\n"), "");
  EXPECT_EQ(RobotComment("// Robot: workpartner\n"), "workpartner");
}

TEST(RunSession, MaxTimeReachedIsAFailure) {
  RunOptions o;
  o.task = Write("long.ilmr", "goahead(30)\n");
  o.max_time = 5;
  RunSummary s = RunLib(o);
  EXPECT_FALSE(s.completed);
  EXPECT_NE(s.why.find("--max-time"), std::string::npos) << s.why;
  // Then a controlled stop: the summary is taken with the robot at rest.
  EXPECT_GT(s.sim_time, 5.05);
  EXPECT_LT(s.sim_time, 5 + 5);
  EXPECT_NEAR(s.final_speed, 0, 1e-3);
}

// Issue 7, item 6: the run ends with the robot at rest; the final pose is the
// pose where it stands.
TEST(RunSession, EndsAtRestAfterTheLastMovement) {
  RunOptions o;
  o.task = Write("rest.ilmr", "speed(0.5)\ngoahead(2)\n");
  RunSummary s = RunLib(o);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_speed, 0, 1e-3);
  EXPECT_NEAR(s.final_pose.x, 2, 0.15);
  EXPECT_NEAR(s.distance, 2, 0.15);
}

TEST(RunSession, EndsAtRestAfterABreak) {
  RunOptions o;
  o.task = Write("brk.ilmr", "speed(0.5)\ngoahead(10)\nwait(3)\nbreak\n");
  RunSummary s = RunLib(o);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_speed, 0, 1e-3);
  // The break came at 3 s; the controlled stop takes a moment beyond it.
  EXPECT_GT(s.sim_time, 3.05);
  EXPECT_LT(s.final_pose.x, 2.5);
}

// Item 5: a cursor waiting for what nothing can set is a stall, never
// "completed"; the CLI exits 1 naming the line.
TEST(RunSession, StallIsAFailureNamingTheLine) {
  const std::string task = Write("stall.ilmr",
                                 "x = sensor(battery)\n"
                                 "if(x < 1)\n"
                                 "  low = 1\n"
                                 "endif\n"
                                 "wait(low)\n"
                                 "goahead(1)\n");
  RunOptions o;
  o.task = task;
  RunSummary s = RunLib(o);
  EXPECT_FALSE(s.completed);
  EXPECT_TRUE(s.stalled);
  EXPECT_NE(s.why.find("stalled at 5:1"), std::string::npos) << s.why;
  EXPECT_NE(s.why.find("`low`"), std::string::npos) << s.why;
  EXPECT_LT(s.sim_time, 5);  // not at --max-time
  Exec e = RunCli(task);
  EXPECT_EQ(e.code, 1) << e.out;
  EXPECT_EQ(e.out.find("completed\n"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("not completed: stalled at 5:1"), std::string::npos) << e.out;
}

// Item 4 in the simulator: stop / wait(3) / cont pauses the movement three
// seconds and the movement then finishes from where the robot stood.
TEST(RunSession, StopWaitContPausesAndResumes) {
  RunOptions plain;
  plain.task = Write("go.ilmr", "speed(0.5)\ng = goahead(3)\nwait(g)\n");
  RunSummary a = RunLib(plain);
  RunOptions paused;
  paused.task =
      Write("pause.ilmr", "speed(0.5)\ng = goahead(3)\nwait(2)\nstop\nwait(3)\ncont\nwait(g)\n");
  RunSummary b = RunLib(paused);
  ASSERT_TRUE(a.completed) << a.why;
  ASSERT_TRUE(b.completed) << b.why;
  EXPECT_NEAR(b.final_pose.x, 3, 0.15);
  EXPECT_NEAR(b.distance, 3, 0.15);
  // Three seconds standing plus a deceleration and an acceleration.
  EXPECT_GT(b.sim_time, a.sim_time + 2.5);
  EXPECT_LT(b.sim_time, a.sim_time + 6);
}

TEST(RunSession, RuntimeRefusalIsAFailureSayingWhy) {
  RunOptions o;
  o.task = Write("refuse.ilmr", "v = 1.5\nspeed(v)\ngoahead(1)\n");
  RunSummary s = RunLib(o);
  EXPECT_FALSE(s.completed);
  EXPECT_NE(s.why.find("RunSpeedAboveMax"), std::string::npos) << s.why;
}

TEST(RunSession, CollisionIsAFailure) {
  RunOptions o;
  // The protective field would stop the robot before the wall: a model
  // without it lets it touch.
  std::string model(*BundledRobotText("moro"));
  model.insert(model.find("[PARAMETERS]\n") + 13, "field 0\n");
  o.robot = Write("nofield.ini", model);
  o.world = Write("wall.world", "name wall\nstart 0 0 0\nwall 2 -2 2 2\n");
  o.task = Write("crash.ilmr", "goahead(5)\n");
  RunSummary s = RunLib(o);
  EXPECT_FALSE(s.completed);
  EXPECT_GE(s.collisions, 1u);
  EXPECT_NE(s.why.find("collision"), std::string::npos);
  // With the field (the default) it stops short and touches nothing.
  o.robot = "moro";
  o.max_time = 10;
  RunSummary field = RunLib(o);
  EXPECT_EQ(field.collisions, 0u);
}

TEST(RunSession, ImageRunsLikeItsSource) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto p = CompileFile(Src("examples/short_task.ilmr"), {}, sm, diags);
  ASSERT_TRUE(p) << p.error();
  const std::string image = (TempDir() / "short.ilmrb").string();
  ASSERT_TRUE(WriteImageFile(*p, image));
  RunOptions a, b;
  a.task = Src("examples/short_task.ilmr");
  b.task = image;
  RunSummary sa = RunLib(a), sb = RunLib(b);
  EXPECT_TRUE(sb.completed) << sb.why;
  EXPECT_DOUBLE_EQ(sa.sim_time, sb.sim_time);
  EXPECT_DOUBLE_EQ(sa.final_pose.x, sb.final_pose.x);
}

TEST(RunSession, ImageForAnotherRobotWarnsAndBadImageIsAnInputError) {
  SourceManager sm;
  DiagnosticEngine diags;
  CompileOptions wp;
  wp.robot = "diffdrive";
  auto p = CompileFile(Src("examples/short_task.ilmr"), wp, sm, diags);
  ASSERT_TRUE(p) << p.error();
  const std::string image = (TempDir() / "short_dd.ilmrb").string();
  ASSERT_TRUE(WriteImageFile(*p, image));
  RunOptions o;
  o.task = image;  // run on the default robot, moro
  o.max_time = 1;
  std::ostringstream err;
  RunTask(o, err);
  EXPECT_NE(err.str().find("[ImageModelMismatch]"), std::string::npos) << err.str();

  const std::string bad = Write("bad.ilmrb", "ILMRB-not-really-an-image");
  RunOptions b;
  b.task = bad;
  std::ostringstream err2;
  RunSummary s = RunTask(b, err2);
  EXPECT_FALSE(s.loaded);
  EXPECT_NE(err2.str().find("bad.ilmrb:1:1: error: cannot load the program image"),
            std::string::npos)
      << err2.str();
  EXPECT_NE(err2.str().find("[ImageInvalid]"), std::string::npos) << err2.str();
}

// BAD-INPUTS W-06: a task that looks for the charger in a world without one
// is warned about at load, at the command that looks (here go_charger's).
TEST(RunSession, ATaskThatLooksForTheChargerInAWorldWithoutOneIsWarned) {
  const std::string task = Write("charge.ilmr", "speed(0.3)\ngo_charger\n");
  for (auto [world, warned] : {std::pair{"open", true}, std::pair{"dock", false}}) {
    RunOptions o;
    o.task = task;
    o.world = world;
    o.max_time = 0.5;
    std::ostringstream err;
    RunTask(o, err);
    EXPECT_EQ(err.str().find("[WorldNoCharger]") != std::string::npos, warned)
        << world << err.str();
    if (warned) {
      EXPECT_NE(err.str().find("go_charger.ilmr:"), std::string::npos) << err.str();
      EXPECT_NE(err.str().find("world `open` has none"), std::string::npos) << err.str();
    }
  }
}

TEST(RunSession, SameSeedGivesTheIdenticalTrace) {
  auto trace = [](uint64_t seed, const std::string& name) {
    RunOptions o;
    o.task = Src("examples/short_task.ilmr");
    o.seed = seed;
    o.trace_csv = (TempDir() / name).string();
    RunLib(o);
    return Slurp(o.trace_csv);
  };
  const std::string a = trace(7, "a.csv"), b = trace(7, "b.csv"), c = trace(8, "c.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(a.substr(0, a.find('\n')),
            "t,x,y,h,v,curvature,ref_x,ref_y,ref_h,deviation,cmd_v,cmd_c");
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(IlmrRun, ExitCodesAndOutputs) {
  const fs::path d = TempDir();
  const std::string report = (d / "r.json").string(), plot = (d / "p.svg").string();
  const std::string events = (d / "e.jsonl").string();
  Exec ok = RunCli("--report " + report + " --plot " + plot + " --events " + events + " " +
                   Src("examples/short_task.ilmr"));
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("completed"), std::string::npos);
  const std::string r = Slurp(report);
  for (const char* key :
       {"\"completed\": true", "\"sim_time_s\"", "\"distance_m\"", "\"final_pose\"", "\"h_deg\"",
        "\"collisions\": 0", "\"max_deviation_m\""}) {
    EXPECT_NE(r.find(key), std::string::npos) << key << "\n" << r;
  }
  EXPECT_NE(Slurp(plot).find("<svg"), std::string::npos);
  EXPECT_NE(Slurp(events).find("\"event\":\"task_ended\""), std::string::npos);

  Exec fail = RunCli("--max-time 2 " + Src("examples/short_task.ilmr"));
  EXPECT_EQ(fail.code, 1) << fail.out;

  Exec bad = RunCli(Write("bad.ilmr", "goahed(1)\n"));
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("bad.ilmr:1:1: error:"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("[Check"), std::string::npos) << bad.out;

  EXPECT_EQ(RunCli("--no-such-option x.ilmr").code, 2);
  EXPECT_EQ(RunCli((d / "missing.ilmr").string()).code, 2);
  EXPECT_EQ(RunCli("--world nowhere " + Src("examples/short_task.ilmr")).code, 2);
}

TEST(IlmrRun, GrammarExamplesInTheOpenWorld) {
  for (const char* f :
       {"cmd_goahead.ilmr", "cmd_advancestop.ilmr", "cmd_use.ilmr", "cmd_speed.ilmr",
        "cmd_locate.ilmr", "cmd_actuator.ilmr", "cmd_locmode.ilmr", "cmd_record.ilmr"}) {
    Exec e = RunCli("--max-time 120 " + Src(std::string("grammar/examples/valid/") + f));
    EXPECT_EQ(e.code, 0) << f << "\n" << e.out;
  }
}

// ---- motion fidelity (issue 9) ----

// The rounded square on MoRo completes on every seed: the controller steps
// from its own last command (not the lagging measurement), readings are
// brought forward to the control instant, a movement ends only when the
// robot has stopped (so the next one pre-steers) and the wheel holds the end
// curvature while braking. Before, 4 of 5 seeds ended "1.01 m from its path".
TEST(Motion, SquareOnMoroCompletesOnTenSeeds) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    RunOptions o;
    o.task = Src("examples/square.ilmr");
    o.robot = "moro";
    o.seed = seed;
    RunSummary s = RunLib(o);
    EXPECT_TRUE(s.completed) << "seed " << seed << ": " << s.why;
    EXPECT_LT(s.max_deviation, 0.1) << "seed " << seed;
    EXPECT_NEAR(s.final_pose.x, 0, 0.15) << "seed " << seed;
    EXPECT_NEAR(s.final_pose.y, 0, 0.15) << "seed " << seed;
  }
}

// Item 6: the report's max_deviation_m is the *true* pose's distance from the
// reference path; the estimate's is reported beside it. On dead reckoning
// only, the estimate stays on the path while the robot drifts off it.
TEST(Motion, ReportedDeviationIsTheTruePoses) {
  RunOptions o;
  o.task = Write("odo.ilmr", "locmode(odo)\nspeed(0.6)\ngoahead(30)\n");
  o.seed = 3;
  RunSummary s = RunLib(o);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_LT(s.max_estimated_deviation, 0.02);
  EXPECT_GT(s.max_deviation, 0.1);
  const std::string r = FormatReportJson(s, o);
  EXPECT_NE(r.find("\"max_estimated_deviation_m\""), std::string::npos) << r;
  EXPECT_NE(FormatSummary(s).find("(true pose; estimated"), std::string::npos);
}

// ---- issue 17: reaction latency through the whole stack, and the real-time loop ----

// The commanded speed (cmd_v) of every tick of a --trace file, by tick
// (row k is the state after tick k: t = k × 10 ms).
std::vector<double> CmdSpeeds(const std::string& csv) {
  std::vector<double> out{0};
  std::istringstream in(Slurp(csv));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cols.push_back(c);
    out.push_back(cols.size() > 10 && !cols[10].empty() ? std::stod(cols[10]) : 0);
  }
  return out;
}

// The tick of the first event `kind` (with `subject`, if given) in an --events file.
uint64_t EventTick(const std::string& jsonl, const std::string& kind,
                   const std::string& subject = "") {
  std::istringstream in(Slurp(jsonl));
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    if (j.value("event", "") == kind && (subject.empty() || j.value("subject", "") == subject))
      return j["tick"].get<uint64_t>();
  }
  return UINT64_MAX;
}

struct Traced {
  RunSummary s;
  std::vector<double> v;
  std::string events;
};
Traced RunTraced(const std::string& name, const std::string& text) {
  RunOptions o;
  o.task = Write(name + ".ilmr", text);
  o.trace_csv = (TempDir() / (name + ".csv")).string();
  o.events_jsonl = (TempDir() / (name + ".jsonl")).string();
  Traced t;
  t.s = RunLib(o);
  t.v = CmdSpeeds(o.trace_csv);
  t.events = o.events_jsonl;
  return t;
}

// Protective reactions act within the VM tick they happen in: the HAL's
// drive command falls in that same tick (the controlled stop's first step
// is not held for the next 10 Hz controller step). For each path: the
// robot cruises at 0.5 m/s, the reaction comes at 2.03 s (between two
// controller steps, which fall on whole tenths), and the commanded speed
// after that tick is already below the speed before it.
TEST(ReactionLatency, ProtectiveReactionsSlowTheDriveInTheSameTick) {
  struct Path {
    std::string name, reaction, event;
  } paths[] = {
      {"break", "break\n", "break"},
      {"break_name", "break(goahead)\n", "break"},
      {"stop", "stop\n", "stop"},
      {"priority", "x = 1\n\nif(x == 1)\npriority = highest\nspeed(0.1)\nendif\n", "priority"},
  };
  for (const Path& p : paths) {
    SCOPED_TRACE(p.name);
    Traced t = RunTraced("react_" + p.name, "speed(0.5)\ngoahead(20)\n\nwait(2.03)\n" + p.reaction);
    const uint64_t at = EventTick(t.events, p.event);
    ASSERT_NE(at, UINT64_MAX);
    ASSERT_LT(at + 1, t.v.size());
    EXPECT_GT(t.v[at - 1], 0.45);             // cruising before
    EXPECT_LT(t.v[at], t.v[at - 1] - 1e-6);   // slower in the same tick
    EXPECT_LE(t.v[at + 1], t.v[at] + 1e-12);  // and never faster again while stopping
  }
}

// The protective reactions the runtime itself takes (issue 17): obstacle
// avoidance finding an obstacle on the path, and a sensor going stale, slow
// the drive in the tick they happen, not at the next controller step. The
// robot cruises at 0.5 m/s; the tick of the command note that says why is
// the tick the commanded speed first falls.
Traced RunTracedWith(const std::string& name, const std::string& text,
                     std::vector<sim::Fault> faults, const std::string& world = "") {
  RunOptions o;
  o.task = Write(name + ".ilmr", text);
  o.trace_csv = (TempDir() / (name + ".csv")).string();
  o.events_jsonl = (TempDir() / (name + ".jsonl")).string();
  o.faults = std::move(faults);
  if (!world.empty()) o.world = Write(name + ".world", world);
  Traced t;
  t.s = RunLib(o);
  t.v = CmdSpeeds(o.trace_csv);
  t.events = o.events_jsonl;
  return t;
}

// The tick of the first command note whose detail contains `needle`.
uint64_t NoteTick(const std::string& jsonl, const std::string& needle) {
  std::istringstream in(Slurp(jsonl));
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    if (j.value("event", "") == "command_note" &&
        j.value("detail", "").find(needle) != std::string::npos)
      return j["tick"].get<uint64_t>();
  }
  return UINT64_MAX;
}

// The first tick whose commanded speed is below the one before it.
uint64_t FirstSlowdown(const std::vector<double>& v, uint64_t from) {
  for (uint64_t k = std::max<uint64_t>(from, 1); k < v.size(); ++k)
    if (v[k] < v[k - 1] - 1e-6) return k;
  return UINT64_MAX;
}

TEST(ReactionLatency, AnObstacleFoundByObsavoidSlowsTheDriveInTheSameTick) {
  Traced t = RunTracedWith("react_obstacle", "obsavoid(stop)\nspeed(0.5)\ng = goahead(8)\n", {},
                           "name w\nstart 0 0 0\nwall 4 -3 4 3\n");
  const uint64_t found = NoteTick(t.events, "stopping until the way is free");
  ASSERT_NE(found, UINT64_MAX);
  EXPECT_GT(t.v[found - 1], 0.45);
  EXPECT_EQ(FirstSlowdown(t.v, 50), found);
  EXPECT_NE(NoteTick(t.events, "[RunObstacleAhead]"), UINT64_MAX);
}

TEST(ReactionLatency, AStaleSensorSlowsTheDriveInTheTickItGoesStale) {
  // Odometry (10 Hz) frozen after the reading of 2.0 s: stale once older
  // than max_odometry_age (0.5 s), first seen at tick 252, not a controller
  // step (those fall 10 ticks apart). The scanner (5 Hz) frozen after its
  // scan of 2.0 s: stale past max_scan_age (1.5 s), at tick 352.
  struct Case {
    std::string name, task;
    hal::SensorId sensor;
    uint64_t stale_tick;
  } cases[] = {
      {"odometry", "speed(0.5)\ngoahead(20)\n", hal::SensorId::Odometry, 252},
      {"scanner", "obsavoid(on)\nspeed(0.5)\ngoahead(20)\n", hal::SensorId::Scanner, 352},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Traced t = RunTracedWith("react_stale_" + c.name, c.task,
                             {{c.sensor, sim::FaultKind::Freeze, 2.03, 1e9}});
    const uint64_t noted = NoteTick(t.events, "[RunSensorStale]");
    ASSERT_NE(noted, UINT64_MAX);
    EXPECT_EQ(noted, c.stale_tick);
    ASSERT_LT(noted, t.v.size());
    EXPECT_GT(t.v[noted - 1], 0.45);
    EXPECT_EQ(FirstSlowdown(t.v, 50), noted);
  }
}

// A change of a variable to the first output of the command a guard on it
// starts: the write, the guard and the command's start share one tick (the
// guard's block runs later in the same pass), and its first drive output
// comes at the runtime's next controller step, at most 10 ticks (100 ms)
// later — the bound documented in docs/LANGUAGE.md, "Timing".
TEST(ReactionLatency, AGuardedMovementStartsInTheTickItsVariableChanges) {
  Traced t = RunTraced("react_guard", "wait(1)\nx = 1\n\nif(x == 1)\ngoahead(1)\nendif\n");
  EXPECT_TRUE(t.s.completed) << t.s.why;
  const uint64_t fired = EventTick(t.events, "guard_fired");
  const uint64_t started = EventTick(t.events, "command_started", "goahead");
  ASSERT_NE(fired, UINT64_MAX);
  EXPECT_EQ(started, fired);
  uint64_t first = UINT64_MAX;
  for (uint64_t k = started; k < t.v.size(); ++k) {
    if (t.v[k] > 0) {
      first = k;
      break;
    }
  }
  ASSERT_NE(first, UINT64_MAX);
  EXPECT_LE(first - started, 10u);
}

// The real-time loop: --realtime --report carries each tick's lateness
// against its absolute deadline and the overruns; the run itself is the same
// in virtual time as an unpaced one.
TEST(RealtimeLoop, ReportCarriesTickLatenessAndTheRunIsUnchanged) {
  const std::string task = Write("rt.ilmr", "wait(0.3)\ng = goahead(0.1)\nwait(g)\n");
  const std::string paced_csv = (TempDir() / "rt_paced.csv").string();
  const std::string free_csv = (TempDir() / "rt_free.csv").string();
  const std::string report = (TempDir() / "rt.json").string();
  Exec r = RunCli("--realtime --report " + report + " --trace " + paced_csv + " " + task);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("realtime: "), std::string::npos) << r.out;
  auto j = nlohmann::json::parse(Slurp(report));
  ASSERT_TRUE(j.contains("tick_lateness_us")) << j.dump();
  const auto& l = j["tick_lateness_us"];
  EXPECT_GE(l["p50"].get<double>(), 0);
  EXPECT_LE(l["p50"].get<double>(), l["p99"].get<double>());
  EXPECT_LE(l["p99"].get<double>(), l["max"].get<double>());
  EXPECT_GT(j["ticks_paced"].get<int>(), 30);
  EXPECT_EQ(j["tick_period_us"].get<double>(), 10000);
  EXPECT_TRUE(j.contains("overruns"));
  Exec f = RunCli("--report " + report + " --trace " + free_csv + " " + task);
  ASSERT_EQ(f.code, 0) << f.out;
  EXPECT_FALSE(nlohmann::json::parse(Slurp(report)).contains("tick_lateness_us"));
  EXPECT_EQ(Slurp(paced_csv), Slurp(free_csv));  // deterministic in virtual time
}

// The controlled stop after the task's end is paced too: a task that ends
// while the robot still rolls takes the stop's real time, and the report's
// ticks include the settling ones (sim time = paced ticks × 10 ms).
TEST(RealtimeLoop, TheStopAfterTheEndIsPacedToo) {
  const std::string task = Write("rt_settle.ilmr", "speed(0.5)\ngoahead(5)\n\nwait(0.8)\nbreak\n");
  const std::string report = (TempDir() / "rt_settle.json").string();
  const auto t0 = std::chrono::steady_clock::now();
  Exec r = RunCli("--realtime --report " + report + " " + task);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(Slurp(report));
  const double sim_time = j["sim_time_s"].get<double>();
  EXPECT_GT(sim_time, 1.2);  // 0.8 s of task, then the stop from 0.5 m/s
  EXPECT_NEAR(j["ticks_paced"].get<double>() * 0.01, sim_time, 0.05) << j.dump();
  EXPECT_GE(wall, sim_time - 0.05);
}

// --rt says plainly what it got; without a real-time loop it is a usage error.
TEST(RealtimeLoop, RtSaysWhatWasGrantedOrRefused) {
  const std::string task = Write("rt2.ilmr", "wait(0.05)\n");
  Exec bad = RunCli("--rt " + task);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("--rt needs a real-time loop"), std::string::npos) << bad.out;
  // Without the capabilities (setpriv drops them) the refusal is named.
  if (std::system("command -v setpriv >/dev/null 2>&1") == 0) {
    std::string cmd = "setpriv --bounding-set -sys_nice,-ipc_lock --inh-caps=-sys_nice,-ipc_lock " +
                      std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q --realtime --rt " +
                      task + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    const int st = pclose(p);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << out;
    const bool refused = out.find("SCHED_FIFO not permitted (") != std::string::npos;
    const bool granted = out.find("SCHED_FIFO priority") != std::string::npos;
    EXPECT_TRUE(refused || granted) << out;
  }
}

}  // namespace
}  // namespace ilmr::tools
