// ilmr-experiments: the seed's Test 1 (Table 10), Test 5 and Test 3
// (followwall, Table 12) measured on the product's own code path, with a
// regulated pure-pursuit tracker as a reference controller beside ours; and
// Tests 2 (Table 11), 4, 6 and 7 as the bundled examples run in ilmr-run's
// session (tools::RunTask), beside the seed's figures.
//
// "Ours" is exactly what `ilmr-run` runs: the task text compiled by the real
// pipeline, the VM with the runtime's commands, RuntimeEnv with ilmr-run's
// configuration (RuntimeEnv::FollowerConfig, odometry brought forward to the
// control instant), the HAL's checks and the simulator (its vehicle
// kinematics, odometry noise and dead reckoning at 10 Hz on its own phase,
// navigation fixes at 2 Hz), ticked in lock-step as tools/run/run_session.cpp
// does. "Pure pursuit" drives the same simulator through the same HAL and
// RuntimeEnv::ReadState on the same planned path, seed and speed profile;
// only the curvature law differs. "Joined" drives our PathFollower (with
// ilmr-run's configuration) on one path joined beforehand, to compare linking
// with it. Deviation = distance of the *true* pose (the simulator's, in the
// runtime's frame) from the reference path, every 10 ms physics step.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bytecode/compile.h"
#include "hal/hal.h"
#include "host/robot_stack.h"
#include "host/sim_body.h"
#include "model/robot_model.h"
#include "runtime/commands/commands.h"
#include "runtime/commands/runtime_env.h"
#include "runtime/path_follower.h"
#include "runtime/planner.h"
#include "simulator/simulator.h"
#include "simulator/trace.h"
#include "simulator/world.h"
#include "tools/run/run_session.h"
#include "vm/trace.h"
#include "vm/vm.h"

namespace {

using namespace ilmr;
using namespace ilmr::motion;

constexpr double kMaxTrialTime = 120;  // s

RobotModel LoadModel(const std::string& name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto m = LoadRobotModel(name, sm, diags);
  if (!m) {
    fmt::print(stderr, "ilmr-experiments: unknown robot `{}`\n", name);
    std::exit(2);
  }
  return *m;
}

// A robot as the experiments use it: the bundled model, optionally with
// another vehicle kind (Workpartner's parameters on the front-steered
// kinematics, whose heading follows the curvature only: the `lag` kind the
// seed's controller assumes, without the articulated front body's swing).
struct Robot {
  std::string name;  // the bundled model compiled against
  std::string label;
  RobotModel model;
};

Robot MakeRobot(const std::string& name, bool lag_kinematics = false) {
  Robot r{name, name, LoadModel(name)};
  if (lag_kinematics) {
    r.model.vehicle = VehicleKind::FrontSteered;
    r.label = name + " (lag)";
  }
  return r;
}

struct Trial {
  bool done = false;
  double max_deviation = 0;  // m, true pose from the reference
  double final_error = 0;    // m, true final pose from the plan's goal
  std::string why;
};

// The product's stack on one seed: the host's RobotStack on the simulator,
// as ilmr-run builds it.
class Stack {
 public:
  Stack(const Robot& robot, sim::World world, uint64_t seed)
      : robot_(robot),
        body_(std::move(world), robot.model, {.seed = seed}),
        stack_(body_, robot.model) {
    stack_.Machine().SetTrace(&trace_);
  }

  Pose2 TrueNav() const {
    const hal::Pose p = *body_.TrueNavPose();
    return {p.x, p.y, p.h};
  }
  // The wheel turned to c0 at a standstill (the drive command through the HAL).
  void TurnWheel(double c0) {
    (void)stack_.Hal().Drive(0, c0);
    const double until = stack_.Now() + 3.0;
    while (stack_.Now() + 1e-9 < until) stack_.StepWithoutTask();
  }

