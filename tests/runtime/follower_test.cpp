// The path follower driving the test unicycle: the speed profile (never
// beyond max_accel, ends at zero, halts by decelerating), linking two and
// three movements without stopping, advancestop, record then followpath
// backwards, reverse-and-turn driven to the goal, open-ended goahead, and the
// saturation fix on a Workpartner-like vehicle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "unicycle.h"

namespace ilmr::motion {
namespace {

using testing::ConfigFor;
using testing::Drive;
using testing::Unicycle;
using testing::VehicleParams;

constexpr double kDt = 0.1;

void ExpectAccelWithin(const std::vector<MotionCommand>& cmds, double max_accel) {
  double prev = 0;
  for (const MotionCommand& c : cmds) {
    EXPECT_LE(std::abs(c.speed - prev), max_accel * kDt + 1e-9);
    prev = c.speed;
  }
}

TEST(SpeedProfile, NeverExceedsMaxAccelAndEndsAtZero) {
  const VehicleParams moro;
  for (double v : {0.2, 0.8}) {
    Unicycle car{moro, {}};
    PathFollower f(*PlanGoahead({}, 2.0, 1, PlanLimits{}), ConfigFor(moro));
    f.SetSpeed(v);
    const auto r = Drive(car, f);
    ASSERT_TRUE(r.done);
    ExpectAccelWithin(r.commands, moro.max_accel);
    EXPECT_DOUBLE_EQ(r.commands.back().speed, 0);
    double top = 0;
    for (const auto& c : r.commands) top = std::max(top, c.speed);
    EXPECT_NEAR(top, v, 1e-9);
    EXPECT_NEAR(r.final_pose.x, 2.0, 0.05);
  }
}

TEST(SpeedProfile, NextSpeedBrakesForTheEnd) {
  const SpeedLimits lim{0.8, 0.5, 0.1};
  EXPECT_DOUBLE_EQ(NextSpeed(0, 0.5, 10, lim), 0.05);
  EXPECT_DOUBLE_EQ(NextSpeed(0.5, 0.5, 10, lim), 0.5);
  EXPECT_LT(NextSpeed(0.5, 0.5, 0.2, lim), 0.5);
  EXPECT_DOUBLE_EQ(NextSpeed(0.5, 2.0, 10, lim), 0.55);  // set speed beyond max: accelerate
  EXPECT_DOUBLE_EQ(NextSpeed(0.8, 2.0, 10, lim), 0.8);   // ...up to max_speed only
}

TEST(Halt, DeceleratesNeverJumps) {
  const VehicleParams moro;
  Unicycle car{moro, {}};
  PathFollower f(*PlanGoahead({}, 10.0, 1, PlanLimits{}), ConfigFor(moro));
  f.SetSpeed(0.8);
  std::vector<MotionCommand> cmds;
  for (int i = 0; i < 40; ++i) cmds.push_back(f.Tick(car.State())), car.Step(cmds.back(), kDt);
  f.Halt();
  for (int i = 0; i < 40 && f.status() == FollowStatus::Running; ++i) {
    cmds.push_back(f.Tick(car.State()));
    car.Step(cmds.back(), kDt);
  }
  EXPECT_EQ(f.status(), FollowStatus::Halted);
  ExpectAccelWithin(cmds, moro.max_accel);
  EXPECT_DOUBLE_EQ(cmds.back().speed, 0);
}

// Drives `plans` one after the other, linking each to the next when the
// running one has link_distance left, as the VM's movement lock does.
struct LinkRun {
  std::vector<MotionCommand> commands;
  std::vector<Pose2> poses;
  std::vector<size_t> link_ticks;  // command index at each link
  double max_deviation = 0;
  Pose2 final_pose;
  bool done = false;
};

template <typename NextPlan>
LinkRun DriveLinked(const Plan& first, int count, NextPlan next, double link_distance) {
  const VehicleParams moro;
  Unicycle car{moro, first.segments[0].Start()};
  auto cfg = ConfigFor(moro);
  PathFollower f(first, cfg);
  f.SetSpeed(0.3);
  LinkRun run;
  int linked = 1;
  for (int i = 0; i < 2000 && f.status() == FollowStatus::Running; ++i) {
    if (linked < count && f.RemainingLength() <= link_distance) {
      const Plan rest = f.Rest();
      const double v = std::abs(car.v);
      run.max_deviation = std::max(run.max_deviation, f.max_deviation());
      f = PathFollower(LinkPlans(rest, next(linked, rest.goal)), cfg, v);
      f.SetSpeed(0.3);
      run.link_ticks.push_back(run.commands.size());
      ++linked;
    }
    run.commands.push_back(f.Tick(car.State()));
    car.Step(run.commands.back(), kDt);
    run.poses.push_back(car.pose);
  }
  run.max_deviation = std::max(run.max_deviation, f.max_deviation());
  run.done = f.status() == FollowStatus::Done && linked == count;
  run.final_pose = car.pose;
  return run;
}

TEST(Linking, TwoAndThreeMovementsWithoutStopping) {
  const PlanLimits lim;
  const auto next = [&](int i, const Pose2& from) {
    if (i == 1) return *PlanTurn(from, 90, 0.5, 1, lim);
    return *PlanGoahead(from, 1.0, 1, lim);
  };
  for (int count : {2, 3}) {
    const LinkRun r = DriveLinked(*PlanGoahead({}, 1.2, 1, lim), count, next, 0.5);
    ASSERT_TRUE(r.done) << count;
    // Around each link the robot keeps its set speed: no stop in between.
    ASSERT_EQ(r.link_ticks.size(), static_cast<size_t>(count - 1));
    // The first link comes when goahead(1.2) has 0.5 m left: after 0.7 m.
    EXPECT_GT(r.link_ticks[0], 20u);
    for (size_t tick : r.link_ticks) {
      for (size_t i = tick - 5; i < tick + 5; ++i) EXPECT_NEAR(r.commands[i].speed, 0.3, 1e-9) << i;
    }
    ExpectAccelWithin(r.commands, VehicleParams{}.max_accel);
    EXPECT_LT(r.max_deviation, 0.07);
    const Pose2 goal = count == 2 ? Pose2{3.2, 2, kPi / 2} : Pose2{3.2, 3, kPi / 2};
    EXPECT_LT(Distance(r.final_pose, goal), 0.05) << count;
  }
}

TEST(Follower, WholePlanIsAheadBeforeTheFirstTick) {
  const PathFollower f(*PlanGoahead({}, 1.2, 1, PlanLimits{}), ConfigFor(VehicleParams{}));
  EXPECT_NEAR(f.RemainingLength(), 1.2, 1e-9);
  EXPECT_NEAR(f.Rest().Length(), 1.2, 1e-9);
}

TEST(Follower, LosingThePathFailsCleanly) {
  const VehicleParams moro;
  Unicycle car{moro, {0, 3, 0}};
  PathFollower f(*PlanGoahead({}, 5, 1, PlanLimits{}), ConfigFor(moro));
  const auto r = Drive(car, f);
  EXPECT_EQ(f.status(), FollowStatus::Failed);
  EXPECT_NE(f.failure().find("from its path"), std::string::npos) << f.failure();
  EXPECT_DOUBLE_EQ(r.commands.back().speed, 0);
}

TEST(Follower, NonFiniteStateStopsByDeceleratingAndFails) {
  const VehicleParams moro;
  Unicycle car{moro, {}};
  PathFollower f(*PlanGoahead({}, 5, 1, PlanLimits{}), ConfigFor(moro));
  f.SetSpeed(0.5);
  std::vector<MotionCommand> cmds;
  for (int i = 0; i < 30; ++i) cmds.push_back(f.Tick(car.State())), car.Step(cmds.back(), kDt);
  for (int i = 0; i < 30 && f.status() == FollowStatus::Running; ++i) {
    VehicleState s = car.State();
    s.pose.x = NAN;
    cmds.push_back(f.Tick(s));
    EXPECT_TRUE(std::isfinite(cmds.back().speed) && std::isfinite(cmds.back().curvature));
    car.Step(cmds.back(), kDt);
  }
  EXPECT_EQ(f.status(), FollowStatus::Failed);
  EXPECT_NE(f.failure().find("not finite"), std::string::npos) << f.failure();
  ExpectAccelWithin(cmds, moro.max_accel);
  EXPECT_DOUBLE_EQ(cmds.back().speed, 0);
}

TEST(UseGoalpos, PlansFromThePreviousGoalNotTheMeasuredPose) {
  // goahead(2) is broken off at about 1.5 m. The next gotorelxy(2, 0) from
  // the measured pose ends near 3.6 m; with use(goalpos) it plans from the
  // previous goal and ends at 4 m.
  const VehicleParams moro;
  Unicycle car{moro, {}};
  const Plan first = *PlanGoahead({}, 2.0, 1, PlanLimits{});
  PathFollower f(first, ConfigFor(moro));
  f.SetSpeed(0.5);
  for (int i = 0; i < 500 && f.status() == FollowStatus::Running; ++i) {
    if (car.pose.x >= 1.5) f.Halt();
    car.Step(f.Tick(car.State()), kDt);
  }
  ASSERT_EQ(f.status(), FollowStatus::Halted);
  auto from_measured = PlanGotoRelXY(car.pose, 2, 0, std::nullopt, false, 1, PlanLimits{});
  auto from_goal = PlanGotoRelXY(first.goal, 2, 0, std::nullopt, false, 1, PlanLimits{});
  ASSERT_TRUE(from_measured.ok() && from_goal.ok());
  EXPECT_NEAR(from_goal->goal.x, 4.0, 1e-9);
  EXPECT_NEAR(from_goal->segments[0].Start().x, 2.0, 1e-9);
  EXPECT_LT(from_measured->goal.x, 3.8);
  EXPECT_GT(from_measured->goal.x, 3.4);
}

TEST(Turn, Figure20ReverseTurnIsDrivenBackwards) {
  // Speed(-0.3) Turn(d=-90,c=1): backs up along the arc to heading −90°.
  const VehicleParams moro;
  Unicycle car{moro, {}};
  auto plan = PlanTurn({}, -90, 1, SpeedSign(-0.3), PlanLimits{});
  ASSERT_TRUE(plan.ok());
  auto cfg = ConfigFor(moro);
  cfg.saturation_fix = true;  // pre-steer: the arc starts at curvature 1
  PathFollower f(*plan, cfg);
  f.SetSpeed(0.3);
  const auto r = Drive(car, f);
  ASSERT_TRUE(r.done);
  for (const auto& c : r.commands) EXPECT_LE(c.speed, 0);
  EXPECT_LT(Distance(r.final_pose, plan->goal), 0.05);
  EXPECT_NEAR(r.final_pose.h, -kPi / 2, 0.05);
  EXPECT_LT(r.max_deviation, 0.05);
}

TEST(Presteer, NeverBeyondTheMaximumCurvature) {
  // A path that starts sharper than the robot can steer (a recorded path's
  // short last piece, followed backwards): pre-steer asks for the maximum,
  // not for what the HAL would refuse.
  const VehicleParams moro;
  Plan plan;
  AppendSegment(plan, ArcPath({0, 0, 0}, 3.0, 0.2, 1));
  AppendSegment(plan, ArcPath(plan.segments.back().End(), 0, 2.0, 1));
  auto cfg = ConfigFor(moro);
  cfg.saturation_fix = true;
  PathFollower f(plan, cfg);
  f.SetSpeed(0.3);
  const MotionCommand first = f.Tick({{0, 0, 0}, 0, 0});
  EXPECT_LE(std::abs(first.curvature), cfg.controller.max_curvature + 1e-9);
  EXPECT_GT(std::abs(first.curvature), 0.0);
}

TEST(AdvanceStop, StopsShort) {
  const VehicleParams moro;
  Unicycle car{moro, {}};
  PathFollower f(AdvanceStop(*PlanGoahead({}, 3.0, 1, PlanLimits{}), 0.8), ConfigFor(moro));
  f.SetSpeed(0.5);
  const auto r = Drive(car, f);
  ASSERT_TRUE(r.done);
  EXPECT_NEAR(r.final_pose.x, 2.2, 0.03);
}

TEST(FollowPath, RecordThenFollowBackwardsReturns) {
  const VehicleParams moro;
  Unicycle car{moro, {}};
  auto go = PlanGotoXY({}, 4, 2, 90.0, false, 1, PlanLimits{});
  ASSERT_TRUE(go.ok());
  PathFollower f(*go, ConfigFor(moro));
  f.SetSpeed(0.4);
  // record: a point every pos_interval (0.5 m) of travel, and the end.
  std::vector<Point2> rec{{car.pose.x, car.pose.y}};
  for (int i = 0; i < 600 && f.status() == FollowStatus::Running; ++i) {
    car.Step(f.Tick(car.State()), kDt);
    if (Distance(car.pose.x, car.pose.y, rec.back().x, rec.back().y) >= 0.5) {
      rec.push_back({car.pose.x, car.pose.y});
    }
  }
  rec.push_back({car.pose.x, car.pose.y});
  ASSERT_EQ(f.status(), FollowStatus::Done);
  auto back = PlanFollowPath(rec, true, true, 1, PlanLimits{});
  ASSERT_TRUE(back.ok()) << back.error();
  PathFollower b(*back, ConfigFor(moro));
  b.SetSpeed(0.4);
  const auto r = Drive(car, b);
  ASSERT_TRUE(r.done);
  EXPECT_LT(Distance(r.final_pose, Pose2{}), 0.05);
  EXPECT_LT(std::abs(WrapAngle(r.final_pose.h)), 0.1);
  EXPECT_LT(r.max_deviation, 0.05);
}

TEST(ReverseAndTurn, DrivenToTheGoal) {
  const VehicleParams moro;
  Unicycle car{moro, {}};
  auto plan = PlanGotoXY({}, 0.0, 1.0, std::nullopt, true, 1, PlanLimits{});
  ASSERT_TRUE(plan.ok()) << plan.error();
  PathFollower f(*plan, ConfigFor(moro));
  f.SetSpeed(0.3);
  const auto r = Drive(car, f);
  ASSERT_TRUE(r.done);
  bool reversed = false;
  for (const auto& c : r.commands) reversed |= c.speed < 0;
  EXPECT_TRUE(reversed);
  EXPECT_LT(Distance(r.final_pose, plan->goal), 0.1);
}

TEST(Goahead, OpenEndedKeepsGoingUntilHalted) {
  const VehicleParams moro;
  Unicycle car{moro, {}};
  auto cfg = ConfigFor(moro);
  cfg.open_ended = true;
  PathFollower f(*PlanGoahead({}, std::nullopt, 1, cfg.plan), cfg);
  f.SetSpeed(0.8);
  for (int i = 0; i < 600; ++i) car.Step(f.Tick(car.State()), kDt);
  EXPECT_EQ(f.status(), FollowStatus::Running);
  EXPECT_GT(car.pose.x, kOpenEndedLength + 10);
  f.Halt();
  for (int i = 0; i < 40; ++i) car.Step(f.Tick(car.State()), kDt);
  EXPECT_EQ(f.status(), FollowStatus::Halted);
}

TEST(SaturationFix, ReducesWorkpartnerDeviation) {
  // Workpartner: turn(d=90,c=0.25) at its maximum curvature, 0.4 m/s.
  const VehicleParams wp{0.25, 0.8, 0.3, 0.3};
  double dev[2];
  for (int fix = 0; fix < 2; ++fix) {
    Unicycle car{wp, {}};
    auto cfg = ConfigFor(wp, 0.6);
    cfg.saturation_fix = fix == 1;
    PathFollower f(*PlanTurn({}, 90, 0.25, 1, cfg.plan), cfg);
    f.SetSpeed(0.4);
    const auto r = Drive(car, f);
    ASSERT_TRUE(r.done);
    ExpectAccelWithin(r.commands, wp.max_accel);
    dev[fix] = r.max_deviation;
  }
  EXPECT_GT(dev[0], 0.03) << dev[1];
  EXPECT_LT(dev[1], dev[0] / 3) << dev[0];
}

TEST(SaturationFix, HoldsAgainstPoseNoiseAtTheMaximum) {
  // The turn at the maximum curvature with ±2 cm pose jitter: without the fix
  // the clipped controller drifts outwards; with it the robot stays close.
  const VehicleParams wp{0.25, 0.8, 0.3, 0.3};
  double dev[2];
  for (int fix = 0; fix < 2; ++fix) {
    std::mt19937 gen(42);
    const auto jitter = [&] { return 0.02 * (2.0 * gen() / std::mt19937::max() - 1.0); };
    Unicycle car{wp, {}};
    auto cfg = ConfigFor(wp, 0.6);
    cfg.saturation_fix = fix == 1;
    const Plan plan = *PlanTurn({}, 90, 0.25, 1, cfg.plan);
    PathFollower f(plan, cfg);
    f.SetSpeed(0.3);
    double worst = 0;
    for (int i = 0; i < 1000 && f.status() == FollowStatus::Running; ++i) {
      VehicleState s = car.State();
      s.pose.x += jitter();
      s.pose.y += jitter();
      car.Step(f.Tick(s), kDt);
      worst = std::max(worst, DeviationFrom(plan.segments[0], car.pose.x, car.pose.y));
    }
    ASSERT_EQ(f.status(), FollowStatus::Done);
    dev[fix] = worst;
  }
  EXPECT_GT(dev[0], 0.06);
  EXPECT_LT(dev[1], 0.04);
}

}  // namespace
}  // namespace ilmr::motion
