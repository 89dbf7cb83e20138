// Reference paths and plans: Bezier endpoints and tangents (equations 2–3),
// curvature of known curves, the maximum-curvature check, reverse-and-turn,
// turn's exact arc (also reversing), joining and trimming.
#include <gtest/gtest.h>

#include <cmath>

#include "grammar/diagnostics.h"
#include "runtime/planner.h"
#include "runtime/ref_path.h"

namespace ilmr::motion {
namespace {

TEST(Bezier, EndpointsAndTangentsFollowEquation3) {
  const Pose2 a{1, 2, 0.3}, b{4, 6, 2.0};
  const CubicBezier c = BezierBetween(a, b);
  EXPECT_NEAR(c.At(0).x, 1, 1e-12);
  EXPECT_NEAR(c.At(0).y, 2, 1e-12);
  EXPECT_NEAR(c.At(1).x, 4, 1e-12);
  EXPECT_NEAR(c.At(1).y, 6, 1e-12);
  EXPECT_NEAR(std::atan2(c.D1(0).y, c.D1(0).x), 0.3, 1e-12);
  EXPECT_NEAR(std::atan2(c.D1(1).y, c.D1(1).x), 2.0, 1e-12);
  // x1 = x_start + 0.4 trajdist cos(h_start), trajdist = 5.
  EXPECT_NEAR(c.p[1].x, 1 + 0.4 * 5 * std::cos(0.3), 1e-12);
  EXPECT_NEAR(c.p[2].y, 6 - 0.4 * 5 * std::sin(2.0), 1e-12);
}

TEST(Bezier, SampledPathHasFixedSpacingAndExactEnds) {
  const CubicBezier c = BezierBetween({0, 0, 0}, {3, 2, kPi / 2});
  const RefPath p = SampleCurves(std::span<const CubicBezier>(&c, 1), 1);
  ASSERT_GT(p.points.size(), 10u);
  EXPECT_NEAR(p.points.back().x, 3, 1e-9);
  EXPECT_NEAR(p.points.back().y, 2, 1e-9);
  EXPECT_NEAR(p.points.back().h, kPi / 2, 1e-9);
  for (size_t i = 1; i < p.points.size(); ++i) {
    const double ds = p.points[i].s - p.points[i - 1].s;
    EXPECT_NEAR(ds, kRefSpacing, 0.01);
    EXPECT_NEAR(Distance(p.points[i].x, p.points[i].y, p.points[i - 1].x, p.points[i - 1].y), ds,
                1e-3);
  }
}

// fuzz_image (2026-12-25): from a pose at y = -1.9e289 (since refused by
// the HAL's locate) a 91 m Bezier's length table summed rounding noise to
// 1e277 m, and its point count was converted to int out of range (UBSan).
// However noisy the geometry, the count stays within kMaxPathPoints.
TEST(Bezier, NoisyGeometryFarOutKeepsTheSampleCountBounded) {
  const double y = -1.9490628022799998e+289;
  const CubicBezier c = BezierBetween({0, y, 0}, {91, y + 0.6, 0});
  const RefPath p = SampleCurves(std::span<const CubicBezier>(&c, 1), 1);
  EXPECT_LE(p.points.size(), static_cast<size_t>(kMaxPathPoints) + 1);
  const RefPath arc = ArcPath({0, 0, 0}, 0.0, 1e300, 1);
  EXPECT_EQ(arc.points.size(), static_cast<size_t>(kMaxPathPoints) + 1);
  PlanLimits lim;
  auto plan = PlanGotoRelXY({0, y, 0}, 91, 0.6, std::nullopt, false, 1, lim);
  if (plan) {
    for (const RefPath& seg : plan->segments)
      EXPECT_LE(seg.points.size(), static_cast<size_t>(kMaxPathPoints) + 1);
  }
}

TEST(Curvature, QuarterCircleBezierIsNearOneOverRadius) {
  // The 0.4·trajdist handles approximate a circle of radius 2 (ideal 0.39).
  const CubicBezier c = BezierBetween({0, 0, 0}, {2, 2, kPi / 2});
  for (double t = 0; t <= 1.0; t += 0.1) EXPECT_NEAR(c.CurvatureAt(t), 0.5, 0.05) << t;
  const CubicBezier right = BezierBetween({0, 0, 0}, {2, -2, -kPi / 2});
  EXPECT_NEAR(right.CurvatureAt(0.5), -0.5, 0.05);
  const CubicBezier straight = BezierBetween({0, 0, 0}, {5, 0, 0});
  EXPECT_NEAR(straight.CurvatureAt(0.3), 0, 1e-12);
}

TEST(Curvature, ExactArcLiesOnItsCircle) {
  const RefPath arc = ArcPath({0, 0, 0}, 0.5, kPi, 1);
  for (const RefPoint& p : arc.points) {
    EXPECT_NEAR(Distance(p.x, p.y, 0, 2), 2, 1e-9);
    EXPECT_DOUBLE_EQ(p.curvature, 0.5);
  }
  EXPECT_NEAR(arc.End().h, kPi / 2, 1e-9);
}

TEST(MaxCurvature, TightGotoIsRefusedWithoutR) {
  const PlanLimits lim{0.25, kRefSpacing};  // workpartner
  auto r = PlanGotoXY({0, 0, 0}, 1.0, 1.0, 90.0, false, 1, lim);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("beyond the robot's maximum"), std::string::npos) << r.error();
  auto wide = PlanGotoXY({0, 0, 0}, 6.0, 6.0, 90.0, false, 1, lim);
  ASSERT_TRUE(wide.ok()) << wide.error();
  EXPECT_LE(wide->segments[0].MaxAbsCurvature(), 0.25);
}

TEST(ReverseAndTurn, GivesAnAdmissiblePathEndingAtTheGoal) {
  const PlanLimits lim{1.333, kRefSpacing};
  // A goal close beside the robot: no forward Bezier is admissible.
  auto r = PlanGotoXY({0, 0, 0}, 0.0, 1.0, std::nullopt, true, 1, lim);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->segments.size(), 2u);
  EXPECT_TRUE(r->reverses_first);
  EXPECT_EQ(r->segments[0].direction, -1);
  EXPECT_EQ(r->segments[1].direction, 1);
  for (const RefPath& s : r->segments)
    EXPECT_LE(s.MaxAbsCurvature(), lim.max_curvature * (1 + 1e-9));
  EXPECT_NEAR(Distance(r->segments[0].End(), r->segments[1].Start()), 0, 1e-9);
  EXPECT_NEAR(r->goal.x, 0, 1e-9);
  EXPECT_NEAR(r->goal.y, 1, 1e-9);
  EXPECT_NEAR(r->goal.h, kPi / 2, 1e-9);
  EXPECT_FALSE(PlanGotoXY({0, 0, 0}, 0.0, 1.0, std::nullopt, false, 1, lim).ok());
}

