// The math of obstacle avoidance without a robot (runtime/avoidance.h): the
// check area of equations (11)–(12) laid along the curved path, the map,
// detours, rejoining, and the behaviour's states (fail closed, stall).
#include "runtime/avoidance.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ilmr::motion {
namespace {

PlanLimits Lim() {
  return PlanLimits{1.333, kRefSpacing};
}

Plan Straight(double len) {
  return *PlanGoahead({0, 0, 0}, len, 1, Lim());
}

TEST(CheckArea, EquationsElevenAndTwelve) {
  // MoRo: R_max = 1.333 1/m, 0.6 m wide.
  CheckArea a = CheckAreaFor(1.333, 0.3, 0.6);
  EXPECT_NEAR(a.length, 1 / 1.333 + 2 * 0.3, 1e-9);
  EXPECT_NEAR(a.width, 0.72, 1e-9);
  // The floor of 0.5 m (a robot that turns on the spot, standing).
  EXPECT_NEAR(CheckAreaFor(5, 0, 0.4).length, 0.5, 1e-9);
  // Workpartner: 1/0.25 + 2·0.4.
  EXPECT_NEAR(CheckAreaFor(0.25, -0.4, 1.0).length, 4.8, 1e-9);
}

TEST(CheckArea, FollowsTheCurvedPathNotARectangle) {
  // A quarter turn left of radius 1: a point on the arc ahead-left is in the
  // area, a point straight ahead (inside a fixed rectangle) is not.
  Plan turn = *PlanTurn({0, 0, 0}, 90, 1.0, 1, Lim());
  const CheckArea area = CheckAreaFor(1.0, 0.3, 0.6);  // 1.6 m + front
  BodyExtent body{0.5, 0.5};
  const Point2 on_arc{std::sin(1.0), 1 - std::cos(1.0)};  // 1 m along the arc
  const Point2 straight_ahead{1.5, 0.0};
  std::vector<Point2> a{on_arc}, b{straight_ahead};
  ASSERT_TRUE(CheckPath(turn, area, body, a).has_value());
  EXPECT_NEAR(CheckPath(turn, area, body, a)->s, 1.0, 0.12);
  EXPECT_FALSE(CheckPath(turn, area, body, b).has_value());
  // On a straight the same point straight ahead is an obstacle.
  EXPECT_TRUE(CheckPath(Straight(5), area, body, b).has_value());
}

TEST(CheckArea, LengthAndWidthBoundTheBand) {
  const CheckArea area = CheckAreaFor(1.333, 0.3, 0.6);  // 1.35 m, 0.72 m
  BodyExtent body{0.96, 0.24};
  const Plan p = Straight(10);
  auto hit = [&](double x, double y) {
    std::vector<Point2> m{{x, y}};
    return CheckPath(p, area, body, m).has_value();
  };
  EXPECT_TRUE(hit(0.96 + 1.3, 0));
  EXPECT_FALSE(hit(0.96 + 1.4, 0));  // beyond the length
  EXPECT_TRUE(hit(1.5, 0.35));
  EXPECT_FALSE(hit(1.5, 0.37));  // beyond half the width
  EXPECT_FALSE(hit(1.5, -0.37));
}

TEST(Map, KeepsPointsBesideAndBehindAndDropsFarOnes) {
  ObstacleMap map;
  std::vector<Point2> first{{2, 0.5}, {2, -3.5}};
  map.Update(first, {0, 0, 0}, 8, {0, 0, 0});
  ASSERT_EQ(map.Points().size(), 2u);
  // Driven on 2.5 m: the first point is behind the scanner now (kept), the
  // second is more than 3 m away (dropped).
  map.Update({}, {2.5, 0, 0}, 8, {2.5, 0, 0});
  ASSERT_EQ(map.Points().size(), 1u);
  EXPECT_DOUBLE_EQ(map.Points()[0].x, 2);
  // A point in the new scan's view that the new scan does not see is gone.
  map.Update({}, {1.0, 0, 0}, 8, {1.0, 0, 0});
  EXPECT_TRUE(map.Points().empty());
}

// The scan's beams from −90° to +90°, all reaching `far`, except those
// given.
std::vector<double> Beams(double far, std::initializer_list<std::pair<int, double>> echoes = {}) {
  std::vector<double> r(361, far);
  for (auto [i, range] : echoes) r[static_cast<size_t>(i)] = range;
  return r;
}

TEST(Map, ForgetsAnEchoTheNewScanSeesThroughAndKeepsOneItCannotSee) {
  // A walking person's echo 1 m to the left (beam 360, +90°) and one 2 m
  // ahead (beam 180): the person walks on, the beams now reach the wall
  // behind. Before, the edge beam's echo lay on the scanner's line and was
  // kept for ever; the robot stood held until stall_timeout (the soak).
  ObstacleMap map;
  std::vector<Point2> person{{0, 1}, {2, 0}};
  map.Update(person, {0, 0, 0}, 8, {0, 0, 0}, Beams(8, {{360, 1}, {180, 2}}));
  ASSERT_EQ(map.Points().size(), 2u);
  map.Update({}, {0, 0, 0}, 8, {0, 0, 0}, Beams(8));
  EXPECT_TRUE(map.Points().empty());
  // A point hidden behind a nearer echo is unknown, not free: it stays.
  map.Update(person, {0, 0, 0}, 8, {0, 0, 0}, Beams(8, {{360, 1}, {180, 2}}));
  map.Update({}, {0, 0, 0}, 8, {0, 0, 0}, Beams(8, {{180, 1.2}}));
  ASSERT_EQ(map.Points().size(), 1u);
  EXPECT_DOUBLE_EQ(map.Points()[0].x, 2);
  // Seen again where it was (within kRaySlack): replaced by the new echo.
  const std::vector<Point2> again{{1.97, 0}};
  map.Update(again, {0, 0, 0}, 8, {0, 0, 0}, Beams(8, {{180, 1.97}}));
  ASSERT_EQ(map.Points().size(), 1u);
  EXPECT_DOUBLE_EQ(map.Points()[0].x, 1.97);
}

TEST(Map, ForgetsWhatLiesUnderTheRobotsOwnFootprint) {
  // A person walked into the robot's side and on: its echoes behind the
  // scanner, inside the body, no beam can clear; nothing stands where the
  // robot is. Beside the body they stay.
  ObstacleMap map;
  std::vector<Point2> pts{{0.5, 0.2}, {-0.1, -0.25}, {0.5, 0.45}};
  map.Update(pts, {0, 0, 0}, 0.1, {0, 0, 0});
  ASSERT_EQ(map.Points().size(), 3u);
  map.ForgetUnder({0, 0, 0}, BodyExtent{0.96, 0.24}, 0.3);
  ASSERT_EQ(map.Points().size(), 1u);
  EXPECT_DOUBLE_EQ(map.Points()[0].y, 0.45);
}

TEST(Detour, GoesRoundABoxOnTheFreeSideAndComesBackPastIt) {
  // A 0.5 m box at 3 m on a straight; MoRo-like body.
  std::vector<Point2> box;
  for (double t = -0.25; t <= 0.25; t += 0.05) {
    box.push_back({2.75, t});
    box.push_back({3.25, t});
    box.push_back({3 + t, 0.25});
    box.push_back({3 + t, -0.25});
  }
  // A wall on the left at y = 0.9 leaves no room there.
  for (double x = 0; x < 8; x += 0.1) box.push_back({x, 0.9});
  const Plan rest = Straight(8);
  DetourConfig cfg;
  cfg.body = {0.6, 0.2};
  cfg.half_width = 0.36;
  cfg.limits = {2.0, kRefSpacing};
  auto hit = FirstHit(rest, 0, 8, cfg.half_width, box);
  ASSERT_TRUE(hit.has_value());
  auto d = PlanDetour({0, 0, 0}, rest, *hit, box, cfg);
  ASSERT_TRUE(d.has_value());
  EXPECT_LT(d->offset, -0.6);  // to the right, clear of the box
  EXPECT_GT(d->offset, -0.8);
  // Its swept footprint, padded by the field's margin, is free up to the
  // hand-back point, which is past the box (issue 27, item 3: the free
  // shift keeps the body and the margin free, no longer the seed's band).
  const BodyClearance bc{cfg.body, cfg.body_half_width - cfg.margin, cfg.margin};
  EXPECT_FALSE(BodyHit(d->plan, 0, d->hand_back, bc, box).has_value());
  EXPECT_GT(d->hand_back, 3.25 + cfg.body.rear);
  // Every point of the plan up to there stays within the curvature limit.
  for (const RefPath& seg : d->plan.segments) EXPECT_LE(seg.MaxAbsCurvature(), 2.0 + 1e-6);
}

TEST(Detour, NoneWhenTheGoalIsBlocked) {
  std::vector<Point2> wall;
  for (double y = -4; y <= 4; y += 0.05) wall.push_back({3, y});
  const Plan rest = Straight(3.5);
  DetourConfig cfg;
  auto hit = FirstHit(rest, 0, 3.5, cfg.half_width, wall);
  ASSERT_TRUE(hit.has_value());
  EXPECT_FALSE(PlanDetour({0, 0, 0}, rest, *hit, wall, cfg).has_value());
}

TEST(Rejoin, FromBesideThePathBackOntoIt) {
  const Plan rest = Straight(10);
  auto p = RejoinPlan({3, -0.7, 0}, rest, 1, Lim());
  ASSERT_TRUE(static_cast<bool>(p)) << p.error();
  const RefPath& last = p->segments.back();
  EXPECT_NEAR(last.points.back().x, 10, 0.05);
  EXPECT_NEAR(last.points.back().y, 0, 0.05);
  EXPECT_NEAR(p->segments.front().points.front().y, -0.7, 0.01);
  for (const RefPath& seg : p->segments) EXPECT_LE(seg.MaxAbsCurvature(), 1.333 + 1e-6);
  // On the path: the rest itself from the robot.
  auto on = RejoinPlan({2, 0, 0}, rest, 1, Lim());
  ASSERT_TRUE(static_cast<bool>(on));
  EXPECT_NEAR(on->Length(), 8, 0.06);
}

TEST(Rejoin, GentleEnoughForTheControllerToFollow) {
  // 0.25 m beside the path heading 20° away from it: the rejoin stays within
  // half the maximum curvature (at the maximum MoRo overshot by 0.23 m).
  auto p = RejoinPlan({3, 0.25, 0.35}, Straight(10), 1, Lim());
  ASSERT_TRUE(static_cast<bool>(p)) << p.error();
  EXPECT_LE(p->segments.front().MaxAbsCurvature(), kRejoinCurvatureFraction * 1.333 + 1e-6);
}

AvoidanceBehaviour Behaviour(bool around, double stall = 30) {
  AvoidanceBehaviour b;
  AvoidanceBehaviour::Config c;
  c.follower = FollowerConfigFrom(RobotModel{});
  c.drive_around = around;
  c.stall_timeout = stall;
  b.Configure(c);
  return b;
}

TEST(Behaviour, AnUnusableScanIsAStopNeverAPass) {
  for (ScanState bad : {ScanState::Missing, ScanState::Stale, ScanState::Invalid}) {
    AvoidanceBehaviour b = Behaviour(true);
    const Plan rest = Straight(10);
    auto d = b.Step(0, {{0, 0, 0}, 0.3, 0}, rest, true, bad, false, 0.3, "why");
    EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop);
    EXPECT_EQ(d.note.message, "why");
    // ...every period, and past the stall timeout it fails.
    AvoidanceBehaviour::Decision last;
    for (double t = 0.1; t < 31; t += 0.1) {
      last = b.Step(t, {{0, 0, 0}, 0, 0}, rest, false, bad, false, 0.3, "why");
      if (last.out != AvoidanceBehaviour::Output::Stop) break;
    }
    EXPECT_EQ(last.out, AvoidanceBehaviour::Output::Fail);
    EXPECT_NEAR(b.HeldFor(), 30, 0.15);
  }
}

