// Reeds–Shepp manoeuvres (runtime/reeds_shepp.h): every manoeuvre ends at
// its goal when its pieces are driven, is never shorter than the straight
// line, reaches every pose, and takes a reversal where that is shorter.
#include "runtime/reeds_shepp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ilmr::motion {
namespace {

Pose2 DriveAll(Pose2 p, const Manoeuvre& m) {
  for (const ManoeuvrePiece& piece : m.pieces)
    p = AdvanceOnArc(p, piece.curvature, piece.direction * piece.length);
  return p;
}

TEST(ReedsShepp, EveryManoeuvreEndsAtItsGoalOnArcsOfItsRadius) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-6, 6), h(-kPi, kPi), radius(0.3, 5);
  for (int i = 0; i < 2000; ++i) {
    const Pose2 start{xy(rng), xy(rng), h(rng)}, goal{xy(rng), xy(rng), h(rng)};
    const double r = radius(rng);
    auto m = ShortestManoeuvre(start, goal, r, r);
    ASSERT_TRUE(m.has_value()) << "every pose is reachable (L+S+L+ always is)";
    const Pose2 end = DriveAll(start, *m);
    EXPECT_LT(Distance(end, goal), 0.01);
    EXPECT_LT(std::abs(WrapAngle(end.h - goal.h)), 0.01);
    EXPECT_GE(m->length + 0.01, Distance(start, goal)) << "within the pieces left out";
    for (const ManoeuvrePiece& p : m->pieces) {
      EXPECT_TRUE(p.curvature == 0 || std::abs(std::abs(p.curvature) - 1 / r) < 1e-12);
      EXPECT_GE(p.length, 0.005) << "no piece of a few millimetres";
      EXPECT_TRUE(p.direction == 1 || p.direction == -1);
    }
  }
}

// Straight behind, facing the same way: a reverse straight, one piece.
TEST(ReedsShepp, AGoalStraightBehindIsAReverseStraight) {
  auto m = ShortestManoeuvre({0, 0, 0}, {-2, 0, 0}, 1.0);
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(m->pieces.size(), 1u);
  EXPECT_EQ(m->pieces[0].direction, -1);
  EXPECT_DOUBLE_EQ(m->pieces[0].curvature, 0);
  EXPECT_NEAR(m->length, 2, 1e-9);
  EXPECT_EQ(m->cusps, 0);
}

// Turned about beside the robot, 0.6 m to its left: forwards only it is a
// loop of more than 10 m; with the cusps of L+R-L+ a third of that.
TEST(ReedsShepp, TurningAboutBesideTheRobotIsShorterWithReversals) {
  const Pose2 goal{0, 0.6, kPi};
  auto forwards = ShortestManoeuvre({0, 0, 0}, goal, 1.0, /*cusp_cost=*/100);
  auto any = ShortestManoeuvre({0, 0, 0}, goal, 1.0);
  ASSERT_TRUE(forwards && any);
  EXPECT_EQ(forwards->cusps, 0);
  EXPECT_GE(any->cusps, 1);
  EXPECT_LT(any->length, forwards->length / 3);
}

// A cusp costs: with a high price for stopping, the forward-only way wins.
TEST(ReedsShepp, ACostlyCuspPrefersAManoeuvreWithoutOne) {
  auto cheap = ShortestManoeuvre({0, 0, 0}, {0, 1.5, kPi}, 1.0, 0.0);
  auto dear = ShortestManoeuvre({0, 0, 0}, {0, 1.5, kPi}, 1.0, 100.0);
  ASSERT_TRUE(cheap && dear);
  EXPECT_EQ(dear->cusps, 0);
  EXPECT_LE(cheap->length, dear->length + 1e-9);
}

TEST(ReedsShepp, NonFiniteInputHasNoManoeuvre) {
  EXPECT_FALSE(ShortestManoeuvre({0, 0, 0}, {NAN, 0, 0}, 1.0));
  EXPECT_FALSE(ShortestManoeuvre({0, 0, 0}, {1, 0, 0}, 0.0));
  EXPECT_FALSE(ShortestManoeuvre({0, 0, 0}, {1, 0, 0}, INFINITY));
}

}  // namespace
}  // namespace ilmr::motion