TEST(Turn, ExactArcLeftAndReversing) {
  const PlanLimits lim{1.333, kRefSpacing};
  auto left = PlanTurn({0, 0, 0}, 90, 0.5, 1, lim);
  ASSERT_TRUE(left.ok());
  EXPECT_NEAR(left->goal.x, 2, 1e-9);
  EXPECT_NEAR(left->goal.y, 2, 1e-9);
  EXPECT_NEAR(left->goal.h, kPi / 2, 1e-9);
  // Figure 20: Speed(-0.3) then Turn(d=-90,c=1): backs up, heading −90°.
  auto back = PlanTurn({0, 0, 0}, -90, 1, -1, lim);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->segments[0].direction, -1);
  EXPECT_NEAR(back->goal.h, -kPi / 2, 1e-9);
  EXPECT_NEAR(back->goal.x, -1, 1e-9);
  EXPECT_NEAR(back->goal.y, 1, 1e-9);
  EXPECT_NEAR(back->segments[0].Length(), kPi / 2, 1e-9);
}

TEST(Turn, RefusesHarmfulCurvature) {
  const PlanLimits lim{0.25, kRefSpacing};
  auto r = PlanTurn({0, 0, 0}, 90, 0.6, 1, lim);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("0.6"), std::string::npos) << r.error();
  EXPECT_FALSE(PlanTurn({0, 0, 0}, 90, 0, 1, lim).ok());
  EXPECT_FALSE(PlanTurn({0, 0, 0}, NAN, 0.1, 1, lim).ok());
}

