// ilmr-experiments: the seed's Test 1 / Table 10 and Test 5 on our motion
// code. Each trial plans the movement with runtime/planner, drives it with
// the PathFollower (three-curvature controller, 10 Hz) on the simulator's
// vehicle kinematics (steering lag, curvature-rate limit, acceleration
// limits; 100 Hz integration) and measures the true pose's distance from the
// reference path. The controller sees a noisy pose: a slowly wandering bias
// (dead reckoning corrected by fixes) plus white jitter, seeded per trial.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "hal/robot_model.h"
#include "runtime/path_follower.h"
#include "simulator/rng.h"
#include "simulator/vehicle.h"

namespace {

using namespace ilmr;
using namespace ilmr::motion;

constexpr double kControlDt = 0.1;     // s, the seed's controller period
constexpr int kSubsteps = 10;          // vehicle integration at 100 Hz
constexpr double kMaxTrialTime = 120;  // s

// Pose noise (scaled by --noise): Gauss–Markov bias and white jitter.
struct NoiseModel {
  double bias_xy = 0.01;    // m, stationary standard deviation of the bias
  double bias_h = 0.005;    // rad
  double tau = 2.0;         // s, correlation time of the bias
  double white_xy = 0.005;  // m
  double white_h = 0.002;   // rad
};

class PoseNoise {
 public:
  PoseNoise(const NoiseModel& m, double scale, uint64_t seed)
      : m_(m), scale_(scale), rng_(sim::Rng::Stream(seed, 7)) {}
  Pose2 Measure(const Pose2& truth) {
    const double a = std::exp(-kControlDt / m_.tau), b = std::sqrt(1 - a * a);
    bx_ = a * bx_ + b * m_.bias_xy * rng_.Normal();
    by_ = a * by_ + b * m_.bias_xy * rng_.Normal();
    bh_ = a * bh_ + b * m_.bias_h * rng_.Normal();
    return {truth.x + scale_ * (bx_ + m_.white_xy * rng_.Normal()),
            truth.y + scale_ * (by_ + m_.white_xy * rng_.Normal()),
            WrapAngle(truth.h + scale_ * (bh_ + m_.white_h * rng_.Normal()))};
  }

 private:
  NoiseModel m_;
  double scale_;
  sim::Rng rng_;
  double bx_ = 0, by_ = 0, bh_ = 0;
};

struct Robot {
  RobotModel model;
  sim::VehicleParams vehicle;
};

Robot LoadRobot(const std::string& name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto m = LoadRobotModel(name, sm, diags);
  if (!m) {
    fmt::print(stderr, "ilmr-experiments: unknown robot `{}`\n", name);
    std::exit(2);
  }
  return {*m, sim::VehicleParams::FromModel(*m)};
}

// Which kinematics drive the trial. Sim: the simulator's StepVehicle (moro's
// front wheel geometry, workpartner's articulation whose front body swings
// when the joint moves). Lag: heading follows the curvature only, which is
// lagged and rate-limited (the model the seed's controller assumes).
enum class Kinematics { Sim, Lag };

sim::VehicleState StepLag(const sim::VehicleParams& p, sim::VehicleState s,
                          const MotionCommand& cmd, double dt) {
  const double demand = std::clamp(cmd.curvature, -p.max_curvature, p.max_curvature);
  const double k = p.steering_lag > 0 ? 1 - std::exp(-dt / p.steering_lag) : 1;
  s.curvature_cmd += (demand - s.curvature_cmd) * k;
  s.curvature += std::clamp(s.curvature_cmd - s.curvature, -p.curinc * dt, p.curinc * dt);
  const double v_goal = std::clamp(cmd.speed, -p.max_speed, p.max_speed);
  s.speed += std::clamp(v_goal - s.speed, -p.max_accel * dt, p.max_accel * dt);
  const Pose2 n = AdvanceOnArc({s.pose.x, s.pose.y, s.pose.h}, s.curvature, s.speed * dt);
  s.pose = {n.x, n.y, n.h};
  return s;
}

// One simulated robot: truth, noisy measurement, one controller period.
struct Car {
  const Robot& robot;
  PoseNoise noise;
  Kinematics kin = Kinematics::Sim;
  sim::VehicleState truth;

