// turn(left|right) over the scanner (seed 4.5.3, Test 2 / Table 11): along
// the corridor until there is room, then into the opening; refused with a
// note where no turn is possible; at once where there is room.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "runtime/ref_path.h"
#include "tests/commands/rig.h"

namespace ilmr::test {
namespace {

constexpr double kDeg = 3.141592653589793 / 180;

// The largest x and y components of the true pose's offset from the plan
// the turn followed (Table 11's "maximum deviation on x-axis, y-axis").
struct AxisDeviation {
  double x = 0, y = 0;
};

TEST(Test2, TurnLeftInTheLCorridorTakesTheCornerLikeTheSeed) {
  AxisDeviation worst;
  double measured = 0;  // the controller's own figure (measured pose)
  int done = 0;
  constexpr int kTrials = 5;  // the seed's 5 trials with MoRo
  for (uint64_t seed = 1; seed <= kTrials; ++seed) {
    Rig rig("speed(0.3)\nt = turn(left)\nwait(t)\n", "moro", "lcorridor", seed);
    AxisDeviation dev;
    if (rig.vm->TickCount() == 0) rig.vm->Load(rig.program);
    while (!rig.vm->Finished() && rig.sim->Now() < 90) {
      rig.Step();
      if (rig.Motion().Plans().empty()) continue;
      const motion::Plan& plan = rig.Motion().Plans().back();
      const hal::Pose p = rig.Truth();  // world = task frame here (no locate)
      // The foot of the true pose on the plan (segment by segment).
      double best = 1e9;
      motion::RefPoint at;
      for (const motion::RefPath& seg : plan.segments) {
        for (size_t i = 0; i + 1 < seg.points.size(); ++i) {
          const motion::RefPoint &a = seg.points[i], &b = seg.points[i + 1];
          const auto pr = motion::ProjectOnSegment(p.x, p.y, a.x, a.y, b.x, b.y);
          if (pr.distance < best) {
            best = pr.distance;
            at = {a.x + pr.u * (b.x - a.x), a.y + pr.u * (b.y - a.y), a.h, a.curvature, 0};
          }
        }
      }
      // The committed turn plan, while the turn runs.
      if (rig.Motion().Plans().size() > 1 && rig.Var("t").Get(Field::Status) == 0) {
        dev.x = std::max(dev.x, std::abs(p.x - at.x));
        dev.y = std::max(dev.y, std::abs(p.y - at.y));
      }
    }
    ASSERT_TRUE(rig.vm->Finished()) << rig.Notes();
    EXPECT_EQ(rig.Ok("t"), Outcome::Done) << rig.Notes();
    EXPECT_EQ(rig.sim->CollisionCount(), 0u);
    // At the entrance of the corridor north, in its middle (x 7...9),
    // heading north (the turn ends with its arc).
    EXPECT_NEAR(rig.Truth().x, 8.0, 0.35);
    EXPECT_GT(rig.Truth().y, 0.7);
    EXPECT_NEAR(rig.Truth().h, 90 * kDeg, 5 * kDeg);
    done += rig.Ok("t") == Outcome::Done;
    measured = std::max(measured, rig.Motion().MaxDeviation());
    worst.x = std::max(worst.x, dev.x);
    worst.y = std::max(worst.y, dev.y);
  }
  std::printf(
      "Test 2 / Table 11: turn(left), moro at 0.3 m/s in lcorridor, %d trials\n"
      "  maximum deviation on x-axis: %.3f m (seed 0.04 m)\n"
      "  maximum deviation on y-axis: %.3f m (seed 0.01 m)\n"
      "  (of the true pose; of the measured pose, as the controller sees it: %.3f m)\n"
      "  completed: %d/%d (seed: 4 of 5, one deviant)\n",
      kTrials, worst.x, worst.y, measured, done, kTrials);
  EXPECT_EQ(done, kTrials);
  EXPECT_LE(worst.x, 0.15);
  EXPECT_LE(worst.y, 0.15);
  EXPECT_LE(measured, 0.15);
}

TEST(Test2, TurnRightWhereTheCorridorHasNoOpeningIsRefusedBeforeTheEndWall) {
  Rig rig("speed(0.3)\nt = turn(right)\nwait(t)\nwait(3)\n", "moro", "lcorridor");
  ASSERT_TRUE(rig.Run(90)) << rig.Notes();
  EXPECT_EQ(rig.Ok("t"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunTurnNoRoom]"), std::string::npos) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  // It went along the corridor looking, and stopped before the end wall.
  EXPECT_GT(rig.Truth().x, 5.0);
  EXPECT_LT(rig.Truth().x + 0.96, 9.0);
  rig.ExpectControlledStop();
}

// Where there is room to the side, the turn is at once — once the scanner
// has seen that room. Beside a robot that has just started nothing was seen
// (the scanner looks ahead from 0.7 m in front of MoRo's axle): unseen is
// not room (docs/RUNTIME.md, "The space the scanner has seen").
TEST(Test2, TurnLeftInTheOpenTurnsAtOnceWhereTheRoomBesideWasSeen) {
  Rig rig("speed(0.3)\ng = goahead(2)\nwait(g)\nt = turn(left)\nwait(t)\n", "moro", "open");
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("t"), Outcome::Done);
  // A quarter turn of radius 1/(0.9 · 1.333) from where goahead ended,
  // planned at once (no straight first). (From a standstill with straight
  // wheels MoRo tracks it within 0.31 m, the controller's figure,
  // docs/MOTION.md.)
  ASSERT_FALSE(rig.Motion().Plans().empty());
  const motion::RefPath& first = rig.Motion().Plans().back().segments.front();
  EXPECT_NEAR(first.points.front().curvature, 0.9 * 1.333, 0.01);
  const double r = 1 / (0.9 * 1.333);
  const double x0 = first.points.front().x;
  EXPECT_NEAR(x0, 2.0, 0.05);
  EXPECT_NEAR(first.points.back().x, x0 + r, 0.02);
  EXPECT_NEAR(first.points.back().y, r, 0.05);
  EXPECT_LT(rig.Truth().x, x0 + r + 0.35);
  EXPECT_NEAR(rig.Truth().h, 90 * kDeg, 5 * kDeg);
}

TEST(Test2, TurnLeftFromAStandstillGoesOnUntilItHasSeenBesideItself) {
  Rig rig("speed(0.3)\nt = turn(left)\nwait(t)\n", "moro", "open");
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("t"), Outcome::Done);
  ASSERT_FALSE(rig.Motion().Plans().empty());
  // The committed plan: straight on about the scanner's distance ahead of
  // the axle, then the quarter turn (the space it sweeps then all seen).
  const motion::RefPath& seg = rig.Motion().Plans().back().segments.front();
  double straight = 0;
  for (const motion::RefPoint& p : seg.points) {
    if (std::abs(p.curvature) > 0.5) break;
    straight = p.x;
  }
  EXPECT_GT(straight, 0.4);
  EXPECT_LT(straight, 1.0);
  const double r = 1 / (0.9 * 1.333);
  EXPECT_NEAR(seg.points.back().x, straight + r, 0.05);
  EXPECT_NEAR(rig.Truth().h, 90 * kDeg, 5 * kDeg);
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
}

TEST(Test2, AStaleScannerRefusesTheTurn) {
  Rig rig("wait(4)\nt = turn(left)\nwait(t)\n", "moro", "lcorridor");
  rig.sim->InjectFault({hal::SensorId::Scanner, sim::FaultKind::Freeze, 0.5, 1e9});
  ASSERT_TRUE(rig.Run(30)) << rig.Notes();
  EXPECT_EQ(rig.Ok("t"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunSensorStale]"), std::string::npos) << rig.Notes();
  EXPECT_LT(rig.sim->TrueDistance(), 0.05);
}

// Test 7 (5.6.6, Figures 58–59): "the path was learnt and could be driven
// next time with the command followpath(path-1)". Figure 58's task in the
// lab world records the way out as path_1; a new run from the same start
// drives it with followpath and ends where the first run ended.
TEST(Test7, TheWayOutLearntAsPath1IsDrivenAgainWithFollowpath) {
  std::ifstream in(std::string(ILMR_SOURCE_DIR) + "/examples/fig58_abstract_task.ilmr");
  std::stringstream text;
  text << in.rdbuf();
  Rig learn(text.str(), "moro", "lab");
  ASSERT_TRUE(learn.Run(300)) << learn.Notes();
  ASSERT_EQ(learn.sim->CollisionCount(), 0u);
  const std::vector<motion::Point2>* path = learn.env->Paths().FindPath("path_1");
  ASSERT_NE(path, nullptr);
  ASSERT_GT(path->size(), 10u);
  double length = 0;
  for (size_t i = 1; i < path->size(); ++i)
    length += std::hypot((*path)[i].x - (*path)[i - 1].x, (*path)[i].y - (*path)[i - 1].y);
  // The whole way out (the recording ends after goahead(1)).
  EXPECT_NEAR(length, learn.sim->TrueDistance(), 1.0);
  const hal::Pose end = learn.Truth();

  Rig again("obsavoid(on)\nf = followpath(path_1)\nwait(f)\n", "moro", "lab", 2);
  again.env->Paths().SetPath("path_1", *path);
  ASSERT_TRUE(again.Run(300)) << again.Notes();
  EXPECT_EQ(again.Ok("f"), Outcome::Done) << again.Notes();
  EXPECT_EQ(again.sim->CollisionCount(), 0u);
  EXPECT_NEAR(again.Truth().x, end.x, 0.3);
  EXPECT_NEAR(again.Truth().y, end.y, 0.3);
  std::printf(
      "Test 7: path_1 %.1f m (%zu points), driven again to (%.2f, %.2f), the first run "
      "ended at (%.2f, %.2f)\n",
      length, path->size(), again.Truth().x, again.Truth().y, end.x, end.y);
}

}  // namespace
}  // namespace ilmr::test