TEST(Goahead, NegativeDistanceOrSpeedDrivesBackwards) {
  const PlanLimits lim;
  EXPECT_EQ(PlanGoahead({}, -1.45, 1, lim)->segments[0].direction, -1);
  EXPECT_EQ(PlanGoahead({}, 1.0, -1, lim)->segments[0].direction, -1);
  const Plan p = *PlanGoahead({0, 0, kPi / 2}, -1.45, 1, lim);
  EXPECT_NEAR(p.goal.y, -1.45, 1e-9);
  EXPECT_NEAR(p.goal.h, kPi / 2, 1e-9);
}

TEST(Limits, HugeOrNonFiniteMovementsAreRefused) {
  const PlanLimits lim;
  EXPECT_TRUE(PlanGoahead({}, kMaxPathLength, 1, lim).ok());
  auto far = PlanGoahead({}, kMaxPathLength + 1, 1, lim);
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.error().find("longer than"), std::string::npos) << far.error();
  EXPECT_FALSE(PlanGoahead({}, 1e300, 1, lim).ok());
  EXPECT_FALSE(PlanGoahead({}, NAN, 1, lim).ok());
  EXPECT_FALSE(PlanGoahead({}, -INFINITY, 1, lim).ok());
  EXPECT_FALSE(PlanTurn({}, 1e9, 0.01, 1, lim).ok());
  EXPECT_FALSE(PlanGotoXY({}, 1e7, 0, std::nullopt, true, 1, lim).ok());
  EXPECT_FALSE(PlanGotoXY({}, INFINITY, 0, std::nullopt, true, 1, lim).ok());
  const std::vector<Point2> long_path{{0, 0}, {800, 0}, {800, 800}};
  EXPECT_FALSE(PlanFollowPath(long_path, false, false, 1, lim).ok());
  const std::vector<Point2> bad{{0, 0}, {NAN, 1}};
  EXPECT_FALSE(PlanFollowPath(bad, false, false, 1, lim).ok());
}

TEST(GotoRelXY, IsRelativeToThePose) {
  auto r = PlanGotoRelXY({1, 1, kPi / 2}, 2, 0, std::nullopt, false, 1, PlanLimits{});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->goal.x, 1, 1e-9);
  EXPECT_NEAR(r->goal.y, 3, 1e-9);
  EXPECT_NEAR(r->goal.h, kPi / 2, 1e-9);
}

TEST(Linking, JoinsTwoAndThreePathsContinuously) {
  const PlanLimits lim;
  Plan p = *PlanGoahead({0, 0, 0}, 1.2, 1, lim);
  auto t = PlanTurn(p.goal, 90, 0.5, 1, lim);
  ASSERT_TRUE(t.ok());
  Plan two = LinkPlans(p, *t);
  auto g = *PlanGoahead(two.goal, 1.0, 1, lim);
  Plan three = LinkPlans(two, g);
  ASSERT_EQ(two.segments.size(), 1u);
  ASSERT_EQ(three.segments.size(), 1u);
  const RefPath& path = three.segments[0];
  EXPECT_NEAR(path.Length(), 1.2 + kPi + 1.0, 1e-6);
  for (size_t i = 1; i < path.points.size(); ++i) {
    const RefPoint &a = path.points[i - 1], &b = path.points[i];
    EXPECT_LE(Distance(a.x, a.y, b.x, b.y), kRefSpacing * 1.01);
    EXPECT_NEAR(b.s - a.s, Distance(a.x, a.y, b.x, b.y), 1e-5);
  }
  EXPECT_NEAR(three.goal.x, 3.2, 1e-9);
  EXPECT_NEAR(three.goal.y, 3, 1e-9);
}