  VehicleState Measured() {
    const Pose2 p = noise.Measure({truth.pose.x, truth.pose.y, truth.pose.h});
    return {p, truth.speed, truth.curvature};
  }
  void Step(const MotionCommand& cmd) {
    const double h = kControlDt / kSubsteps;
    for (int i = 0; i < kSubsteps; ++i) {
      truth = kin == Kinematics::Sim
                  ? sim::StepVehicle(robot.vehicle, truth, {cmd.speed, cmd.curvature}, h)
                  : StepLag(robot.vehicle, truth, cmd, h);
    }
  }
  Pose2 Pose() const { return {truth.pose.x, truth.pose.y, truth.pose.h}; }
};

struct Stats {
  double max = 0, mean = 0, sd = 0;
  size_t n = 0;
};

Stats Summarise(const std::vector<double>& v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  for (double x : v) s.max = std::max(s.max, x), s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / static_cast<double>(v.size() - 1)) : 0;
  return s;
}

// Test 1: turn(d=90,c) from a standstill, wheels straight; the maximum true
// deviation from the reference arc.
struct TurnTrial {
  double max_deviation = 0;
  bool done = false;
  int clipped_ticks = 0;
  int ticks = 0;
};

TurnTrial RunTurn(const Robot& robot, Kinematics kin, double c, double v, bool fix, double noise,
                  uint64_t seed) {
  FollowerConfig cfg = FollowerConfigFrom(robot.model);
  cfg.saturation_fix = fix;
  auto plan = PlanTurn({}, 90, c, 1, cfg.plan);
  if (!plan.ok()) {
    fmt::print(stderr, "ilmr-experiments: {}\n", plan.error());
    std::exit(1);
  }
  const RefPath& path = plan->segments[0];
  Car car{robot, PoseNoise({}, noise, seed), kin, {}};
  PathFollower f(*plan, cfg);
  f.SetSpeed(v);
  TurnTrial t;
  for (double time = 0; time < kMaxTrialTime && f.status() == FollowStatus::Running;
       time += kControlDt) {
    const MotionCommand cmd = f.Tick(car.Measured());
    t.clipped_ticks += f.decision().clipped ? 1 : 0;
    ++t.ticks;
    car.Step(cmd);
    const Pose2 p = car.Pose();
    t.max_deviation = std::max(t.max_deviation, DeviationFrom(path, p.x, p.y));
  }
  t.done = f.status() == FollowStatus::Done;
  return t;
}

struct Table10Row {
  const char* robot;
  double c;
  std::vector<double> speeds;
  double seed_max, seed_mean, seed_sd;
  int seed_trials;
};

const char* KinematicsName(Kinematics k) {
  return k == Kinematics::Sim ? "sim" : "lag";
}

void PrintTest1(Kinematics kin, int seeds, double noise) {
  const Table10Row rows[] = {
      {"moro", 0.60, {0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}, 0.08, 0.0225, 0.0242, 8},
      {"moro", 0.40, {0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}, 0.04, 0.025, 0.0115, 7},
      {"workpartner", 0.25, {0.2, 0.3, 0.4}, 0.22, 0.183, 0.0635, 3},
  };
  fmt::print(
      "\nTest 1 / Table 10: turn(d=90,c) from standstill, maximum deviation from the path (m)\n");
  fmt::print("kinematics `{}`, {} seeds per speed, pose noise x{}\n", KinematicsName(kin), seeds,
             noise);
  fmt::print(
      "{:<12} {:>5} {:>9} {:>4} | {:>6} {:>7} {:>7} | {:>6} {:>7} {:>7} | {:>6} {:>6} {:>6}\n",
      "robot", "c", "v (m/s)", "fix", "max", "mean", "sd", "seed", "mean", "sd", "trials", "clip%",
      "done");
  for (const Table10Row& r : rows) {
    const Robot robot = LoadRobot(r.robot);
    for (int fix = 0; fix < 2; ++fix) {
      std::vector<double> devs;
      int clipped = 0, ticks = 0, done = 0;
      for (double v : r.speeds) {
        for (int s = 0; s < seeds; ++s) {
          const TurnTrial t = RunTurn(robot, kin, r.c, v, fix == 1, noise, 1000 * s + 17);
          devs.push_back(t.max_deviation);
          clipped += t.clipped_ticks;
          ticks += t.ticks;
          done += t.done ? 1 : 0;
        }
      }
      const Stats st = Summarise(devs);
      fmt::print(
          "{:<12} {:>5.2f} {:>4.1f}-{:<4.1f} {:>4} | {:>6.3f} {:>7.4f} {:>7.4f} | {:>6.3f} "
          "{:>7.4f} "
          "{:>7.4f} | {:>6} {:>6.1f} {:>3}/{}\n",
          r.robot, r.c, r.speeds.front(), r.speeds.back(), fix ? "on" : "off", st.max, st.mean,
          st.sd, r.seed_max, r.seed_mean, r.seed_sd, st.n, 100.0 * clipped / std::max(1, ticks),
          done, st.n);
    }
  }
}