TEST(Behaviour, StopModeHoldsThenHandsBackAfterTheSecurityWait) {
  AvoidanceBehaviour b = Behaviour(false);
  const Plan rest = Straight(10);
  std::vector<Point2> box{{1.5, 0}};
  b.Map().Update(box, {0.96, 0, 0}, 8, {0, 0, 0});
  auto d = b.Step(0, {{0, 0, 0}, 0, 0}, rest, true, ScanState::Ok, true, 0.3, "");
  EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop);
  EXPECT_NE(d.note.message.find("obstacle"), std::string::npos);
  EXPECT_EQ(d.note.id, DiagId::RunObstacleAhead);
  // The box is taken away: free, then the security wait, then hand back.
  b.Map().Update({}, {0.96, 0, 0}, 8, {0, 0, 0});
  d = b.Step(0.3, {{0, 0, 0}, 0, 0}, rest, false, ScanState::Ok, true, 0.3, "");
  EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop);
  EXPECT_EQ(b.GetState(), AvoidanceBehaviour::State::Waiting);
  EXPECT_EQ(d.note.id, DiagId::RunWayFree);
  d = b.Step(0.8, {{0, 0, 0}, 0, 0}, rest, false, ScanState::Ok, false, 0.3, "");
  EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop);
  d = b.Step(1.31, {{0, 0, 0}, 0, 0}, rest, false, ScanState::Ok, false, 0.3, "");
  EXPECT_EQ(d.out, AvoidanceBehaviour::Output::HandBack);
}

