// Motion fidelity through the real stack (issue 9): readings brought forward
// to the control instant, the square on MoRo at the worst reading age, a
// movement done only when the robot has stopped (so the next one
// pre-steers), and the wheel holding the end curvature while braking.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "rig.h"
#include "runtime/ref_path.h"

namespace ilmr::test {
namespace {

// The true pose in the runtime's frame.
motion::Pose2 TrueNav(const Rig& rig) {
  const hal::Pose p = rig.sim->WorldToNav(rig.sim->TruePose());
  return {p.x, p.y, p.h};
}

TEST(Readings, AreBroughtForwardToTheControlInstant) {
  Rig rig("speed(0.4)\ngoahead(6)\n");
  rig.vm->Load(rig.program);
  // Odometry is published every 0.1 s on the simulator's phase; 90 ms after
  // a reading the robot at 0.4 m/s is 3.6 cm past it.
  while (rig.sim->Now() < 3.0 - 1e-9) rig.Step();
  for (int i = 0; i < 9; ++i) rig.Step();
  ASSERT_NEAR(rig.sim->Truth().speed, 0.4, 1e-6);
  runtime::SensorFault fault;
  auto s = rig.env->ReadState(&fault);
  ASSERT_TRUE(s.has_value());
  const motion::Pose2 truth = TrueNav(rig);
  EXPECT_NEAR(s->pose.x, truth.x, 0.012);
  EXPECT_NEAR(s->pose.y, truth.y, 0.012);
}

// examples/square.ilmr (two laps) on MoRo with every control instant 90 ms
// after the odometry reading (the task starts 9 physics steps into an
// odometry period): it completes and tracks within the seed's bound.
TEST(Readings, SquareTracksAtTheWorstReadingAge) {
  std::ifstream in(std::string(ILMR_SOURCE_DIR) + "/examples/square.ilmr");
  std::stringstream text;
  text << in.rdbuf();
  const std::string task = text.str();
  ASSERT_FALSE(task.empty());
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    Rig rig(task, "moro", "open", seed);
    rig.sim->Advance(0.09);
    rig.vm->Load(rig.program);
    double worst = 0;
    while (!rig.vm->Finished() && rig.sim->Now() < 200) {
      rig.Step();
      const auto& sample = rig.env->Sample();
      if (!sample.active || rig.env->Plans().empty()) continue;
      const motion::Pose2 t = TrueNav(rig);
      double d = 1e9;
      for (const auto& seg : rig.env->Plans().back().segments)
        d = std::min(d, motion::DeviationFrom(seg, t.x, t.y));
      worst = std::max(worst, d);
    }
    EXPECT_TRUE(rig.vm->Finished()) << "seed " << seed;
    EXPECT_EQ(rig.Ok("lap"), Outcome::Done) << rig.Notes();
    EXPECT_LT(worst, 0.06) << "seed " << seed;
  }
}

// Item 4: a movement is done when the measured speed is below the creep
// threshold, so the next one starts from rest and pre-steers to its
// curvature before moving off.
TEST(DoneAtRest, TheNextMovementStartsFromRestAndPreSteers) {
  Rig rig("speed(0.5)\na = goahead(1.5)\nwait(a)\nb = turn(d=90,c=1.2)\nwait(b)\n");
  rig.vm->Load(rig.program);
  double speed_at_done = -1, curvature_when_moving = -1;
  bool moving_again = false;
  while (!rig.vm->Finished() && rig.sim->Now() < 60) {
    rig.Step();
    if (speed_at_done < 0 && rig.Var("a").Ok() == Outcome::Done)
      speed_at_done = std::abs(rig.sim->Truth().speed);
    if (speed_at_done >= 0 && !moving_again && rig.sim->Truth().speed > 0.05) {
      moving_again = true;
      curvature_when_moving = rig.sim->Truth().curvature;
    }
  }
  ASSERT_TRUE(rig.vm->Finished());
  EXPECT_EQ(rig.Ok("b"), Outcome::Done) << rig.Notes();
  EXPECT_GE(speed_at_done, 0);
  EXPECT_LT(speed_at_done, motion::kCreepSpeed);
  ASSERT_TRUE(moving_again);
  // Pre-steered: the wheel is (nearly) at the arc's curvature before the
  // robot rolls.
  EXPECT_GT(curvature_when_moving, 1.0);
}

// Item 5: braking at the end of a turn the wheel holds the arc's curvature
// (before, the look-ahead ran past the end and the wheel wandered to 0.73).
TEST(EndOfPath, TheWheelHoldsTheFinalCurvatureWhileBraking) {
  for (double v : {0.3, 0.6}) {
    Rig rig("speed(" + std::to_string(v) + ")\na = turn(d=90,c=0.5)\nwait(a)\nwait(1)\n");
    ASSERT_TRUE(rig.Run(60));
    EXPECT_EQ(rig.Ok("a"), Outcome::Done);
    EXPECT_NEAR(rig.sim->Truth().curvature, 0.5, 0.05) << v;
    EXPECT_NEAR(rig.hal->LastDrive().curvature, 0.5, 0.05) << v;
  }
}

// Item 3: one place (FollowerConfigFrom) decides which vehicle gets the
// saturation fix (pre-steer at a standstill, hold at saturation), and
// ilmr-run's configuration is that decision: MoRo (front-steered) and the
// differential drive get it; Workpartner (articulated: pre-steering at a
// standstill swings its front body into the turn) does not
// (bench/experiments/README.md has the figures).
TEST(SaturationFix, OnePlaceDecidesWhichVehicleGetsIt) {
  for (const char* robot : {"moro", "diffdrive", "workpartner"}) {
    Rig rig("", robot);
    const bool fix = rig.env->FollowerConfig().saturation_fix;
    EXPECT_EQ(fix, motion::FollowerConfigFrom(rig.model).saturation_fix) << robot;
    EXPECT_EQ(fix, std::string(robot) != "workpartner") << robot;
  }
}

}  // namespace
}  // namespace ilmr::test
