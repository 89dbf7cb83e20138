// Movement commands on the simulated robot: distance, turn tracking within
// the seed's Test 1 bound, linking without a stop (Test 5), use(goalpos),
// advancestop, record and followpath back, and halts as decelerations.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "tests/commands/rig.h"

namespace ilmr::test {
namespace {

constexpr double kDeg = 180.0 / 3.141592653589793;

TEST(Goahead, TwoMetresEndsWithinAFewCentimetres) {
  Rig rig("locate(0,0,0)\na = goahead(2)\nwait(a)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_EQ(rig.Ok("a"), Outcome::Done);
  EXPECT_NEAR(rig.Truth().x, 2.0, 0.05);
  EXPECT_NEAR(rig.Truth().y, 0.0, 0.05);
  EXPECT_NEAR(rig.Var("a").Get(Field::Dist), 2.0, 0.05);
  EXPECT_NEAR(rig.Var("a").Get(Field::X), 2.0, 0.05);
  EXPECT_LT(std::abs(rig.speeds.back()), 0.05);
}

TEST(Goahead, NegativeDistanceDrivesBack) {
  Rig rig("locate(0,0,0)\na = goahead(-1)\nwait(a)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_NEAR(rig.Truth().x, -1.0, 0.05);
  EXPECT_LT(*std::min_element(rig.speeds.begin(), rig.speeds.end()), -0.1);
}

TEST(Turn, ExactFormOnMoroTracksWithinTheSeedsBound) {
  // Seed Test 1 / Table 10: turn(d=90,c=0.6) on MoRo, max deviation 0.08 m.
  Rig rig("locate(0,0,0)\nspeed(0.4)\nt = turn(d=90,c=0.6)\nwait(t)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_EQ(rig.Ok("t"), Outcome::Done);
  EXPECT_LE(rig.Motion().MaxDeviation(), 0.08);
  EXPECT_NEAR(rig.Truth().h * kDeg, 90, 8);
  // The arc of radius 1/0.6 ends at (r, r).
  EXPECT_NEAR(rig.Truth().x, 1 / 0.6, 0.15);
  EXPECT_NEAR(rig.Truth().y, 1 / 0.6, 0.15);
}

TEST(Turn, CurvatureFromAVariableBeyondTheMaximumIsRefused) {
  Rig rig("c = 3\nt = turn(d=90,c=c)\nwait(t)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_EQ(rig.Ok("t"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunCurvatureAboveMax]"), std::string::npos) << rig.Notes();
  EXPECT_LT(rig.sim->TrueDistance(), 0.01);
}

// The minimum true speed between the first link and the last one.
double MinSpeedAcrossLinks(const Rig& rig) {
  auto links = rig.Ticks(EventKind::CommandLinked);
  double lo = 1e9;
  for (uint64_t t = links.front(); t <= links.back() + 20 && t < rig.speeds.size(); ++t) {
    lo = std::min(lo, std::abs(rig.speeds[t]));
  }
  return lo;
}

TEST(Linking, TwoMovementsWithoutAStop) {
  Rig rig("locate(0,0,0)\nspeed(0.3)\ngoahead(1.2)\nb = turn(d=90,c=0.5)\nwait(b)\n");
  ASSERT_TRUE(rig.Run());
  ASSERT_EQ(rig.Count(EventKind::CommandLinked), 1);
  EXPECT_GT(MinSpeedAcrossLinks(rig), 0.2);
  EXPECT_EQ(rig.Ok("b"), Outcome::Done);
  EXPECT_NEAR(rig.Truth().h * kDeg, 90, 8);
}

TEST(Linking, ThreeMovementsWithoutAStop) {
  Rig rig("locate(0,0,0)\nspeed(0.3)\ngoahead(1.2)\nturn(d=90,c=0.5)\nc = goahead(1.2)\nwait(c)\n");
  ASSERT_TRUE(rig.Run());
  ASSERT_EQ(rig.Count(EventKind::CommandLinked), 2);
  EXPECT_GT(MinSpeedAcrossLinks(rig), 0.2);
  // 1.2 + the arc's radius 2 ahead, radius 2 + 1.2 to the left.
  EXPECT_NEAR(rig.Truth().x, 3.2, 0.15);
  EXPECT_NEAR(rig.Truth().y, 3.2, 0.15);
  EXPECT_LE(rig.Motion().MaxDeviation(), 0.1);
}

// No link across a curvature step the steering cannot make without the
// heading running off (docs/MOTION.md, "Linking"): turn(d=90,c=1.2)'s arc
// onto goahead's straight at 0.3 m/s (Δc 1.2, about 3° by the rule) stops on
// the arc's end and the straight steers from rest: the heading stays within
// 4.9° of 90°, where linked it overshot by 24° (Figure 20's turn(left) into
// goahead(3) swung ±17°). The same step at 0.1 m/s (1° by the rule) links.
TEST(Linking, NotAcrossACurvatureStepTheSteeringCannotMake) {
  for (double v : {0.3, 0.1}) {
    Rig rig(
        fmt::format("locate(0,0,0)\nspeed({})\nturn(d=90,c=1.2)\ng = goahead(2)\nwait(g)\n", v));
    rig.vm->Load(rig.program);
    double worst = 0;
    bool past_turn = false;
    while (!rig.vm->Finished() && rig.sim->Now() < 60) {
      rig.Step();
      const double h = rig.Truth().h * kDeg;
      past_turn |= h > 85;
      if (past_turn) worst = std::max(worst, std::abs(h - 90));
    }
    EXPECT_EQ(rig.Ok("g"), Outcome::Done);
    EXPECT_TRUE(past_turn) << "speed " << v;
    if (v > 0.2) {
      EXPECT_EQ(rig.Count(EventKind::CommandLinked), 0);
      EXPECT_LT(worst, 6.0);
    } else {
      EXPECT_EQ(rig.Count(EventKind::CommandLinked), 1);
    }
    RecordProperty(fmt::format("heading_off_deg_at_{}", v), std::to_string(worst));
  }
}

TEST(UseGoalPos, PlansFromThePreviousGoalNotTheMeasuredPose) {
  // The robot is at (0, 0); the previous goal is 0.3 m to its left (drift).
  for (bool goalpos : {true, false}) {
    Rig rig(std::string(goalpos ? "use(goalpos)\n" : "use(abspos)\n") +
            "b = goahead(6)\nwait(b)\n");
    rig.env->Settings().SetLastGoal({0, 0.3, 0});
    ASSERT_TRUE(rig.Run());
    ASSERT_FALSE(rig.Motion().Plans().empty());
    EXPECT_NEAR(rig.Motion().Plans()[0].segments[0].Start().y, goalpos ? 0.3 : 0.0, 0.01);
    EXPECT_NEAR(rig.Truth().x, 6.0, 0.1) << goalpos;
    // The controller pulls the robot over to the goal's line (it overshoots
    // a lateral step: see the report), or keeps it on its own.
    if (goalpos) {
      EXPECT_GT(rig.Truth().y, 0.15);
    } else {
      EXPECT_NEAR(rig.Truth().y, 0.0, 0.08);
    }
  }
}

TEST(AdvanceStop, TheNextMovementStopsShort) {
  Rig rig("locate(0,0,0)\nadvancestop(0.5)\na = goahead(2)\nwait(a)\nb = goahead(1)\nwait(b)\n");
  ASSERT_TRUE(rig.Run());
  // 2 − 0.5, then the full 1 m: advancestop applies to one movement only.
  EXPECT_NEAR(rig.Var("a").Get(Field::X), 1.5, 0.05);
  EXPECT_NEAR(rig.Truth().x, 2.5, 0.07);
}

TEST(Record, FollowPathBackwardsReturnsToTheStart) {
  Rig rig(
      "locate(0,0,0)\nrecord(p1)\na = gotoxy(4,1.5,0)\nwait(a)\nrecord(close)\n"
      "b = followpath(p1,reverse,backwards)\nwait(b)\n");
  ASSERT_TRUE(rig.Run(200));
  EXPECT_EQ(rig.Ok("a"), Outcome::Done);
  EXPECT_EQ(rig.Ok("b"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Truth().x, 0.0, 0.15);
  EXPECT_NEAR(rig.Truth().y, 0.0, 0.15);
}

TEST(Record, FollowPathForwardsRepeatsTheRecordedPath) {
  Rig rig(
      "locate(0,0,0)\nrecord(p1)\na = gotoxy(4,1.5,0)\nwait(a)\nrecord(close)\n"
      "b = followpath(p1,reverse,backwards)\nwait(b)\nc = followpath(p1)\nwait(c)\n");
  ASSERT_TRUE(rig.Run(300));
  EXPECT_EQ(rig.Ok("c"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Truth().x, 4.0, 0.15);
  EXPECT_NEAR(rig.Truth().y, 1.5, 0.15);
}

// A recorded path is followed as it was driven: the robot's heading at each
// point is the path's tangent there. turn(d=90,c=1.2) is turn(left)'s arc on
// MoRo (0.9 × max curvature); its 0.5 m chords (pos_interval) are 17° off the
// arc's tangent, and with the chord as the end tangent followpath backwards
// ended 5-11° askew at the recording's start (Figure 20's ToDoor; see
// tests/data/pending/README.md). Now it ends on the recorded heading.
TEST(Record, FollowPathBackwardsEndsOnTheRecordedHeading) {
  for (uint64_t seed : {1, 2, 3}) {
    Rig rig(
        "locate(0,0,0)\nspeed(0.3)\nrecord(p1)\na = turn(d=90,c=1.2)\nwait(a)\n"
        "b = goahead(2)\nwait(b)\nrecord(close)\n"
        "speed(-0.3)\nf = followpath(p1,backwards)\nwait(f)\n",
        "moro", "open", seed);
    ASSERT_TRUE(rig.Run(200));
    EXPECT_EQ(rig.Ok("f"), Outcome::Done) << rig.Notes();
    EXPECT_NEAR(rig.Truth().x, 0.0, 0.05) << "seed " << seed;
    EXPECT_NEAR(rig.Truth().y, 0.0, 0.05) << "seed " << seed;
    EXPECT_NEAR(rig.Truth().h * 180 / kPi, 0.0, 3.0) << "seed " << seed;
  }
}

// A recording over a reversal keeps the cusp: followpath drives the piece
// that was reversed reversing again (there and back: forwards, then
// backwards), stopping between, instead of one smooth curve with a 180°
// kink through it.
TEST(Record, FollowPathRetracesAReversalInTheRecording) {
  Rig rig(
      "locate(0,0,0)\nspeed(0.3)\nrecord(p1)\na = goahead(2)\nwait(a)\n"
      "speed(-0.3)\nb = turn(d=-30,c=0.8)\nwait(b)\nspeed(0.3)\nc = goahead(1.5)\nwait(c)\n"
      "record(close)\nspeed(-0.3)\nf = followpath(p1,backwards)\nwait(f)\n");
  ASSERT_TRUE(rig.Run(300));
  EXPECT_EQ(rig.Ok("c"), Outcome::Done) << rig.Notes();
  EXPECT_EQ(rig.Ok("f"), Outcome::Done) << rig.Notes();
  const auto travel = rig.env->Paths().FindPathTravel("p1");
  ASSERT_FALSE(travel.empty());
  int cusps = 0;
  for (size_t i = 2; i < travel.size(); ++i) cusps += travel[i].dir != travel[i - 1].dir;
  EXPECT_EQ(cusps, 2);
  // Followed backwards with a negative speed: reversing, then forwards over
  // the reversed piece, then reversing again: three segments.
  const motion::Plan& plan = rig.Motion().Plans().back();
  ASSERT_EQ(plan.segments.size(), 3u);
  EXPECT_EQ(plan.segments[0].direction, -1);
  EXPECT_EQ(plan.segments[1].direction, 1);
  EXPECT_EQ(plan.segments[2].direction, -1);
  EXPECT_NEAR(rig.Truth().x, 0.0, 0.08);
  EXPECT_NEAR(rig.Truth().y, 0.0, 0.08);
  EXPECT_NEAR(rig.Truth().h * 180 / kPi, 0.0, 3.0);
}

TEST(Halt, BreakDeceleratesWithinMaxAccel) {
  Rig rig("locate(0,0,0)\nspeed(0.6)\ng = goahead()\nwait(4)\nbreak(goahead)\nwait(3)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_EQ(rig.Ok("g"), Outcome::Broken);
  rig.ExpectControlledStop();
}

TEST(Speed, AppliesAtOnceToTheRunningMovement) {
  Rig rig("locate(0,0,0)\nspeed(0.3)\na = goahead(6)\nwait(3)\nspeed(0.6)\nwait(a)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_GT(*std::max_element(rig.speeds.begin(), rig.speeds.end()), 0.55);
  EXPECT_NEAR(rig.Truth().x, 6.0, 0.07);
}

TEST(Speed, FromAVariableBeyondMaxSpeedIsRefused) {
  Rig rig("v = 1.5\ns = speed(v)\nwait(s)\na = goahead(1)\nwait(a)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_EQ(rig.Ok("s"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunSpeedAboveMax]"), std::string::npos) << rig.Notes();
  // The refused speed is not used: the movement runs at the default speed.
  EXPECT_LE(*std::max_element(rig.speeds.begin(), rig.speeds.end()),
            rig.model.default_speed + 0.01);
}

TEST(Speed, WithWTakesEffectWhenTheMovementEnds) {
  Rig rig(
      "locate(0,0,0)\nspeed(0.3)\na = goahead(2)\nspeed(0.6,w)\nwait(a)\nb = "
      "goahead(3)\nwait(b)\n");
  ASSERT_TRUE(rig.Run());
  double before = 0;
  for (size_t i = 0; i < 600 && i < rig.speeds.size(); ++i)
    before = std::max(before, rig.speeds[i]);
  EXPECT_LE(before, 0.31);
  EXPECT_GT(*std::max_element(rig.speeds.begin(), rig.speeds.end()), 0.55);
}

}  // namespace
}  // namespace ilmr::test

namespace ilmr::test {
namespace {

TEST(FollowWall, KeepsTheMiddleOfTheOfficeCorridor) {
  Rig rig("speed(0.5)\nf = followwall(middle)\nwait(30)\nbreak(followwall)\nwait(2)\n", "moro",
          "office");
  ASSERT_TRUE(rig.Run(60));
  EXPECT_EQ(rig.Ok("f"), Outcome::Broken);
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  // From the lab at x = −4 through its door into the corridor (y −1…1).
  EXPECT_GT(rig.Truth().x, 6.0);
  EXPECT_NEAR(rig.Truth().y, 0.0, 0.3);
  EXPECT_GT(rig.Var("f").Get(Field::Dist), 10.0);
  rig.ExpectControlledStop();
}

}  // namespace
}  // namespace ilmr::test