void PrintPerSpeed(Kinematics kin, const std::string& name, double c, double noise, int seeds) {
  const Robot robot = LoadRobot(name);
  fmt::print("per speed, {} c={:.2f} (`{}`): mean of max deviation (m), fix off / on:", name, c,
             KinematicsName(kin));
  for (double v = 0.2; v <= robot.model.max_speed + 1e-9; v += 0.1) {
    double off = 0, on = 0;
    for (int s = 0; s < seeds; ++s) {
      off += RunTurn(robot, kin, c, v, false, noise, 1000 * s + 17).max_deviation / seeds;
      on += RunTurn(robot, kin, c, v, true, noise, 1000 * s + 17).max_deviation / seeds;
    }
    fmt::print("  {:.1f}: {:.3f}/{:.3f}", v, off, on);
  }
  fmt::print("\n");
}

}  // namespace

int RunTest5(Kinematics kin, int seeds, double noise);

int main(int argc, char** argv) {
  CLI::App app{"ilmr-experiments: the seed's Test 1 (Table 10) and Test 5 on our motion code"};
  int seeds = 5;
  double noise = 1.0;
  std::string test = "all";
  std::string vehicle = "both";
  app.add_option("--seeds", seeds, "trials per speed (different noise seeds)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--noise", noise, "scale of the pose noise (0 = exact pose)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--test", test, "which experiment")->check(CLI::IsMember({"1", "5", "all"}));
  app.add_option("--vehicle", vehicle, "kinematics: sim (the simulator's), lag, or both")
      ->check(CLI::IsMember({"sim", "lag", "both"}));
  CLI11_PARSE(app, argc, argv);
  std::vector<Kinematics> kins;
  if (vehicle != "lag") kins.push_back(Kinematics::Sim);
  if (vehicle != "sim") kins.push_back(Kinematics::Lag);
  int rc = 0;
  for (Kinematics kin : kins) {
    if (test == "1" || test == "all") {
      PrintTest1(kin, seeds, noise);
      PrintPerSpeed(kin, "workpartner", 0.25, noise, seeds);
    }
    if (test == "5" || test == "all") rc |= RunTest5(kin, seeds, noise);
  }
  return rc;
}

