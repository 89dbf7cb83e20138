// The way the robot came and the way back along it (runtime/trail.h):
// followpath(home), Go_Charger's way to its charger.
#include "runtime/trail.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace ilmr::motion;

// Drives `trail` from `from` along a straight of `length` m in its heading
// at `speed` (negative: reversing, the heading kept), 1 cm a step; returns
// the pose at the end.
Pose2 Drive(Trail& trail, Pose2 from, double length, double speed) {
  const int dir = speed < 0 ? -1 : 1;
  for (double s = 0; s < length; s += 0.01) {
    from.x += dir * 0.01 * std::cos(from.h);
    from.y += dir * 0.01 * std::sin(from.h);
    trail.Step(from, speed);
  }
  return from;
}

// The same on a circle of curvature c (left positive), turning by `angle`.
Pose2 DriveArc(Trail& trail, Pose2 from, double c, double angle, double speed) {
  const double len = std::abs(angle / c);
  const double ds = speed < 0 ? -0.01 : 0.01;
  for (double s = 0; s < len; s += 0.01) {
    from = AdvanceOnArc(from, c, ds);
    trail.Step(from, speed);
  }
  return from;
}

TEST(Trail, KeepsAPointEverySpacingOfTravelAndNoneWhileStanding) {
  Trail t;
  t.Step({0, 0, 0}, 0);
  EXPECT_EQ(t.Points().size(), 1u) << "the start, before it moves";
  t.Step({0.02, 0, 0}, 0.0);
  EXPECT_EQ(t.Points().size(), 1u) << "standing (odometry noise)";
  Drive(t, {0, 0, 0}, 2.0, 0.5);
  EXPECT_NEAR(static_cast<double>(t.Points().size()), 21, 1);
}

TEST(Trail, ABoundedTrailDropsEveryOtherPointAndKeepsItsStart) {
  Trail t;
  t.Step({0, 0, 0}, 0);
  Drive(t, {0, 0, 0}, kMaxTrailPoints * kTrailSpacing * 1.5, 1.0);
  EXPECT_LT(t.Points().size(), kMaxTrailPoints);
  EXPECT_GT(t.Spacing(), kTrailSpacing);
  EXPECT_DOUBLE_EQ(t.Points().front().x, 0);
}

TEST(Trail, NoWayBackBeforeItMovesOrFarFromWhereItDrove) {
  Trail t;
  EXPECT_FALSE(t.WayBack({0, 0, 0}));
  t.Step({0, 0, 0}, 0);
  EXPECT_FALSE(t.WayBack({0, 0, 0}));
  Drive(t, {0, 0, 0}, 3.0, 0.5);
  EXPECT_FALSE(t.WayBack({3, 4, 0})) << "4 m beside the trail";
}

// Out 5 m and turned about by hand: the way back is the trail, forwards.
TEST(Trail, TheWayBackOfAStraightIsTheStraightDrivenForwards) {
  Trail t;
  t.Step({0, 0, 0}, 0);
  Drive(t, {0, 0, 0}, 5.0, 0.5);
  auto w = t.WayBack({5, 0, kPi});
  ASSERT_TRUE(w);
  EXPECT_FALSE(w->turn_about);
  EXPECT_NEAR(w->length, 5.0, 0.15);
  EXPECT_DOUBLE_EQ(w->reversing, 0);
  EXPECT_NEAR(w->points.back().x, 0, 1e-9);
  EXPECT_NEAR(w->points.back().y, 0, 1e-9);
  for (const RecordedTravel& r : w->travel) EXPECT_EQ(r.dir, 1);
}

// Facing along the way out it must turn about (or reverse 12 m, which
// costs more): it says so and to which heading.
TEST(Trail, FacingAwayTheWayBackStartsWithATurnAbout) {
  Trail t;
  t.Step({0, 0, 0}, 0);
  Drive(t, {0, 0, 0}, 12.0, 0.5);
  auto w = t.WayBack({12, 0, 0});
  ASSERT_TRUE(w);
  EXPECT_TRUE(w->turn_about);
  EXPECT_NEAR(std::abs(WrapAngle(w->heading)), kPi, 0.2);
  EXPECT_DOUBLE_EQ(w->reversing, 0);
}