// The link rule's estimate |v|·Δc²/(8·curinc) at its limit and past it:
// Test 5's step of 0.5 1/m links at 0.6 m/s (0.019 rad); turn(left)'s arc at
// 1.2 1/m onto a straight at 0.3 m/s (0.054 rad) does not; 1.2 1/m at the
// speed where the estimate is exactly the limit links, 1 % faster does not.
TEST(Linking, TheHeadingErrorOfACurvatureStepAtTheLimitAndPastIt) {
  EXPECT_NEAR(LinkHeadingError(0.6, 0.5, 1.0), 0.01875, 1e-12);
  EXPECT_NEAR(LinkHeadingError(-0.6, 0.5, 1.0), 0.01875, 1e-12);  // reversing alike
  EXPECT_LE(LinkHeadingError(0.6, 0.5, 1.0), kLinkHeadingError);
  EXPECT_GT(LinkHeadingError(0.3, 1.2, 1.0), kLinkHeadingError);
  const double at_limit = kLinkHeadingError * 8 / (1.2 * 1.2);
  EXPECT_LE(LinkHeadingError(at_limit, 1.2, 1.0), kLinkHeadingError + 1e-12);
  EXPECT_GT(LinkHeadingError(at_limit * 1.01, 1.2, 1.0), kLinkHeadingError);
  // A slower wheel (Workpartner's curinc 0.8) makes the same step worse.
  EXPECT_GT(LinkHeadingError(0.6, 0.5, 0.8), LinkHeadingError(0.6, 0.5, 1.0));
  EXPECT_TRUE(std::isfinite(LinkHeadingError(0.3, 1.0, 0)));
}

// Δc over the next path's first kLinkCurvatureWindow metres against the end
// curvature and the robot's: an arc of −0.6 after an end at +1.2 is a step
// of 1.8; a straight that turns into an arc beyond the window counts as
// straight.
TEST(Linking, TheCurvatureStepIsTakenOverTheNextPathsFirstMetres) {
  const RefPath arc = ArcPath({0, 0, 0}, -0.6, 1.0, 1);
  EXPECT_NEAR(LinkCurvatureStep(arc, 1.2, 1.2), 1.8, 1e-9);
  EXPECT_NEAR(LinkCurvatureStep(arc, 0.0, 1.3), 1.9, 1e-9);  // the robot's own counts
  const RefPath late = JoinPaths(ArcPath({0, 0, 0}, 0, kLinkCurvatureWindow + 0.1, 1),
                                 ArcPath({kLinkCurvatureWindow + 0.1, 0, 0}, 1.0, 1.0, 1));
  EXPECT_NEAR(LinkCurvatureStep(late, 0.0, 0.0), 0.0, 1e-9);
}

TEST(Linking, TailStartsWhereTheRobotIs) {
  const RefPath line = ArcPath({0, 0, 0}, 0, 1.2, 1);
  const RefPath rest = Tail(line, 0.7);
  EXPECT_NEAR(rest.points.front().x, 0.7, 1e-9);
  EXPECT_NEAR(rest.Length(), 0.5, 1e-9);
}

TEST(AdvanceStop, TrimsThePlanEnd) {
  const PlanLimits lim;
  const Plan p = AdvanceStop(*PlanGoahead({0, 0, 0}, 2.0, 1, lim), 0.5);
  EXPECT_NEAR(p.Length(), 1.5, 1e-9);
  EXPECT_NEAR(p.goal.x, 1.5, 1e-9);
  const Plan all = AdvanceStop(*PlanGoahead({0, 0, 0}, 2.0, 1, lim), 5);
  EXPECT_NEAR(all.Length(), 0, 1e-9);
}

TEST(FollowPath, BackwardsAndReverseFlags) {
  const std::vector<Point2> pts{{0, 0}, {1, 0}, {2, 0.5}, {3, 1.5}};
  auto fwd = PlanFollowPath(pts, false, false, 1, PlanLimits{});
  ASSERT_TRUE(fwd.ok());
  EXPECT_NEAR(fwd->goal.x, 3, 1e-9);
  auto back = PlanFollowPath(pts, true, true, 1, PlanLimits{});
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->segments[0].direction, -1);
  EXPECT_NEAR(back->goal.x, 0, 1e-9);
  // Driving backwards from (3, 1.5) to (0, 0): the vehicle faces +x.
  EXPECT_NEAR(back->goal.h, 0, 1e-6);
  EXPECT_FALSE(PlanFollowPath(std::vector<Point2>{{1, 1}, {1, 1}}, false, false, 1, {}).ok());
}