TEST(Behaviour, AWayBlockedAgainDuringTheSecurityWaitKeepsHolding) {
  AvoidanceBehaviour b = Behaviour(false);
  const Plan rest = Straight(10);
  std::vector<Point2> box{{1.5, 0}};
  b.Map().Update(box, {0.96, 0, 0}, 8, {0, 0, 0});
  b.Step(0, {{0, 0, 0}, 0, 0}, rest, true, ScanState::Ok, true, 0.3, "");
  b.Map().Update({}, {0.96, 0, 0}, 8, {0, 0, 0});
  b.Step(0.3, {{0, 0, 0}, 0, 0}, rest, false, ScanState::Ok, true, 0.3, "");
  ASSERT_EQ(b.GetState(), AvoidanceBehaviour::State::Waiting);
  b.Map().Update(box, {0.96, 0, 0}, 8, {0, 0, 0});
  auto d = b.Step(0.6, {{0, 0, 0}, 0, 0}, rest, false, ScanState::Ok, true, 0.3, "");
  EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop);
  EXPECT_EQ(b.GetState(), AvoidanceBehaviour::State::Holding);
  EXPECT_EQ(d.note.id, DiagId::RunWayBlockedAgain) << d.note.message;
}

TEST(Rejoin, NothingLeftOfThePathIsRefusedWithItsId) {
  auto p = RejoinPlan({0, 0, 0}, Plan{}, 1, Lim());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.err().id, DiagId::RunRejoinNothingLeft);
}