  // Ours: the task text through the compiler and the VM, as ilmr-run.
  // `deviation` gives the true deviation now (NaN: not measured now).
  Trial RunTask(const std::string& text, const std::function<double(Stack&)>& deviation,
                double max_time = kMaxTrialTime) {
    SourceManager sm;
    DiagnosticEngine diags;
    CompileOptions opts;
    opts.robot = robot_.name;
    auto prog = CompileSource(sm.Add("experiment.ilmr", text), opts, sm, diags);
    Trial t;
    if (!prog) {
      for (const auto& d : diags.All()) fmt::print(stderr, "{}\n", FormatText(sm, d));
      t.why = "does not compile";
      return t;
    }
    program_ = std::move(*prog);
    stack_.Load(program_);
    const double t_end = stack_.Now() + max_time;
    while (!stack_.Machine().Finished() && stack_.Now() < t_end) {
      stack_.Step();
      const double d = deviation(*this);
      if (std::isfinite(d)) t.max_deviation = std::max(t.max_deviation, d);
      if (stack_.Halt() != host::HaltCause::None) {
        t.why = Contacts() > 0 ? "collision" : "protective stop";
        break;
      }
    }
    bool failed = false;
    for (const Event& e : trace_.Events()) {
      if (e.kind == EventKind::CommandEnded && e.outcome == Outcome::Failed) failed = true;
      if (e.kind == EventKind::CommandNote && t.why.empty()) t.why = e.subject + ": " + e.detail;
    }
    t.done = stack_.Machine().Finished() && !failed && stack_.Halt() == host::HaltCause::None;
    if (!Motion().Plans().empty())
      t.final_error = Distance(TrueNav(), Motion().Plans().back().goal);
    return t;
  }

  // The deviation from the running movement's plan (the joined path while
  // linking): what ilmr-run's report measures, here every physics step.
  static double FromRunningPlan(Stack& s) {
    if (!s.Env().Drive().Active() || s.Motion().Plans().empty()) return std::nan("");
    const Pose2 p = s.TrueNav();
    double d = 1e300;
    for (const RefPath& seg : s.Motion().Plans().back().segments)
      d = std::min(d, DeviationFrom(seg, p.x, p.y));
    return d;
  }

  // A controller driving a plan through the HAL every 0.1 s from
  // RuntimeEnv::ReadState (odometry brought forward, as for ours).
  struct Tracker {
    virtual ~Tracker() = default;
    virtual MotionCommand Tick(const VehicleState& s) = 0;
    virtual bool Done() const = 0;
    virtual bool Failed() const = 0;
  };
  Trial Drive(Tracker& tracker, const Plan& plan, double max_time = kMaxTrialTime) {
    Trial t;
    double next = stack_.Now();
    const double t_end = stack_.Now() + max_time;
    while (!tracker.Done() && !tracker.Failed() && stack_.Now() < t_end) {
      if (stack_.Now() + 1e-9 >= next) {
        next = stack_.Now() + runtime::kControlPeriod;
        runtime::SensorFault fault;
        if (auto s = Env().ReadState(&fault)) {
          const MotionCommand cmd = tracker.Tick(*s);
          if (!stack_.Hal().Drive(cmd.speed, cmd.curvature)) {
            t.why = "drive refused";
            break;
          }
        }
      }
      stack_.StepWithoutTask();
      const Pose2 p = TrueNav();
      double d = 1e300;
      for (const RefPath& seg : plan.segments) d = std::min(d, DeviationFrom(seg, p.x, p.y));
      t.max_deviation = std::max(t.max_deviation, d);
      if (Contacts() > 0) {
        t.why = "collision";
        break;
      }
    }
    t.done = tracker.Done() && Contacts() == 0;
    t.final_error = Distance(TrueNav(), plan.goal);
    return t;
  }

  // The measured state now (for planning from it).
  VehicleState State() {
    runtime::SensorFault fault;
    auto s = Env().ReadState(&fault);
    return s ? *s : VehicleState{};
  }
  runtime::RuntimeEnv& Env() { return stack_.Env(); }
  const host::MotionRecorder& Motion() const { return stack_.Motion(); }
  sim::Simulator& Sim() { return body_.Sim(); }
  size_t Contacts() const { return body_.Contacts(); }

 private:
  const Robot& robot_;
  host::SimBody body_;
  TraceRecorder trace_;
  Program program_;
  host::RobotStack stack_;
};

// Our PathFollower with ilmr-run's configuration on a given plan.
class OursTracker : public Stack::Tracker {
 public:
  OursTracker(Plan plan, const FollowerConfig& cfg, double v) : f_(std::move(plan), cfg) {
    f_.SetSpeed(v);
  }
  MotionCommand Tick(const VehicleState& s) override { return f_.Tick(s); }
  bool Done() const override { return f_.status() == FollowStatus::Done; }
  bool Failed() const override {
    return f_.status() == FollowStatus::Failed || f_.status() == FollowStatus::Halted;
  }