// Test 5 (Figure 52's kind of task): straights and turns linked into one
// loop that returns to the start. Each movement is planned from the previous
// goal when the running one has link_distance left (0.5 m) and joined to the
// rest of its path, as the movement lock does.
namespace {

struct Move {
  bool turn;
  double value;  // goahead distance (m) or turn angle (deg)
};
constexpr Move kTest5[] = {{false, 1.2}, {true, 90}, {false, 1.0}, {true, 90},
                           {false, 1.2}, {true, 90}, {false, 1.0}, {true, 90}};
constexpr double kTest5Curvature = 0.5;
constexpr double kTest5Speed = 0.3;

Plan PlanMove(const Move& m, const Pose2& from, const PlanLimits& lim) {
  if (!m.turn) return *PlanGoahead(from, m.value, 1, lim);
  return *PlanTurn(from, m.value, kTest5Curvature, 1, lim);
}

struct Test5Trial {
  double max_deviation = 0;     // true pose from the joined reference paths
  double final_error = 0;       // true final pose from the start
  double link_compute_us = 0;   // worst wall time of one link (plan + join)
  double min_link_speed = 1e9;  // lowest commanded speed within ±1 s of a link
  int links = 0;
  bool done = false;
};

Test5Trial RunLinked(const Robot& robot, Kinematics kin, double noise, uint64_t seed) {
  const FollowerConfig cfg = FollowerConfigFrom(robot.model);
  const double link_d = robot.model.link_distance;
  Car car{robot, PoseNoise({}, noise, seed), kin, {}};
  std::vector<RefPath> driven;  // every reference path, for the deviation
  PathFollower f(PlanMove(kTest5[0], {}, cfg.plan), cfg);
  driven.push_back(f.plan().segments[0]);
  f.SetSpeed(kTest5Speed);
  Test5Trial t;
  size_t next = 1;
  std::vector<double> speeds;
  std::vector<size_t> link_ticks;
  for (double time = 0; time < kMaxTrialTime && f.status() == FollowStatus::Running;
       time += kControlDt) {
    if (next < std::size(kTest5) && f.RemainingLength() <= link_d) {
      const auto t0 = std::chrono::steady_clock::now();
      const Plan rest = f.Rest();
      Plan linked = LinkPlans(rest, PlanMove(kTest5[next], rest.goal, cfg.plan));
      const auto t1 = std::chrono::steady_clock::now();
      t.link_compute_us =
          std::max(t.link_compute_us, std::chrono::duration<double, std::micro>(t1 - t0).count());
      driven.push_back(linked.segments[0]);
      f = PathFollower(std::move(linked), cfg, std::abs(car.truth.speed));
      f.SetSpeed(kTest5Speed);
      link_ticks.push_back(speeds.size());
      ++next;
      ++t.links;
    }
    const MotionCommand cmd = f.Tick(car.Measured());
    speeds.push_back(cmd.speed);
    car.Step(cmd);
    const Pose2 p = car.Pose();
    double dev = 1e9;
    for (const RefPath& r : driven) dev = std::min(dev, DeviationFrom(r, p.x, p.y));
    t.max_deviation = std::max(t.max_deviation, dev);
  }
  for (size_t tick : link_ticks) {
    for (size_t i = tick >= 10 ? tick - 10 : 0; i < std::min(speeds.size(), tick + 10); ++i) {
      t.min_link_speed = std::min(t.min_link_speed, speeds[i]);
    }
  }
  t.done = f.status() == FollowStatus::Done && next == std::size(kTest5);
  t.final_error = Distance(car.Pose(), Pose2{});
  return t;
}

}  // namespace

int RunTest5(Kinematics kin, int seeds, double noise) {
  const Robot robot = LoadRobot("moro");
  fmt::print(
      "\nTest 5 (`{}`): goahead(1.2) turn(d=90,c=0.5) goahead(1) turn(...) ... back to the "
      "start, moro at {} m/s, {} links, link at {} m left\n",
      KinematicsName(kin), kTest5Speed, std::size(kTest5) - 1, robot.model.link_distance);
  std::vector<double> devs, finals;
  double compute = 0, min_speed = 1e9;
  int done = 0;
  for (int s = 0; s < seeds; ++s) {
    const Test5Trial t = RunLinked(robot, kin, noise, 1000 * s + 5);
    devs.push_back(t.max_deviation);
    finals.push_back(t.final_error);
    compute = std::max(compute, t.link_compute_us);
    min_speed = std::min(min_speed, t.min_link_speed);
    done += t.done;
  }
  const Stats d = Summarise(devs), e = Summarise(finals);
  fmt::print("  max position error from the path: max {:.3f} m, mean {:.3f} m   (seed: 0.07 m)\n",
             d.max, d.mean);
  fmt::print("  final distance from the start:    max {:.3f} m, mean {:.3f} m\n", e.max, e.mean);
  fmt::print(
      "  time to link: 0 s of driving, the joined path drives from the same {:.1f} s period; "
      "worst compute {:.0f} us   (seed: ~0.1 s)\n",
      kControlDt, compute);
  fmt::print("  lowest commanded speed within 1 s of a link: {:.3f} m/s (set {:.1f})\n", min_speed,
             kTest5Speed);
  fmt::print("  completed: {}/{}\n", done, seeds);
  return done == seeds ? 0 : 1;
}