TEST(Guard, StopsARobotOffItsPathBeforeItsBodyReachesAPoint) {
  // The path runs straight along y = 0 and is free; the robot, 0.2 m left
  // of it and heading 30° further left, drives at a box corner that lies
  // outside the path's band but in its own way (soak seed 49).
  AvoidanceBehaviour b = Behaviour(true);
  const Plan rest = Straight(10);
  const Pose2 robot{2, 0.2, 0.52};
  const BodyExtent body;  // MoRo: 0.96 ahead, 0.24 behind
  const Point2 ahead{robot.x + 1.0 * std::cos(robot.h), robot.y + 1.0 * std::sin(robot.h)};
  std::vector<Point2> corner{ahead};
  b.Map().Update(corner, {0, 0, 0}, 0.5, robot);  // beyond this scan's range: kept
  ASSERT_EQ(b.Map().Points().size(), 1u);
  const Plan from_here = *PlanGoahead({2, 0, 0}, 8, 1, Lim());
  EXPECT_FALSE(CheckPath(from_here, CheckAreaFor(1.333, 0.3, 0.6), body, b.Map().Points()));
  auto d = b.Step(0, {robot, 0.3, 0}, rest, true, ScanState::Ok, false, 0.3, "");
  EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop);
  EXPECT_NE(d.note.message.find("off its path"), std::string::npos) << d.note.message;
  EXPECT_EQ(d.note.id, DiagId::RunObstacleOffPath);
  // Standing there, it does not drive on while the point is in its way.
  for (double t = 0.1; t < 3; t += 0.1) {
    d = b.Step(t, {robot, 0, 0}, rest, false, ScanState::Ok, true, 0.3, "");
    EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop) << t;
  }
  // Far from the point the guard is silent.
  EXPECT_FALSE(GuardHit({{0, 0.2, 0.52}, 0.3, 0}, body, 0.6, 0.5, 0.1, b.Map().Points()));
  EXPECT_TRUE(GuardHit({robot, 0.3, 0}, body, 0.6, 0.5, 0.1, b.Map().Points()));
}