 private:
  PathFollower f_;
};

// Regulated pure pursuit (after Nav2's RegulatedPurePursuitController):
// look-ahead L = clamp(|v|·1.5 s, 0.3 m, 0.9 m); the carrot is the path
// point L of arc length ahead of the closest point (past the end: on the end
// tangent); curvature = 2·sin α / d with α the carrot's bearing and d its
// distance; the curvature moves at most Δc·Δt per period (the vehicle's
// rate limit) within ±max_curvature; the speed is regulated down on tight
// curvature (radius below 0.9 m, not below 0.25 m/s) and follows the same
// acceleration-limited profile that stops at the end; done when stopped.
class PurePursuit : public Stack::Tracker {
 public:
  static constexpr double kLookaheadTime = 1.5, kMinLookahead = 0.3, kMaxLookahead = 0.9;
  static constexpr double kMinRadius = 0.9, kMinRegulatedSpeed = 0.25;

  PurePursuit(Plan plan, const FollowerConfig& cfg, double v)
      : plan_(std::move(plan)), cfg_(cfg), v_set_(v) {}

  MotionCommand Tick(const VehicleState& s) override {
    if (seg_ >= plan_.segments.size()) return {0, c_};
    const RefPath& path = plan_.segments[seg_];
    progress_ = FindProgress(path, s.pose, progress_.index);
    if (progress_.deviation > cfg_.max_deviation) failed_ = true;
    const int dir = path.direction;
    const double l = std::clamp(std::abs(s.speed) * kLookaheadTime, kMinLookahead, kMaxLookahead);
    const double s_carrot = progress_.s + l;
    Pose2 carrot;
    if (s_carrot <= path.points.back().s) {
      const RefPoint r = PointAt(path, s_carrot);
      carrot = {r.x, r.y, r.h};
    } else {
      const RefPoint& e = path.points.back();
      const double th = e.h + (dir < 0 ? kPi : 0.0);
      const double over = s_carrot - e.s;
      carrot = {e.x + over * std::cos(th), e.y + over * std::sin(th), e.h};
    }
    const Pose2 rel = ToFrame(s.pose, carrot);
    const double rx = dir * rel.x, ry = rel.y;  // reversing: mirror the travel axis
    const double d2 = rx * rx + ry * ry;
    double target = d2 > 1e-9 ? 2 * ry / d2 : 0;  // 2 sin α / d = 2 y / d²
    target *= dir;                                // vehicle curvature for reversing
    const double step = cfg_.controller.curinc * cfg_.controller.dt;
    if (!std::isfinite(c_)) c_ = s.curvature;
    c_ = std::clamp(std::clamp(target, c_ - step, c_ + step), -cfg_.controller.max_curvature,
                    cfg_.controller.max_curvature);
    double v_reg = v_set_;
    if (std::abs(target) > 1 / kMinRadius) {
      v_reg =
          std::max(std::min(v_set_, kMinRegulatedSpeed), v_set_ / (kMinRadius * std::abs(target)));
    }
    const bool at_end = progress_.remaining <= kGoalTolerance || progress_.passed_end;
    const double dv = cfg_.speed.max_accel * cfg_.speed.dt;
    v_ = at_end ? std::max(0.0, v_ - dv) : NextSpeed(v_, v_reg, progress_.remaining, cfg_.speed);
    const MotionCommand cmd{dir * v_, c_};
    if (at_end && v_ <= 0 && std::abs(s.speed) < kCreepSpeed) {
      ++seg_;
      progress_ = {};
    }
    return cmd;
  }
  bool Done() const override { return seg_ >= plan_.segments.size(); }
  bool Failed() const override { return failed_; }