// A recorded path: points every 0.5 m (MoRo's pos_interval) on
// turn(left)'s arc at 1.2 1/m through 90°, then 2 m straight on, with the
// robot's heading at each point.
struct Recorded {
  std::vector<Point2> pts;
  std::vector<RecordedTravel> travel;
  void Add(const Pose2& p, int dir) {
    pts.push_back({p.x, p.y});
    travel.push_back({p.h, dir});
  }
};
Recorded ArcThenStraight() {
  Recorded r;
  const double c = 1.2, arc = (kPi / 2) / c;
  for (double s = 0; s < arc - 1e-9; s += 0.5) r.Add(AdvanceOnArc({0, 0, 0}, c, s), 1);
  const Pose2 end = AdvanceOnArc({0, 0, 0}, c, arc);
  for (double s = 0; s <= 2 + 1e-9; s += 0.5) r.Add(AdvanceOnArc(end, 0, s), 1);
  return r;
}

TEST(FollowPath, ARecordedPathEndsOnTheRecordedHeadingNotTheChord) {
  const Recorded r = ArcThenStraight();
  const PlanLimits lim;
  // Backwards along it, reversing (Figure 20's Followpath(ToDoor,backwards)).
  const Plan as_driven = *PlanFollowPath(r.pts, false, true, -1, lim, r.travel);
  ASSERT_EQ(as_driven.segments.size(), 1u);
  EXPECT_EQ(as_driven.segments[0].direction, -1);
  EXPECT_NEAR(as_driven.goal.x, 0, 1e-9);
  EXPECT_NEAR(as_driven.goal.h, 0, 1e-6);
  // Near its end the reference is the arc the robot drove.
  const RefPath& seg = as_driven.segments[0];
  const RefPoint near_end = PointAt(seg, seg.Length() - 0.25);
  EXPECT_NEAR(std::abs(near_end.curvature), 1.2, 0.25);
  EXPECT_LE(seg.MaxAbsCurvature(), lim.max_curvature);
  // The points alone: the end tangent is the first chord's, 17° off.
  const Plan chords = *PlanFollowPath(r.pts, false, true, -1, lim);
  EXPECT_GT(std::abs(chords.goal.h) * 180 / kPi, 15);
}

TEST(FollowPath, ARecordedReversalIsFollowedAsACusp) {
  // Forwards 1 m, reversing 0.6 m on an arc (a reverse-and-turn), forwards
  // 1.5 m from there.
  Recorded r;
  for (double s : {0.0, 0.5, 1.0}) r.Add({s, 0, 0}, 1);
  const Pose2 cusp1{1, 0, 0};
  for (double s : {0.3, 0.6}) r.Add(AdvanceOnArc(cusp1, 1.0, -s), -1);
  const Pose2 cusp2 = AdvanceOnArc(cusp1, 1.0, -0.6);
  for (double s : {0.5, 1.0, 1.5}) r.Add(AdvanceOnArc(cusp2, 0, s), 1);
  r.travel.front().dir = 1;
  const PlanLimits lim;
  const Plan fwd = *PlanFollowPath(r.pts, false, false, 1, lim, r.travel);
  ASSERT_EQ(fwd.segments.size(), 3u);
  EXPECT_EQ(fwd.segments[0].direction, 1);
  EXPECT_EQ(fwd.segments[1].direction, -1);
  EXPECT_EQ(fwd.segments[2].direction, 1);
  // The reversing piece keeps the vehicle's heading (it backs up, it does
  // not turn round): its start is the first cusp's pose.
  EXPECT_NEAR(fwd.segments[1].points.front().h, 0, 1e-6);
  EXPECT_NEAR(fwd.segments[1].points.back().h, cusp2.h, 1e-6);
  // Backwards with a negative speed: the other way round, every piece
  // driven the opposite way, back to the start on its heading.
  const Plan back = *PlanFollowPath(r.pts, false, true, -1, lim, r.travel);
  ASSERT_EQ(back.segments.size(), 3u);
  EXPECT_EQ(back.segments[0].direction, -1);
  EXPECT_EQ(back.segments[1].direction, 1);
  EXPECT_EQ(back.segments[2].direction, -1);
  EXPECT_NEAR(back.goal.x, 0, 1e-9);
  EXPECT_NEAR(back.goal.y, 0, 1e-9);
  EXPECT_NEAR(back.goal.h, 0, 1e-6);
  for (const RefPath& seg : back.segments) EXPECT_LE(seg.MaxAbsCurvature(), lim.max_curvature);
  // The points alone make one path with a kink where it reversed.
  const Plan kinked = *PlanFollowPath(r.pts, false, true, -1, lim);
  EXPECT_EQ(kinked.segments.size(), 1u);
}