// The swept footprint and the protective field's margin (issue 27, item 3).
TEST(BodyHit, TheFieldMarginCountsOnEverySideOfTheSweptBody) {
  const Plan rest = Straight(4);
  const BodyClearance bc{{0.96, 0.24}, 0.3, 0.02};
  // Beside the body's way: 0.31 m off the line is inside the margin, 0.33 m
  // is not (the seed's band, 0.36 m, would hold both).
  EXPECT_TRUE(BodyHit(rest, 0, 2, bc, std::vector<Point2>{{2.5, 0.31}}).has_value());
  EXPECT_FALSE(BodyHit(rest, 0, 2, bc, std::vector<Point2>{{2.5, 0.33}}).has_value());
  // Ahead of the front where the sweep ends: the front (0.96 + 2 m) plus
  // the margin.
  EXPECT_TRUE(BodyHit(rest, 0, 2, bc, std::vector<Point2>{{2.975, 0}}).has_value());
  EXPECT_FALSE(BodyHit(rest, 0, 2, bc, std::vector<Point2>{{3.0, 0}}).has_value());
  // Without the margin the first of them passes.
  const BodyClearance bare{{0.96, 0.24}, 0.3, 0};
  EXPECT_FALSE(BodyHit(rest, 0, 2, bare, std::vector<Point2>{{2.5, 0.31}}).has_value());
}

TEST(BodyHit, APointInTheMarginBesideTheStandingRobotHoldsItOnlyWhenTheBodyWouldTouchIt) {
  const BodyClearance bc{{0.96, 0.24}, 0.3, 0.02};
  // A jamb 0.015 m beside the robot's flank: the margin cannot be had there;
  // driving straight on, the body never touches it.
  const std::vector<Point2> jamb{{0.5, 0.315}};
  EXPECT_FALSE(BodyHit(Straight(4), 0, 2, bc, jamb).has_value());
  // Turning towards it the body would.
  Plan left;
  AppendSegment(left, ArcPath({0, 0, 0}, 1.0, 2, 1, kRefSpacing));
  EXPECT_TRUE(BodyHit(left, 0, 2, bc, jamb).has_value());
}

// A wall across the way at x = 2 with a gap of `gap` m centred on the path.
std::vector<Point2> WallWithGap(double gap) {
  std::vector<Point2> w;
  for (double y = gap / 2; y <= 4; y += 0.02) {
    w.push_back({2, y});
    w.push_back({2, -y});
  }
  return w;
}