 private:
  Plan plan_;
  FollowerConfig cfg_;
  double v_set_;
  double v_ = 0;
  double c_ = std::nan("");
  size_t seg_ = 0;
  PathProgress progress_;
  bool failed_ = false;
};

struct Stats {
  double max = 0, mean = 0, sd = 0;
  int n = 0, done = 0;
  void Add(const Trial& t) {
    values.push_back(t.max_deviation);
    done += t.done ? 1 : 0;
  }
  std::vector<double> values;
  Stats& Finish() {
    n = static_cast<int>(values.size());
    if (n == 0) return *this;
    max = *std::max_element(values.begin(), values.end());
    for (double v : values) mean += v / n;
    for (double v : values) sd += (v - mean) * (v - mean);
    sd = n > 1 ? std::sqrt(sd / (n - 1)) : 0;
    return *this;
  }
};

uint64_t SeedOf(int i) {
  return 1000 * static_cast<uint64_t>(i) + 17;
}

void PrintHeader(const char* first) {
  fmt::print("{:<34} | {:>6} {:>7} {:>7} {:>6} | {:>6} {:>7} {:>6} | {:>6} {:>7}\n", first, "max",
             "mean", "sd", "done", "pp max", "pp mean", "pp ok", "seed", "mean");
}

void PrintRow(const std::string& label, Stats ours, Stats pp, const std::string& seed_max,
              const std::string& seed_mean) {
  ours.Finish();
  pp.Finish();
  fmt::print(
      "{:<34} | {:>6.3f} {:>7.4f} {:>7.4f} {:>3}/{:<2} | {:>6.3f} {:>7.4f} {:>3}/{:<2} | {:>6} "
      "{:>7}\n",
      label, ours.max, ours.mean, ours.sd, ours.done, ours.n, pp.max, pp.mean, pp.done, pp.n,
      seed_max, seed_mean);
}

sim::World OpenWorld() {
  sim::World w;
  w.name = "open";
  w.source = "experiments";
  return w;
}

// ---- Test 1 / Table 10 ----

struct Table10Row {
  const char* robot;
  bool lag;
  double c;
  std::vector<double> speeds;
  const char* seed_max;
  const char* seed_mean;
};

void Test1(int seeds) {
  const Table10Row rows[] = {
      {"moro", false, 0.60, {0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}, "0.08", "0.0225"},
      {"moro", false, 0.40, {0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}, "0.04", "0.025"},
      {"workpartner", false, 0.25, {0.2, 0.3, 0.4}, "0.22", "0.183"},
      {"workpartner", true, 0.25, {0.2, 0.3, 0.4}, "0.22", "0.183"},
  };
  fmt::print(
      "\nTest 1 / Table 10: turn(d=90,c) from a standstill, wheel straight; max true deviation (m)"
      " per trial, {} seeds per speed\n",
      seeds);
  PrintHeader("robot, c, speeds");
  for (const Table10Row& r : rows) {
    const Robot robot = MakeRobot(r.robot, r.lag);
    Stats ours, pp;
    for (double v : r.speeds) {
      for (int i = 0; i < seeds; ++i) {
        {
          Stack st(robot, OpenWorld(), SeedOf(i));
          ours.Add(st.RunTask(fmt::format("speed({})\nturn(d=90,c={})\n", v, r.c),
                              Stack::FromRunningPlan));
        }
        Stack st(robot, OpenWorld(), SeedOf(i));
        const FollowerConfig cfg = st.Env().FollowerConfig();
        const Plan plan = *PlanTurn(st.State().pose, 90, r.c, 1, cfg.plan);
        PurePursuit tracker(plan, cfg, v);
        pp.Add(st.Drive(tracker, plan));
      }
    }
    PrintRow(
        fmt::format("{} c={:.2f} v={}-{}", robot.label, r.c, r.speeds.front(), r.speeds.back()),
        ours, pp, r.seed_max, r.seed_mean);
  }
}

// ---- Test 5 ----

struct Move {
  bool turn;
  double value;  // goahead distance (m) or turn angle (deg)
};
// Figure 52 is missing from our copy of the seed; its text names
// goahead(1.2) then turn(d=90,c=0.5) and a return to the start. The same
// shape as examples/short_task.ilmr: four sides, each goahead(1.2) then
// turn(d=90,c=0.5) (a quarter arc of radius 2), ending where it started.
constexpr Move kTest5[] = {{false, 1.2}, {true, 90}, {false, 1.2}, {true, 90},
                           {false, 1.2}, {true, 90}, {false, 1.2}, {true, 90}};
constexpr double kTest5Curvature = 0.5;

std::string Test5Task(double v) {
  std::string t = fmt::format("speed({})\n", v);
  for (size_t i = 0; i < std::size(kTest5); ++i) {
    const Move& m = kTest5[i];
    const std::string cmd = m.turn ? fmt::format("turn(d={},c={})", m.value, kTest5Curvature)
                                   : fmt::format("goahead({})", m.value);
    t += (i + 1 == std::size(kTest5) ? "last = " : "") + cmd + "\n";
  }
  return t + "wait(last)\n";
}

Plan Test5Joined(const Pose2& start, const PlanLimits& lim) {
  Plan all;
  all.goal = start;
  for (const Move& m : kTest5) {
    const Pose2 from = all.segments.empty() ? start : all.goal;
    const Plan p = m.turn ? *PlanTurn(from, m.value, kTest5Curvature, 1, lim)
                          : *PlanGoahead(from, m.value, 1, lim);
    all = LinkPlans(all, p);
    all.goal = p.goal;
  }
  return all;
}

void Test5(int seeds) {
  const Robot robot = MakeRobot("moro");
  fmt::print(
      "\nTest 5: 4 x [goahead(1.2) turn(d=90,c=0.5)] back to the start on moro, linked by the VM "
      "(ours) / one joined path (joined, pure pursuit); max true deviation (m), {} seeds\n",
      seeds);
  PrintHeader("speed, how");
  for (double v : {0.3, 0.6}) {
    Stats linked, joined, pp;
    Stats back;
    for (int i = 0; i < seeds; ++i) {
      {
        Stack st(robot, OpenWorld(), SeedOf(i));
        const Trial t = st.RunTask(Test5Task(v), Stack::FromRunningPlan);
        linked.Add(t);
        back.values.push_back(t.final_error);
      }
      {
        Stack st(robot, OpenWorld(), SeedOf(i));
        const FollowerConfig cfg = st.Env().FollowerConfig();
        const Plan plan = Test5Joined(st.State().pose, cfg.plan);
        OursTracker tracker(plan, cfg, v);
        joined.Add(st.Drive(tracker, plan));
      }
      Stack st(robot, OpenWorld(), SeedOf(i));
      const FollowerConfig cfg = st.Env().FollowerConfig();
      const Plan plan = Test5Joined(st.State().pose, cfg.plan);
      PurePursuit tracker(plan, cfg, v);
      pp.Add(st.Drive(tracker, plan));
    }
    PrintRow(fmt::format("v={} linked (ours, ilmr-run)", v), linked, pp, "0.07", "-");
    PrintRow(fmt::format("v={} one joined path (ours)", v), joined, pp, "0.07", "-");
    back.Finish();
    fmt::print("{:<34} | back at the start within {:.3f} m (mean {:.3f} m)\n", "", back.max,
               back.mean);
  }
}

// ---- standstill with a turned wheel, then straight ----

void TurnedWheel(int seeds) {
  const Robot robot = MakeRobot("moro");
  fmt::print(
      "\nStraight from a standstill with the wheel turned to c0: goahead(3) at 0.5 m/s on moro; "
      "max true deviation (m), {} seeds\n",
      seeds);
  PrintHeader("c0");
  for (double c0 : {0.73, 1.0, 1.333}) {
    Stats ours, pp;
    for (int i = 0; i < seeds; ++i) {
      {
        Stack st(robot, OpenWorld(), SeedOf(i));
        st.TurnWheel(c0);
        ours.Add(st.RunTask("speed(0.5)\ngoahead(3)\n", Stack::FromRunningPlan));
      }
      Stack st(robot, OpenWorld(), SeedOf(i));
      st.TurnWheel(c0);
      const FollowerConfig cfg = st.Env().FollowerConfig();
      const Plan plan = *PlanGoahead(st.State().pose, 3.0, 1, cfg.plan);
      PurePursuit tracker(plan, cfg, 0.5);
      pp.Add(st.Drive(tracker, plan));
    }
    PrintRow(fmt::format("c0={}", c0), ours, pp, "-", "-");
  }
}

// ---- Test 3 / Table 12: followwall ----

// A straight wall along y = w from x = −5 to 80; the robot at the origin
// facing +x, `w` metres from it.
sim::World WallWorld(double w) {
  sim::World world;
  world.name = fmt::format("wall at {} m", w);
  world.source = "experiments";
  world.walls.push_back({{-5, w}, {80, w}});
  return world;
}

struct WallTrial {
  bool ok = false;
  double excess = 0;        // m beyond the desired distance, once reached
  double reached_at = 1e9;  // m travelled when within 5 cm of it
  double gap = 1e9;         // m, the smallest distance of a front corner from the wall
  std::string why;
};

WallTrial RunWall(const Robot& robot, double start, double desired, uint64_t seed) {
  Stack st(robot, WallWorld(start), seed);
  WallTrial w;
  bool reached = false;
  auto measure = [&](Stack& s) {
    const hal::Pose p = s.Sim().TruePose();
    const double dist = start - p.y;  // the wall is at y = start in the world
    const auto& vp = s.Sim().Params();
    const double front = vp.footprint_offset + vp.length / 2;
    for (double side : {-1.0, 1.0}) {
      const double corner_y = p.y + front * std::sin(p.h) + side * vp.width / 2 * std::cos(p.h);
      w.gap = std::min(w.gap, start - corner_y);
    }
    if (!reached && std::abs(dist - desired) <= 0.05) {
      reached = true;
      w.reached_at = p.x;
    }
    // Excess: past the desired distance on the side away from the start.
    const double past = start > desired ? desired - dist : dist - desired;
    if (reached || past > 0) w.excess = std::max(w.excess, past);
    return std::nan("");
  };
  const Trial t = st.RunTask(
      fmt::format("speed(0.3)\nf = followwall(left,{})\nwait(40)\nbreak(followwall)\nwait(2)\n",
                  desired),
      measure, 60);
  w.ok = t.done;
  w.why = t.why;
  return w;
}

void Test3(int seeds) {
  const Robot robot = MakeRobot("moro");
  fmt::print(
      "\nTest 3 / Table 12: followwall(left,d) at 0.3 m/s along a straight wall, moro, {} seeds; "
      "excess = the largest overshoot beyond d once approached (seed: 0.02-0.05 m, d reached "
      "within 3 m)\n",
      seeds);
  fmt::print("{:<26} | {:>10} {:>10} | {:>12} {:>8} {:>6}\n", "d, start distance", "excess max",
             "mean", "reached (m)", "gap min", "ok");
  for (double d : {0.5, 1.0, 2.0, 3.0}) {
    for (double off : {1.2, 1.0, 0.4, -0.4}) {
      const double start = d + off;
      if (start < 0.5) continue;
      double ex_max = 0, ex_mean = 0, reach = 0, gap = 1e9;
      int ok = 0;
      std::string why;
      for (int i = 0; i < seeds; ++i) {
        const WallTrial w = RunWall(robot, start, d, SeedOf(i));
        ex_max = std::max(ex_max, w.excess);
        ex_mean += w.excess / seeds;
        reach = std::max(reach, w.reached_at);
        gap = std::min(gap, w.gap);
        ok += w.ok ? 1 : 0;
        if (!w.ok && why.empty()) why = w.why;
      }
      fmt::print("{:<26} | {:>10.3f} {:>10.3f} | {:>12} {:>8.3f} {:>3}/{}{}\n",
                 fmt::format("d={} from {:.1f} m", d, start), ex_max, ex_mean,
                 reach > 1e8 ? std::string("never") : fmt::format("{:.2f}", reach), gap, ok, seeds,
                 why.empty() ? "" : "  (" + why + ")");
    }
  }
}

// ---- Tests 2, 4, 6 and 7: the seed's tasks as users run them ----
//
// The bundled examples run through ilmr-run's own session (tools::RunTask:
// the task file compiled, its `// robot:` and `// world:` directives, the VM,
// RuntimeEnv, HAL and simulator exactly as `ilmr-run --seed N FILE`), one
// run per seed 1…N; the figures come from each run's summary and its
// per-tick trace (--trace's columns).

struct TaskRun {
  tools::RunSummary s;
  std::vector<std::vector<double>> trace;  // t,x,y,h,v,curvature,ref_x,ref_y,ref_h,deviation,...
  std::string err;
};

TaskRun RunExample(const std::string& file, uint64_t seed) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / fmt::format("ilmr_experiments_{}", ::getpid());
  fs::create_directories(dir);
  tools::RunOptions o;
  o.task = std::string(ILMR_SOURCE_DIR) + "/examples/" + file;
  o.seed = seed;
  o.trace_csv = (dir / "trace.csv").string();
  std::ostringstream err;
  TaskRun r;
  r.s = tools::RunTask(o, err);
  r.err = err.str();
  r.trace = sim::ReadTraceRows(o.trace_csv);
  fs::remove_all(dir);
  if (!r.s.loaded) {
    fmt::print(stderr, "ilmr-experiments: {} does not load:\n{}", o.task, r.err);
    std::exit(2);
  }
  return r;
}