TEST(FollowPath, OnThePathStartItIsDrivenAsItIs) {
  const std::vector<Point2> pts{{0, 0}, {8, 0}, {16, 2}};
  const PlanLimits lim{0.25, kRefSpacing};
  Plan path = *PlanFollowPath(pts, false, false, 1, lim);
  Result<Plan> joined = JoinPath({0.05, 0.02, 0.05}, path, lim);
  ASSERT_TRUE(joined.ok());
  ASSERT_EQ(joined->segments.size(), path.segments.size());
  EXPECT_EQ(joined->segments[0].points.size(), path.segments[0].points.size());
}

TEST(FollowPath, FromBesideThePathItJoinsItAheadWithinTheCurvatureLimit) {
  // Figure 56: after TURN1's reverse turn Workpartner (max curvature 0.25)
  // stands 4 m beside the end of the path, facing north; the path driven
  // backwards runs west. The join turns onto it and the rest is the path.
  const std::vector<Point2> pts{{0, 0}, {8, 0}, {16, 2}};
  const PlanLimits lim{0.25, kRefSpacing};
  Plan back = *PlanFollowPath(pts, false, true, 1, lim);
  const Pose2 start{13.1, -2.9, Deg2Rad(104)};
  Result<Plan> joined = JoinPath(start, back, lim);
  ASSERT_TRUE(joined.ok()) << joined.error();
  const RefPath& first = joined->segments.front();
  EXPECT_NEAR(first.points.front().x, start.x, 1e-6);
  EXPECT_NEAR(first.points.front().y, start.y, 1e-6);
  for (const RefPath& seg : joined->segments) {
    EXPECT_EQ(seg.direction, 1);
    EXPECT_LE(seg.MaxAbsCurvature(), kJoinCurvatureFraction * 0.25 + 1e-6);
  }
  // It ends where the path ends, and its last stretch is the path's own.
  EXPECT_NEAR(joined->goal.x, 0, 1e-9);
  EXPECT_NEAR(joined->goal.y, 0, 1e-9);
  const RefPoint end = joined->segments.back().points.back();
  EXPECT_NEAR(end.x, 0, 1e-6);
  EXPECT_NEAR(end.y, 0, 1e-6);
  // Shorter than driving to the path's first point and all of it.
  EXPECT_LT(joined->Length(), back.Length() + 4);
  // Nowhere to join within the limit: refused with the distance.
  const PlanLimits stiff{0.01, kRefSpacing};
  Result<Plan> none = JoinPath(start, *PlanFollowPath(pts, false, true, 1, stiff), stiff);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().find("from the path"), std::string::npos) << none.error();
}

TEST(Progress, FindsIndexDeviationAndEnd) {
  const RefPath line = ArcPath({0, 0, 0}, 0, 2.0, 1);
  PathProgress p = FindProgress(line, {1.0, 0.1, 0}, 0);
  EXPECT_NEAR(p.s, 1.0, 1e-9);
  EXPECT_NEAR(p.deviation, 0.1, 1e-9);
  EXPECT_NEAR(p.remaining, 1.0, 1e-9);
  EXPECT_FALSE(p.passed_end);
  EXPECT_TRUE(FindProgress(line, {2.1, 0, 0}, p.index).passed_end);
}