TEST(Behaviour, AGapNarrowerThanTheBodyAndTheMarginIsRefusedWithTheNote) {
  // MoRo is 0.6 m wide; with the field's 0.02 m either side it needs 0.64.
  AvoidanceBehaviour b = Behaviour(true);
  const Plan rest = Straight(6);
  b.Map().Update(WallWithGap(0.62), {0.96, 0, 0}, 8, {0, 0, 0});
  auto d = b.Step(0, {{0, 0, 0}, 0.3, 0}, rest, true, ScanState::Ok, true, 0.3, "");
  EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop);
  EXPECT_EQ(d.note.id, DiagId::RunGapTooNarrow) << d.note.message;
  EXPECT_NE(d.note.message.find("0.62 m"), std::string::npos) << d.note.message;
  EXPECT_EQ(b.GetState(), AvoidanceBehaviour::State::Holding);
  // It stays held: the gap does not widen.
  for (double t = 0.3; t < 3; t += 0.3) {
    d = b.Step(t, {{0, 0, 0}, 0, 0}, rest, false, ScanState::Ok, true, 0.3, "");
    EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Stop) << t;
  }
  // A box on the path is no gap: the plain note.
  AvoidanceBehaviour box = Behaviour(true);
  std::vector<Point2> wall;
  for (double y = -4; y <= 4; y += 0.02) wall.push_back({2, y});
  box.Map().Update(wall, {0.96, 0, 0}, 8, {0, 0, 0});
  d = box.Step(0, {{0, 0, 0}, 0.3, 0}, rest, true, ScanState::Ok, true, 0.3, "");
  EXPECT_EQ(d.note.id, DiagId::RunObstacleAhead) << d.note.message;
}

TEST(Behaviour, AGapWiderThanTheBodyAndTheMarginIsPassedInsideTheSeedsBand) {
  // 0.70 m: the seed's band (1.2 × 0.6 = 0.72 m) holds the jambs, the body
  // with its margin (0.64 m) passes between them; before, the movement was
  // held "(no way around it)" until stall_timeout.
  for (const bool around : {true, false}) {
    AvoidanceBehaviour b = Behaviour(around);
    const Plan rest = Straight(6);
    const std::vector<Point2> wall = WallWithGap(0.70);
    ASSERT_TRUE(CheckPath(rest, CheckAreaFor(1.333, 0.3, 0.6), BodyExtent{}, wall).has_value());
    b.Map().Update(wall, {0.96, 0, 0}, 8, {0, 0, 0});
    for (double t = 0; t < 2; t += 0.3) {
      auto d = b.Step(t, {{0, 0, 0}, 0.3, 0}, rest, t == 0, ScanState::Ok, true, 0.3, "");
      EXPECT_EQ(d.out, AvoidanceBehaviour::Output::Pass) << around << " " << d.note.message;
    }
  }
}

TEST(Detour, TheFreeShiftKeepsTheBodyAndTheMarginOffTheJamb) {
  // A 0.70 m gap whose centre lies 0.20 m right of the path: the padded body
  // (0.32 m either side) touches the left jamb; shifts of 0.05–0.15 m do not
  // fit, 0.20 m does; no shift keeps the seed's 0.72 m band free.
  std::vector<Point2> wall;
  for (double y = 0.15; y <= 4; y += 0.02) wall.push_back({2, y});
  for (double y = -0.55; y >= -4; y -= 0.02) wall.push_back({2, y});
  const Plan rest = Straight(8);
  DetourConfig cfg;
  cfg.limits = {1.333 * 0.8, kRefSpacing};
  auto hit = CheckPath(rest, CheckAreaFor(1.333, 0.3, 0.6), cfg.body, wall);
  ASSERT_TRUE(hit.has_value());
  auto d = PlanDetour({0, 0, 0}, rest, *hit, wall, cfg);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(d->offset, -0.20, 1e-9);
  EXPECT_FALSE(d->band_free);
  const BodyClearance bc{cfg.body, 0.3, cfg.margin};
  EXPECT_FALSE(BodyHit(d->plan, 0, d->hand_back, bc, wall).has_value());
  // Where a shift a step or two further keeps the band free too (a 0.80 m
  // gap), that one: the seed's room where there is room.
  std::vector<Point2> wide;
  for (double y = 0.25; y <= 4; y += 0.02) wide.push_back({2, y});
  for (double y = -0.55; y >= -4; y -= 0.02) wide.push_back({2, y});
  auto h2 = CheckPath(rest, CheckAreaFor(1.333, 0.3, 0.6), cfg.body, wide);
  ASSERT_TRUE(h2.has_value());
  auto d2 = PlanDetour({0, 0, 0}, rest, *h2, wide, cfg);
  ASSERT_TRUE(d2.has_value());
  EXPECT_NEAR(d2->offset, -0.15, 1e-9);
  EXPECT_TRUE(d2->band_free);
}

}  // namespace
}  // namespace ilmr::motion