// A run "done": completed, no collision, no failed command.
bool Done(const TaskRun& r) {
  return r.s.completed && r.s.collisions == 0 && r.s.commands_failed == 0;
}

// Max, mean and count of a figure over the runs.
struct Figure {
  std::vector<double> v;
  void Add(double x) { v.push_back(x); }
  double Max() const { return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()); }
  double Min() const { return v.empty() ? std::nan("") : *std::min_element(v.begin(), v.end()); }
  double Mean() const {
    double m = 0;
    for (double x : v) m += x / v.size();
    return v.empty() ? std::nan("") : m;
  }
};

// Where the trace's heading first leaves ±10° (the start of a turn): x.
double TurnStartX(const TaskRun& r) {
  for (const auto& row : r.trace)
    if (std::abs(row[3]) > 10) return row[1];
  return std::nan("");
}

void PrintTaskHeader(const std::string& title) {
  fmt::print("\n{}\n", title);
  fmt::print("{:<33} | {:>10} {:>10} {:>10} | {:<34}\n", "figure", "ours max", "mean", "min",
             "seed");
}
void PrintFigure(const std::string& label, const Figure& f, const std::string& seed,
                 int precision = 3) {
  fmt::print("{:<33} | {:>10.{}f} {:>10.{}f} {:>10.{}f} | {:<34}\n", label, f.Max(), precision,
             f.Mean(), precision, f.Min(), precision, seed);
}
void PrintDone(int done, int n, const std::string& seed, const std::string& why) {
  fmt::print("{:<33} | {:>10} {:>21} | {:<34}\n", "done (completed, no collision)",
             fmt::format("{}/{}", done, n), "", seed);
  if (!why.empty()) fmt::print("{:<33} | first failure: {}\n", "", why);
}