// Every refusal of the planner is a registry row: its id travels with it
// (the movement's note shows it, the report's note_ids name it).
TEST(Planner, EveryRefusalHasItsRegistryId) {
  const PlanLimits lim{1.333, kRefSpacing};
  const PlanLimits tight{0.25, kRefSpacing};
  const double nan = std::nan("");
  const std::vector<Point2> one{{1, 1}};
  const std::vector<Point2> bad{{0, 0}, {nan, 1}};
  const std::vector<Point2> far_pts{{0, 0}, {2000, 0}};
  const Plan line = *PlanGoahead({0, 0, 0}, 10.0, 1, lim);
  const std::pair<DiagId, Result<Plan>> cases[] = {
      {DiagId::RunPlanNotFinite, PlanGoahead({0, 0, 0}, nan, 1, lim)},
      {DiagId::RunPlanTooLong, PlanGoahead({0, 0, 0}, 1e6, 1, lim)},
      {DiagId::RunPlanNotFinite, PlanTurn({0, 0, 0}, nan, 1, 1, lim)},
      {DiagId::RunPlanZeroCurvature, PlanTurn({0, 0, 0}, 90, 0, 1, lim)},
      {DiagId::RunPlanCurvatureAboveMax, PlanTurn({0, 0, 0}, 90, 5, 1, lim)},
      {DiagId::RunPlanTooLong, PlanTurn({0, 0, 0}, 1e5, 0.01, 1, lim)},
      {DiagId::RunPlanNotFinite, PlanGotoXY({0, 0, 0}, nan, 1, std::nullopt, false, 1, lim)},
      {DiagId::RunPlanGoalIsStart, PlanGotoXY({0, 0, 0}, 0, 0, std::nullopt, false, 1, lim)},
      {DiagId::RunPlanTooLong, PlanGotoXY({0, 0, 0}, 5000, 0, std::nullopt, false, 1, lim)},
      {DiagId::RunPlanNeedsReverse, PlanGotoXY({0, 0, 0}, 1.0, 1.0, 90.0, false, 1, tight)},
      {DiagId::RunPlanTooFewPoints, PlanFollowPath(one, false, false, 1, lim)},
      {DiagId::RunPlanNotFinite, PlanFollowPath(bad, false, false, 1, lim)},
      {DiagId::RunPlanTooLong, PlanFollowPath(far_pts, false, false, 1, lim)},
      {DiagId::RunPlanNoWayOnto, JoinPath({0, 0.5, -kPi / 2}, line, PlanLimits{0.05, kRefSpacing})},
  };
  for (const auto& [id, r] : cases) {
    ASSERT_FALSE(r.ok()) << Info(id).name;
    EXPECT_EQ(r.err().id, id) << r.error();
    EXPECT_EQ(r.error().find("{}"), std::string::npos) << r.error();
  }
  // Behind the robot, facing away (gotoxy(-3,0,180,r)): the single Bezier
  // lines up and turns about at a point; it is refused, and with `r` the
  // plan reverses and is shorter than the forward loop round (3 m + a half
  // circle + the way back).
  const PlanLimits moro{1.333, kRefSpacing};
  auto behind = PlanGotoXY({0, 0, 0}, -3.0, 0.0, 180.0, false, 1, moro);
  ASSERT_FALSE(behind.ok());
  EXPECT_EQ(behind.err().id, DiagId::RunPlanNeedsReverse);
  auto with_r = PlanGotoXY({0, 0, 0}, -3.0, 0.0, 180.0, true, 1, moro, /*any_manoeuvre=*/true);
  ASSERT_TRUE(with_r.ok()) << with_r.error();
  bool reverses = false;
  for (const RefPath& seg : with_r->segments) reverses = reverses || seg.direction < 0;
  EXPECT_TRUE(reverses);
  EXPECT_LT(with_r->Length(), 6.0);
  EXPECT_LT(Distance(with_r->goal, {-3, 0, kPi}), 0.01);
  // A goal no manoeuvre reaches within kMaxPathLength (a turning radius of
  // 1 km, the goal behind): RunPlanNoReverse.
  auto r = PlanGotoXY({0, 0, 0}, -3.0, 0.0, 180.0, true, 1, PlanLimits{0.001, kRefSpacing}, true);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.err().id, DiagId::RunPlanNoReverse) << r.error();
}

}  // namespace
}  // namespace ilmr::motion
