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
#include "tests/common/temp_dir.h"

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
      const auto& sample = rig.Motion().Latest();
      if (!sample.active || rig.Motion().Plans().empty()) continue;
      const motion::Pose2 t = TrueNav(rig);
      double d = 1e9;
      for (const auto& seg : rig.Motion().Plans().back().segments)
        d = std::min(d, motion::DeviationFrom(seg, t.x, t.y));
      worst = std::max(worst, d);
    }
    EXPECT_TRUE(rig.vm->Finished()) << "seed " << seed;
    EXPECT_EQ(rig.Ok("lap"), Outcome::Done) << rig.Notes();
    EXPECT_LT(worst, 0.06) << "seed " << seed;
  }
}

// Item 8: linking at 0.6 m/s tracks as well as one joined path (the issue
// measured 0.036 m joined against 0.26 m linked; bench/experiments has both
// on the same seeds: 0.040 joined, 0.038 linked).
TEST(Linking, AtHighSpeedTracksLikeOneJoinedPath) {
  const char* task =
      "locate(0,0,0)\nspeed(0.6)\ngoahead(1.2)\nturn(d=90,c=0.5)\ngoahead(1.2)\nturn(d=90,c=0.5)\n"
      "goahead(1.2)\nturn(d=90,c=0.5)\ngoahead(1.2)\nlast = turn(d=90,c=0.5)\nwait(last)\n";
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    Rig rig(task, "moro", "open", seed);
    rig.vm->Load(rig.program);
    double worst = 0;
    double slowest = 1e9;
    while (!rig.vm->Finished() && rig.sim->Now() < 60) {
      rig.Step();
      if (!rig.env->Drive().Active() || rig.Motion().Plans().empty()) continue;
      const motion::Pose2 t = TrueNav(rig);
      double d = 1e9;
      for (const auto& seg : rig.Motion().Plans().back().segments)
        d = std::min(d, motion::DeviationFrom(seg, t.x, t.y));
      worst = std::max(worst, d);
      if (rig.sim->Now() > 2 && rig.sim->Now() < 12)
        slowest = std::min(slowest, rig.sim->Truth().speed);
    }
    EXPECT_EQ(rig.Ok("last"), Outcome::Done) << rig.Notes();
    EXPECT_EQ(rig.Count(EventKind::CommandLinked), 7) << "seed " << seed;
    EXPECT_LT(worst, 0.05) << "seed " << seed;
    EXPECT_GT(slowest, 0.55) << "seed " << seed;  // no stop at the links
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

// ---- followwall (item 7) ----

// A world file in the test process's folder (the rig loads worlds by
// path), removed at exit.
std::string WorldFile(const std::string& name, const std::string& text) {
  static const TempDir dir("ilmr-motion");
  return dir.Write(name, text);
}

// The distance of the true reference point from the wall y = a·x + b (world).
double FromLine(const Rig& rig, double a, double b) {
  const hal::Pose p = rig.sim->TruePose();
  return std::abs(a * p.x - p.y + b) / std::sqrt(a * a + 1);
}

// A wall converging on the path at 35° (a fit steeper than 0.5 rad) was
// discarded and the robot planned straight ahead into it; it now turns along.
TEST(FollowWall, FollowsAWallSteeperThanHalfARadian) {
  const double a = -0.7;  // y = 2.5 − 0.7·x: crosses the path at x = 3.6
  const std::string world = WorldFile("steep.world", "start 0 0 0\nwall -3 4.6 12 -5.9\n");
  Rig rig("speed(0.3)\nf = followwall(left,1)\nwait(25)\nbreak(followwall)\nwait(2)\n", "moro",
          world);
  ASSERT_TRUE(rig.Run(40));
  EXPECT_EQ(rig.sim->CollisionCount(), 0u) << rig.Notes();
  EXPECT_NEAR(FromLine(rig, a, 2.5), 1.0, 0.1);
}

// A wall 4.2 m to the side (beyond the 4 m the fit looked) is seen when the
// desired distance is 3 m, and reached within 3 m of travel.
TEST(FollowWall, SeesAWallFartherThanFourMetres) {
  const std::string world = WorldFile("far.world", "start 0 0 0\nwall -5 4.2 60 4.2\n");
  Rig rig("speed(0.3)\nf = followwall(left,3)\nwait(20)\nbreak(followwall)\nwait(2)\n", "moro",
          world);
  rig.vm->Load(rig.program);
  double reached_at = -1, excess = 0;
  while (!rig.vm->Finished() && rig.sim->Now() < 40) {
    rig.Step();
    const double d = 4.2 - rig.sim->TruePose().y;
    if (reached_at < 0 && std::abs(d - 3) < 0.05) reached_at = rig.sim->TruePose().x;
    excess = std::max(excess, 3 - d);
  }
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  EXPECT_GT(reached_at, 0);
  EXPECT_LT(reached_at, 3.0);
  EXPECT_LT(excess, 0.05);  // the seed's 0.02–0.05 m
  EXPECT_NEAR(4.2 - rig.sim->TruePose().y, 3, 0.05);
}

// followwall(middle) at 0.3 m/s from the office start passes the lab door
// (before: it hit the frame at 10.5 s, the two wall fits pulled apart by the
// door's edges) and keeps the corridor's middle.
TEST(FollowWall, MiddlePassesTheLabDoorAtLowSpeed) {
  Rig rig("speed(0.3)\nf = followwall(middle)\nwait(40)\nbreak(followwall)\nwait(2)\n", "moro",
          "office");
  double worst_in_door = 0;
  rig.vm->Load(rig.program);
  while (!rig.vm->Finished() && rig.sim->Now() < 60) {
    rig.Step();
    const hal::Pose p = rig.sim->TruePose();
    if (std::abs(p.x) < 0.6) worst_in_door = std::max(worst_in_door, std::abs(p.y));
  }
  EXPECT_EQ(rig.sim->CollisionCount(), 0u) << rig.Notes();
  EXPECT_GT(rig.Truth().x, 6.0);
  EXPECT_LT(worst_in_door, 0.08);
  EXPECT_NEAR(rig.Truth().y, 0.0, 0.1);
}

// followwall(left,0.5) approached from 1.7 m (Table 12's 1.2 m deviation):
// the first plan's Bezier reached the line at ~15° with MoRo's front corner
// 0.96 m ahead of the reference point swinging into the wall (3 of 10 seeds
// collided, 1 cm left on the approach from 1.5 m). The approach is now
// stretched until the front corners stay 0.1 m off the fitted wall.
TEST(FollowWall, ApproachesAHalfMetreWallWithoutTouchingIt) {
  const std::string world = WorldFile("wall17.world", "start 0 0 0\nwall -5 1.7 80 1.7\n");
  for (uint64_t i = 0; i < 10; ++i) {
    const uint64_t seed = 1000 * i + 17;  // the experiments' seeds
    Rig rig("speed(0.3)\nf = followwall(left,0.5)\nwait(30)\nbreak(followwall)\nwait(2)\n", "moro",
            world, seed);
    const auto& vp = rig.sim->Params();
    const double front = vp.footprint_offset + vp.length / 2;
    double gap = 1e9;
    rig.vm->Load(rig.program);
    while (!rig.vm->Finished() && rig.sim->Now() < 45) {
      rig.Step();
      const hal::Pose p = rig.sim->TruePose();
      gap = std::min(gap, 1.7 - (p.y + front * std::sin(p.h) + vp.width / 2 * std::cos(p.h)));
    }
    EXPECT_TRUE(rig.vm->Finished()) << "seed " << seed;
    EXPECT_EQ(rig.sim->CollisionCount(), 0u) << "seed " << seed << rig.Notes();
    EXPECT_GT(gap, 0.05) << "seed " << seed;
    EXPECT_NEAR(1.7 - rig.sim->TruePose().y, 0.5, 0.05) << "seed " << seed;
  }
}

}  // namespace
}  // namespace ilmr::test