// Test 2 (5.6.1, Table 11, Figure 47): turn(left) along the L-corridor.
// Table 11's "maximum deviation on x-axis / y-axis": the largest |x − ref_x|
// and |y − ref_y| of the true pose from the controller's reference point.
void Test2(int seeds) {
  PrintTaskHeader(
      fmt::format("Test 2 / Table 11: turn(left) at 0.3 m/s along the L-corridor on moro "
                  "(examples/test2_turnleft.ilmr, world lcorridor), {} seeds",
                  seeds));
  Figure dx, dy, dev, from;
  int done = 0;
  std::string why;
  for (int i = 1; i <= seeds; ++i) {
    const TaskRun r = RunExample("test2_turnleft.ilmr", i);
    done += Done(r);
    if (!Done(r) && why.empty()) why = fmt::format("seed {}: {}", i, r.s.why);
    double x = 0, y = 0;
    for (const auto& row : r.trace) {
      if (row.size() < 8 || std::isnan(row[6]) || std::isnan(row[7])) continue;
      x = std::max(x, std::abs(row[1] - row[6]));
      y = std::max(y, std::abs(row[2] - row[7]));
    }
    dx.Add(x);
    dy.Add(y);
    dev.Add(r.s.max_deviation);
    from.Add(TurnStartX(r));
  }
  PrintDone(done, seeds, "4 of 5 (1 \"deviant function\")", why);
  PrintFigure("max deviation on x-axis (m)", dx, "0.04 (4 trials)");
  PrintFigure("max deviation on y-axis (m)", dy, "0.01 (4 trials)");
  PrintFigure("max deviation from path (m)", dev, "-");
  PrintFigure("turn begun at x (m; corner 7)", from, "\"when the corner was detected\"", 2);
}

