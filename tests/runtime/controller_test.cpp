// The three-curvature position controller: equations (6a)–(8) as numbers,
// and closed-loop tracking of straight, arc and S-curve paths forwards and in
// reverse on the test unicycle (curvature-rate limit, steering lag).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "runtime/position_controller.h"
#include "unicycle.h"

namespace ilmr::motion {
namespace {

using testing::ConfigFor;
using testing::Drive;
using testing::Unicycle;
using testing::VehicleParams;

TEST(ChooseCurvature, Equations6To8) {
  const double step = 0.1;
  // (6a): current best, left second: c_now + 0.5·step·curr/(curr+left).
  EXPECT_NEAR(ChooseCurvature(0.2, step, 1, 3, 5), 0.2 + 0.05 * 0.25, 1e-12);
  // (6b): current best, right second: denominator curr+right.
  EXPECT_NEAR(ChooseCurvature(0.2, step, 1, 5, 3), 0.2 - 0.05 * 0.25, 1e-12);
  // (7): left best: c_now + step·(1 − 0.5·left/(curr+left)).
  EXPECT_NEAR(ChooseCurvature(0.2, step, 3, 1, 5), 0.2 + 0.1 * (1 - 0.5 * 0.25), 1e-12);
  // (8): right best.
  EXPECT_NEAR(ChooseCurvature(0.2, step, 3, 5, 1), 0.2 - 0.1 * (1 - 0.5 * 0.25), 1e-12);
  // Ties keep c_now; all zero (on the path) keeps it too.
  EXPECT_DOUBLE_EQ(ChooseCurvature(0.2, step, 1, 2, 2), 0.2);
  EXPECT_DOUBLE_EQ(ChooseCurvature(0.2, step, 0, 0, 0), 0.2);
}

TEST(ControlStep, TurnsTowardsThePathAndClips) {
  ControllerConfig cfg;
  const RefPath line = ArcPath({0, 0, 0}, 0, 5, 1);
  // Robot right of the line, heading along it: it must steer left.
  ControlDecision d = ControlStep(line, 0, {{0, -0.3, 0}, 0.3, 0}, cfg);
  EXPECT_GT(d.curvature, 0);
  EXPECT_LT(d.err_left, d.err_right);
  cfg.max_curvature = 0.05;
  d = ControlStep(line, 0, {{0, -0.3, 0}, 0.3, 0.05}, cfg);
  EXPECT_DOUBLE_EQ(d.curvature, 0.05);
  EXPECT_TRUE(d.clipped);
  // Reversing along the line (vehicle faces +x, drives −x), right of it.
  const RefPath back = ArcPath({5, 0, 0}, 0, 5, -1);
  d = ControlStep(back, 0, {{5, -0.3, 0}, -0.3, 0}, ControllerConfig{});
  // Backing up, a positive curvature swings the travel direction (−x) towards +y.
  EXPECT_GT(d.curvature, 0);
}

TEST(ControlStep, LookaheadGrowsWithSpeed) {
  ControllerConfig cfg;
  EXPECT_DOUBLE_EQ(LookaheadDistance(0.1, 0, cfg), cfg.min_lookahead);
  EXPECT_GT(LookaheadDistance(0.8, 0, cfg), LookaheadDistance(0.5, 0, cfg));
  EXPECT_GT(LookaheadDistance(0.5, 0.6, cfg), LookaheadDistance(0.5, 0, cfg));
  EXPECT_LE(LookaheadDistance(100, 10, cfg), cfg.max_lookahead);
}

struct TrackCase {
  const char* name;
  int direction;
  double speed;
};

RefPath SCurve(int dir) {
  const std::vector<Point2> pts{{0, 0}, {1.5, 0}, {3, 1}, {4.5, 2}, {6, 2}};
  return PolylinePath(pts, dir);
}

double TrackMaxDeviation(RefPath path, double speed, const VehicleParams& vp) {
  // The vehicle starts with straight wheels: arcs begin with a curvature step.
  Unicycle car{vp, path.Start()};
  Plan plan;
  AppendSegment(plan, std::move(path));
  PathFollower f(plan, ConfigFor(vp));
  f.SetSpeed(speed);
  const auto r = Drive(car, f);
  EXPECT_TRUE(r.done);
  EXPECT_LT(Distance(r.final_pose, plan.goal), 0.1);
  return r.max_deviation;
}

class Tracking : public ::testing::TestWithParam<int> {};

TEST_P(Tracking, StraightArcAndSCurve) {
  const int dir = GetParam();
  const VehicleParams moro;
  for (double v : {0.3, 0.8}) {
    EXPECT_LT(TrackMaxDeviation(ArcPath({0, 0, 0}, 0, 4, dir), v, moro), 0.01) << v;
    EXPECT_LT(TrackMaxDeviation(ArcPath({0, 0, 0}, 0.6, kPi / 0.6, dir), v, moro), 0.06) << v;
    EXPECT_LT(TrackMaxDeviation(SCurve(dir), v, moro), 0.08) << v;
  }
}

INSTANTIATE_TEST_SUITE_P(ForwardsAndReverse, Tracking, ::testing::Values(1, -1),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return std::string(p.param > 0 ? "Forwards" : "Reverse");
                         });

TEST(Tracking, RecoversFromAnOffset) {
  const VehicleParams moro;
  Unicycle car{moro, {0, 0.3, 0}};
  const Plan plan = *PlanGoahead({0, 0, 0}, 6, 1, PlanLimits{});
  PathFollower f(plan, ConfigFor(moro));
  f.SetSpeed(0.4);
  const auto r = Drive(car, f);
  ASSERT_TRUE(r.done);
  EXPECT_LT(std::abs(r.final_pose.y), 0.03);
}

// Issue 9 item 1: the controller steps from its own last command. Fed a
// reading 80 ms old (the measured curvature then lags the command by the
// steering lag and the age), stepping from the measurement builds curvature
// at about half of Δc and the loop oscillates until it loses the path.
struct DelayedRun {
  bool done = false;
  double max_deviation = 0;
  double ramp_rate = 0;  // 1/m/s: the commanded curvature's rise over the first 0.5 s
};

DelayedRun DriveWithOldReadings(const RefPath& path, double speed, double age) {
  const VehicleParams moro;
  Unicycle car{moro, path.Start()};
  Plan plan;
  AppendSegment(plan, path);
  FollowerConfig cfg = ConfigFor(moro);
  cfg.saturation_fix = false;  // no pre-steer: the controller ramps the curvature itself
  PathFollower f(plan, cfg, speed);
  f.SetSpeed(speed);
  car.v = speed;
  VehicleState reading = car.State();
  DelayedRun r;
  double c0 = 0, c5 = 0;
  for (int tick = 0; tick < 1200 && f.status() == FollowStatus::Running; ++tick) {
    const MotionCommand cmd = f.Tick(reading);
    if (tick == 0) c0 = cmd.curvature;
    if (tick == 5) c5 = cmd.curvature;
    // The reading the next period gets is `age` old at its control instant.
    car.Step(cmd, 0.1 - age, 10);
    reading = car.State();
    car.Step(cmd, age, 10);
    r.max_deviation = std::max(r.max_deviation, DeviationFrom(path, car.pose.x, car.pose.y));
  }
  r.done = f.status() == FollowStatus::Done;
  r.ramp_rate = (c5 - c0) / 0.5;
  return r;
}

TEST(ControlStep, StepsFromItsOwnCommandNotTheLaggingMeasurement) {
  // A straight, then a left arc of 0.8 1/m: the robot arrives with the wheel
  // straight and must build curvature at the rate limit.
  RefPath path = ArcPath({0, 0, 0}, 0, 1.0, 1);
  path = JoinPaths(path, ArcPath(path.End(), 0.8, kPi / 0.8, 1));
  for (double age : {0.0, 0.08}) {
    const DelayedRun r = DriveWithOldReadings(path, 0.5, age);
    EXPECT_TRUE(r.done) << "age " << age;
    EXPECT_LT(r.max_deviation, 0.045) << "age " << age;
  }
  // Entering an arc straight from a straight reading, the command climbs at
  // Δc·(1 − ½·ratio) of equation (7), ~0.76 1/m/s, not at the 0.31 1/m/s of
  // stepping from the measurement.
  const DelayedRun ramp = DriveWithOldReadings(ArcPath({0, 0, 0}, 0.8, 3.0, 1), 0.5, 0.08);
  EXPECT_GT(ramp.ramp_rate, 0.7);
}

TEST(ControlStep, PredictionStartsFromTheMeasuredCurvatureAtTheRateLimit) {
  // On an arc of 1.0 with the wheel still straight, the candidate c = 1.0
  // predicted with the rate limit ends outside the arc: its error is not 0.
  const RefPath arc = ArcPath({0, 0, 0}, 1.0, 1.5, 1);
  const double instant = PredictionError(arc, 0, 30, {0, 0, 0}, 1.0, 1.0,
                                         std::numeric_limits<double>::infinity(), 1.5, 1, 24);
  const double ramped = PredictionError(arc, 0, 30, {0, 0, 0}, 0.0, 1.0, 1.0 / 0.5, 1.5, 1, 24);
  EXPECT_LT(instant, 0.02);  // the chords' sagitta only
  EXPECT_GT(ramped, 10 * instant);
  // Brought forward: 0.1 s at 0.5 m/s on the arc of 1.0.
  const VehicleState ahead = PredictForward({{0, 0, 0}, 0.5, 1.0}, 0.1);
  EXPECT_NEAR(ahead.pose.h, 0.05, 1e-9);
  EXPECT_NEAR(ahead.pose.x, std::sin(0.05), 1e-9);
}

}  // namespace
}  // namespace ilmr::motion