// East 10 m, round a keyhole turn onto the same line and 5 m back west on
// it: the way back crosses over to the way out at once and leaves out the
// loop (the robot's own points, 0.1 m apart, of two passes).
TEST(Trail, TheWayBackCrossesToAnEarlierPassAndLeavesOutTheLoop) {
  Trail t;
  t.Step({0, 0, 0}, 0);
  Pose2 p = Drive(t, {0, 0, 0}, 10.0, 0.5);
  p = DriveArc(t, p, -1.0, kPi / 3, 0.5);
  p = DriveArc(t, p, 1.0, 5 * kPi / 3, 0.5);
  p = DriveArc(t, p, -1.0, kPi / 3, 0.5);
  ASSERT_NEAR(std::abs(WrapAngle(p.h)), kPi, 0.05);
  ASSERT_NEAR(p.y, 0, 0.05);
  p = Drive(t, p, 5.0, 0.5);
  auto w = t.WayBack(p);
  ASSERT_TRUE(w);
  EXPECT_FALSE(w->turn_about);
  EXPECT_LT(w->length, 6.0) << "not back round the loop (over 15 m)";
  EXPECT_NEAR(w->points.back().x, 0, 1e-9);
}

// Forwards 3 m, then reversing 2 m back along the same line: the robot
// faces as it did. The way back reverses the 1 m to the start (the time
// reversal of the first piece), not forwards to the cusp and back.
TEST(Trail, WhereItDroveForwardsTheWayBackMayReverse) {
  Trail t;
  t.Step({0, 0, 0}, 0);
  Pose2 p = Drive(t, {0, 0, 0}, 3.0, 0.5);
  p = Drive(t, p, 2.0, -0.5);
  ASSERT_NEAR(p.x, 1.0, 0.02);
  auto w = t.WayBack(p);
  ASSERT_TRUE(w);
  EXPECT_FALSE(w->turn_about);
  EXPECT_NEAR(w->reversing, 1.0, 0.2);
  EXPECT_LT(w->length, 1.5);
  for (const RecordedTravel& r : w->travel) EXPECT_EQ(r.dir, -1);
}

// A piece driven reversing into a dead end is driven out forwards, and the
// piece before it, driven forwards, reversing: through the cusp the gear
// changes and the heading is continuous.
TEST(Trail, ThroughACuspTheWayBackChangesGear) {
  Trail t;
  t.Step({0, 0, 0}, 0);
  Pose2 p = Drive(t, {0, 0, 0}, 2.0, 0.5);  // forwards east
  p = DriveArc(t, p, -1.0, kPi / 2, -0.5);  // reversing, the rear swinging north
  p = Drive(t, p, 1.0, -0.5);               // on, reversing north
  auto w = t.WayBack(p);
  ASSERT_TRUE(w);
  EXPECT_FALSE(w->turn_about);
  ASSERT_GE(w->travel.size(), 3u);
  EXPECT_EQ(w->travel.front().dir, 1) << "out of the dead end forwards";
  EXPECT_EQ(w->travel.back().dir, -1) << "the first piece reversing";
  // One change of gear, at the cusp, and no spike: within a piece the
  // heading turns smoothly, and across the cusp it is continuous.
  int changes = 0;
  for (size_t k = 1; k < w->travel.size(); ++k) {
    changes += w->travel[k].dir != w->travel[k - 1].dir;
    EXPECT_LT(std::abs(WrapAngle(w->travel[k].h - w->travel[k - 1].h)), 0.5) << "at point " << k;
  }
  EXPECT_EQ(changes, 1);
  EXPECT_NEAR(w->points.back().x, 0, 1e-9);
  EXPECT_NEAR(w->points.back().y, 0, 1e-9);
}

TEST(Trail, ReframeMovesTheTrailWithTheNewFrame) {
  Trail t;
  t.Step({0, 0, 0}, 0);
  Drive(t, {0, 0, 0}, 1.0, 0.5);
  t.Reframe({1, 0, 0}, {11, 5, kPi / 2});
  EXPECT_NEAR(t.Points().front().x, 11, 1e-9);
  EXPECT_NEAR(t.Points().front().y, 4, 1e-9);
}

}  // namespace