// Test 4 (5.6.3, Figure 50): obsavoid(on), goahead(5) at 0.3 m/s with a
// 0.5 m box 2.75–3.25 m ahead.
void Test4(int seeds) {
  PrintTaskHeader(
      fmt::format("Test 4: obsavoid(on) goahead(5) at 0.3 m/s, a 0.5 m box on the path, moro "
                  "(examples/test4_obsavoid.ilmr, world boxpath), {} seeds",
                  seeds));
  Figure beside, goal, time;
  int done = 0, around = 0;
  std::string why;
  for (int i = 1; i <= seeds; ++i) {
    const TaskRun r = RunExample("test4_obsavoid.ilmr", i);
    done += Done(r);
    if (!Done(r) && why.empty()) why = fmt::format("seed {}: {}", i, r.s.why);
    bool a = false;
    for (const auto& n : r.s.notes) a |= n.find("drives around") != std::string::npos;
    around += a;
    double b = 0;
    for (const auto& row : r.trace)
      if (row[1] > 2.75 && row[1] < 3.25) b = std::max(b, std::abs(row[2]));
    beside.Add(b);
    goal.Add(std::hypot(r.s.final_pose.x - 5, r.s.final_pose.y));
    time.Add(r.s.sim_time);
  }
  PrintDone(done, seeds, "\"tested successfully several times\"", why);
  fmt::print("{:<33} | {:>10} {:>21} | {:<34}\n", "drove around the box",
             fmt::format("{}/{}", around, seeds), "", "Figure 50 (no figure given)");
  PrintFigure("offset beside the box (m)", beside, "> 0.55 clears it (box 0.25 + 0.3)");
  PrintFigure("end from the goal (5, 0) (m)", goal, "-");
  PrintFigure("time (s)", time, "-", 1);
}

// Test 6 (5.6.5, Figures 56–57): Workpartner's loop, the taught path
// forwards and backwards twice with reverse turns between.
void Test6(int seeds) {
  PrintTaskHeader(fmt::format(
      "Test 6 / Figure 56: the loop on workpartner, PATH forwards and backwards twice at 0.4 m/s "
      "(examples/fig56_loop_test.ilmr, world yard), {} seeds",
      seeds));
  const std::pair<double, double> path[] = {{0, 0}, {8, 0}, {16, 2}};
  auto from_path = [&](double x, double y) {
    double best = 1e9;
    for (size_t i = 0; i + 1 < std::size(path); ++i) {
      const auto [ax, ay] = path[i];
      const auto [bx, by] = path[i + 1];
      const double ddx = bx - ax, ddy = by - ay;
      const double u =
          std::clamp(((x - ax) * ddx + (y - ay) * ddy) / (ddx * ddx + ddy * ddy), 0.0, 1.0);
      best = std::min(best, std::hypot(x - ax - u * ddx, y - ay - u * ddy));
    }
    return best;
  };
  Figure on_path, dev, dist, time;
  int done = 0;
  std::string why;
  for (int i = 1; i <= seeds; ++i) {
    const TaskRun r = RunExample("fig56_loop_test.ilmr", i);
    done += Done(r);
    if (!Done(r) && why.empty()) why = fmt::format("seed {}: {}", i, r.s.why);
    double worst = 0;
    for (const auto& row : r.trace) {
      if (row.size() < 10 || std::isnan(row[6]) || from_path(row[6], row[7]) > 0.02) continue;
      worst = std::max(worst, row[9]);
    }
    on_path.Add(worst);
    dev.Add(r.s.max_deviation);
    dist.Add(r.s.distance);
    time.Add(r.s.sim_time);
  }
  PrintDone(done, seeds, "1 of 1 (\"the performance was good\")", why);
  PrintFigure("deviation on the taught path (m)", on_path, "-");
  PrintFigure("max deviation, joins+turns (m)", dev, "-");
  PrintFigure("distance (m)", dist, "> 200 (a longer taught path)", 1);
  PrintFigure("time (s)", time, "-", 1);
}

// Test 7 (5.6.6, Figures 58–59): the way out of the lab with abstract
// parameters.
void Test7(int seeds) {
  PrintTaskHeader(fmt::format(
      "Test 7 / Figure 58: the way out of the lab with abstract parameters at 0.3 m/s on moro "
      "(examples/fig58_abstract_task.ilmr, world lab), {} seeds",
      seeds));
  Figure from, door, dist, time, dev;
  int done = 0;
  std::string why;
  for (int i = 1; i <= seeds; ++i) {
    const TaskRun r = RunExample("fig58_abstract_task.ilmr", i);
    done += Done(r);
    if (!Done(r) && why.empty()) why = fmt::format("seed {}: {}", i, r.s.why);
    from.Add(TurnStartX(r));
    double d = std::nan("");
    for (size_t k = 1; k < r.trace.size(); ++k) {
      if (r.trace[k - 1][2] < 6 && r.trace[k][2] >= 6) {
        d = r.trace[k][1];
        break;
      }
    }
    door.Add(d);
    dist.Add(r.s.distance);
    time.Add(r.s.sim_time);
    dev.Add(r.s.max_deviation);
  }
  PrintDone(done, seeds, "1 of 1 (\"the task execution was successful\")", why);
  PrintFigure("first turn begun at x (m)", from, "past the objects on the left", 2);
  PrintFigure("door crossed at x (m; 2.41-3.59)", door, "\"continues to the door\"", 2);
  PrintFigure("max deviation from path (m)", dev, "-");
  PrintFigure("distance (m)", dist, "- (Figure 59)", 1);
  PrintFigure("time (s)", time, "-", 1);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ilmr-experiments: the seed's Tests 1-7 (Tables 10-12) through ilmr-run's code path, beside "
      "the seed's figures; Tests 1, 5 and the turned wheel also beside a regulated pure-pursuit "
      "reference. Tests 2, 4, 6, 7 run the bundled examples in ilmr-run's session"};
  int seeds = 10;
  std::string test = "all";
  app.add_option("--seeds", seeds, "trials per case (different simulator seeds)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--test", test, "which experiment: 1, 2, 3 (followwall), 4, 5, 6, 7, wheel or all")
      ->check(CLI::IsMember({"1", "2", "3", "4", "5", "6", "7", "wheel", "all"}));
  CLI11_PARSE(app, argc, argv);
  if (test == "1" || test == "all") Test1(seeds);
  if (test == "5" || test == "all") Test5(seeds);
  if (test == "wheel" || test == "all") TurnedWheel(seeds);
  if (test == "3" || test == "all") Test3(seeds);
  if (test == "2" || test == "all") Test2(seeds);
  if (test == "4" || test == "all") Test4(seeds);
  if (test == "6" || test == "all") Test6(seeds);
  if (test == "7" || test == "all") Test7(seeds);
  return 0;
}
