// Movement command plans (see planner.h).
#include "runtime/planner.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "grammar/diagnostics.h"
#include "runtime/reeds_shepp.h"

namespace ilmr::motion {

double Plan::Length() const {
  double l = 0;
  for (const RefPath& s : segments) l += s.Length();
  return l;
}

void AppendSegment(Plan& plan, RefPath segment) {
  if (segment.points.empty()) return;
  plan.goal = segment.End();
  if (!plan.segments.empty() && plan.segments.back().direction == segment.direction) {
    plan.segments.back() = JoinPaths(plan.segments.back(), segment);
  } else {
    plan.segments.push_back(std::move(segment));
  }
}

namespace {

Error TooLong(std::string_view what, double length) {
  return RunError(DiagId::RunPlanTooLong, what, length, kMaxPathLength);
}

}  // namespace

Result<Plan> PlanGoahead(const Pose2& start, std::optional<double> d, int speed_sign,
                         const PlanLimits& lim) {
  const double dist = d.value_or(kOpenEndedLength);
  if (!std::isfinite(dist)) return RunError(DiagId::RunPlanNotFinite, "goahead", "distance");
  if (std::abs(dist) > kMaxPathLength) return TooLong("goahead", std::abs(dist));
  const int dir = (dist < 0 ? -1 : 1) * (speed_sign < 0 ? -1 : 1);
  Plan plan;
  plan.goal = start;
  AppendSegment(plan, ArcPath(start, 0.0, std::abs(dist), dir, lim.spacing));
  return plan;
}

void ExtendOpenEnded(Plan& plan, double remaining, const PlanLimits& lim) {
  if (plan.segments.empty() || remaining >= kOpenEndedLength) return;
  const RefPath& last = plan.segments.back();
  AppendSegment(plan, ArcPath(last.End(), 0.0, kOpenEndedLength, last.direction, lim.spacing));
}

namespace {

bool Finite(std::initializer_list<double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// The curvature a sampled path asks of the vehicle: its points', or what
// turning between two of them takes where that is more (a cusp).
double RequiredCurvature(const RefPath& p) {
  double c = p.MaxAbsCurvature();
  for (size_t i = 1; i < p.points.size(); ++i) {
    const double ds = p.points[i].s - p.points[i - 1].s;
    if (ds > 1e-9) c = std::max(c, std::abs(WrapAngle(p.points[i].h - p.points[i - 1].h)) / ds);
  }
  return c;
}

// Whether the vehicle can follow a sampled path: its curvature within the
// limit, and no heading change between two points larger than the limit
// allows over their distance. A Bezier whose control points nearly line up
// (a goal behind the robot, facing away) turns about on the spot: a cusp
// between two samples whose own curvatures are small.
bool Admissible(const RefPath& p, const PlanLimits& lim) {
  if (p.MaxAbsCurvature() > lim.max_curvature * (1 + 1e-9)) return false;
  for (size_t i = 1; i < p.points.size(); ++i) {
    const double ds = p.points[i].s - p.points[i - 1].s;
    const double dh = std::abs(WrapAngle(p.points[i].h - p.points[i - 1].h));
    if (dh > lim.max_curvature * ds * kSampleTurnSlack + kSampleTurnAllowance) return false;
  }
  return true;
}

// The travel heading of a vehicle heading for a direction.
double TravelHeading(double h, int dir) {
  return dir < 0 ? WrapAngle(h + kPi) : h;
}

RefPath BezierPath(const Pose2& from, const Pose2& to, int dir, const PlanLimits& lim) {
  const CubicBezier b = BezierBetween({from.x, from.y, TravelHeading(from.h, dir)},
                                      {to.x, to.y, TravelHeading(to.h, dir)});
  return SampleCurves(std::span<const CubicBezier>(&b, 1), dir, lim.spacing);
}

// How far the reverse-and-turn manoeuvre must back up on the arc of vehicle
// curvature c until the Bezier from there is admissible; 0 if never.
int ReverseSteps(const Pose2& start, const Pose2& goal, double c, int dir, const PlanLimits& lim) {
  // At most once round the circle: backing up further comes back to where
  // it has been (the robot would drive reverse circles).
  const int circle = static_cast<int>(std::ceil(2 * kPi / std::abs(c) / kReverseStep));
  for (int i = 1; i <= std::min(kMaxReverseSteps, circle); ++i) {
    const Pose2 from = AdvanceOnArc(start, c, -dir * i * kReverseStep);
    if (Admissible(BezierPath(from, goal, dir, lim), lim)) return i;
  }
  return 0;
}

// 4.5.2.1: back up (against `dir`) turning, a step at a time, until the
// Bezier from there is admissible. Both turning sides are tried, the one
// towards the goal first; the shorter manoeuvre wins.
Result<Plan> ReverseAndTurn(const Pose2& start, const Pose2& goal, int dir, const PlanLimits& lim) {
  const double bearing = std::atan2(goal.y - start.y, goal.x - start.x);
  const double rel = WrapAngle(bearing - TravelHeading(start.h, dir));
  const double c = (rel >= 0 ? 1 : -1) * -dir * kReverseCurvatureFraction * lim.max_curvature;
  int steps = ReverseSteps(start, goal, c, dir, lim);
  double c_used = c;
  const int other = ReverseSteps(start, goal, -c, dir, lim);
  if (other > 0 && (steps == 0 || other < steps)) {
    steps = other;
    c_used = -c;
  }
  if (steps == 0) {
    const double backed = std::min(kMaxReverseSteps * kReverseStep, 2 * kPi / std::abs(c));
    return RunError(DiagId::RunPlanNoReverse, goal.x, goal.y,
                    fmt::format("none after backing up {:.1f} m on an arc either way", backed));
  }
  const double len = steps * kReverseStep;
  Plan plan;
  AppendSegment(plan, ArcPath(start, c_used, len, -dir, lim.spacing));
  AppendSegment(plan, BezierPath(AdvanceOnArc(start, c_used, -dir * len), goal, dir, lim));
  plan.reverses_first = true;
  return plan;
}

// A Reeds–Shepp manoeuvre (reeds_shepp.h) on arcs of the reverse-and-turn
// curvature, as a plan: one segment per run of one direction.
Plan ManoeuvrePlan(const Pose2& start, const Pose2& goal, const Manoeuvre& m, int dir,
                   const PlanLimits& lim) {
  Plan plan;
  Pose2 p = start;
  for (const ManoeuvrePiece& piece : m.pieces) {
    AppendSegment(plan, ArcPath(p, piece.curvature, piece.length, piece.direction, lim.spacing));
    p = AdvanceOnArc(p, piece.curvature, piece.direction * piece.length);
  }
  plan.goal = goal;
  plan.reverses_first = !m.pieces.empty() && m.pieces.front().direction != dir;
  return plan;
}

// `r`: the goal is out of a single Bezier's reach. The seed's reverse-and-
// turn (4.5.2.1: back up on an arc, then one Bezier) when it gets there
// within kManoeuvreSlack of the shortest Reeds–Shepp manoeuvre — its Bezier
// is smoother to follow — else that manoeuvre, which reaches any pose.
Result<Plan> ReachByManoeuvre(const Pose2& start, const Pose2& goal, int dir,
                              const PlanLimits& lim) {
  const double radius = 1 / (kManoeuvreCurvatureFraction * lim.max_curvature);
  auto shortest = ShortestManoeuvre(start, goal, radius, kCuspCost * radius);
  Result<Plan> seed = ReverseAndTurn(start, goal, dir, lim);
  if (!shortest || shortest->length > kMaxPathLength) {
    if (seed) return seed;
    return RunError(DiagId::RunPlanNoReverse, goal.x, goal.y,
                    fmt::format("no manoeuvre shorter than {:.0f} m", kMaxPathLength));
  }
  if (seed &&
      seed->Length() <= kManoeuvreSlack * (shortest->length + kCuspCost * radius * shortest->cusps))
    return seed;
  return ManoeuvrePlan(start, goal, *shortest, dir, lim);
}

}  // namespace

Result<Plan> PlanTurn(const Pose2& start, double angle_deg, double curvature, int speed_sign,
                      const PlanLimits& lim) {
  if (!Finite({angle_deg, curvature}))
    return RunError(DiagId::RunPlanNotFinite, "turn", "angle or curvature");
  if (std::abs(curvature) < 1e-9) return RunError(DiagId::RunPlanZeroCurvature);
  if (std::abs(curvature) > lim.max_curvature * (1 + 1e-9)) {
    return RunError(DiagId::RunPlanCurvatureAboveMax, std::abs(curvature), lim.max_curvature);
  }
  const int dir = speed_sign < 0 ? -1 : 1;
  const double a = Deg2Rad(angle_deg);
  const double length = std::abs(a) / std::abs(curvature);
  if (length > kMaxPathLength) return TooLong("the turn's arc", length);
  const double c = (a < 0 ? -1 : 1) * dir * std::abs(curvature);
  Plan plan;
  plan.goal = start;
  AppendSegment(plan, ArcPath(start, c, length, dir, lim.spacing));
  return plan;
}

Result<Plan> PlanGotoXY(const Pose2& start, double x, double y, std::optional<double> h_deg,
                        bool allow_reverse, int speed_sign, const PlanLimits& lim,
                        bool any_manoeuvre) {
  if (!Finite({x, y, h_deg.value_or(0)}))
    return RunError(DiagId::RunPlanNotFinite, "gotoxy", "coordinate");
  const int dir = speed_sign < 0 ? -1 : 1;
  if (Distance(start.x, start.y, x, y) < 1e-3) {
    return RunError(DiagId::RunPlanGoalIsStart, x, y);
  }
  const double trajdist = Distance(start.x, start.y, x, y);
  if (trajdist > kMaxPathLength) return TooLong("the way to the goal", trajdist);
  const double bearing = std::atan2(y - start.y, x - start.x);
  const Pose2 goal{x, y, h_deg ? WrapAngle(Deg2Rad(*h_deg)) : TravelHeading(bearing, dir)};
  RefPath path = BezierPath(start, goal, dir, lim);
  if (Admissible(path, lim)) {
    Plan plan;
    AppendSegment(plan, std::move(path));
    return plan;
  }
  if (allow_reverse && any_manoeuvre) return ReachByManoeuvre(start, goal, dir, lim);
  if (allow_reverse) return ReverseAndTurn(start, goal, dir, lim);
  return RunError(DiagId::RunPlanNeedsReverse, x, y, RequiredCurvature(path), lim.max_curvature);
}

Result<Plan> PlanGotoRelXY(const Pose2& start, double dx, double dy, std::optional<double> dh_deg,
                           bool allow_reverse, int speed_sign, const PlanLimits& lim,
                           bool any_manoeuvre) {
  const Pose2 g = FromFrame(start, {dx, dy, 0});
  std::optional<double> h;
  if (dh_deg) h = Rad2Deg(WrapAngle(start.h + Deg2Rad(*dh_deg)));
  return PlanGotoXY(start, g.x, g.y, h, allow_reverse, speed_sign, lim, any_manoeuvre);
}

namespace {

// A recorded path as driven (PlanFollowPath with `travel`): one segment per
// run of one recorded direction, in the order they are followed.
Result<Plan> FollowRecorded(std::span<const Point2> pts, std::span<const RecordedTravel> travel,
                            bool backwards, int base_dir, const PlanLimits& lim) {
  struct Run {
    size_t first = 0, last = 0;  // indices into pts
    int dir = 1;                 // as recorded
  };
  std::vector<Run> runs;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const int d = travel[i + 1].dir < 0 ? -1 : 1;
    if (runs.empty() || runs.back().dir != d) runs.push_back({i, i, d});
    runs.back().last = i + 1;
  }
  if (backwards) std::reverse(runs.begin(), runs.end());
  Plan plan;
  for (const Run& r : runs) {
    std::vector<Point2> p(pts.begin() + r.first, pts.begin() + r.last + 1);
    std::vector<double> t(p.size());
    const size_t n = p.size();
    for (size_t j = 0; j < n; ++j) {
      const Point2& a = p[j == 0 ? 0 : j - 1];
      const Point2& b = p[j + 1 == n ? j : j + 1];
      const double chord = std::atan2(b.y - a.y, b.x - a.x);
      const double recorded = WrapAngle(travel[r.first + j].h + (r.dir < 0 ? kPi : 0.0));
      t[j] = std::abs(WrapAngle(recorded - chord)) <= kTravelChordTolerance ? recorded : chord;
    }
    if (backwards) {
      std::reverse(p.begin(), p.end());
      std::reverse(t.begin(), t.end());
      for (double& h : t) h = WrapAngle(h + kPi);
    }
    AppendSegment(plan, PolylinePath(p, t, base_dir * r.dir, lim.spacing));
  }
  if (plan.segments.empty() || plan.segments.front().points.size() < 2)
    return RunError(DiagId::RunPlanTooFewPoints);
  return plan;
}

}  // namespace

Result<Plan> PlanFollowPath(std::span<const Point2> points, bool reverse, bool backwards,
                            int speed_sign, const PlanLimits& lim,
                            std::span<const RecordedTravel> travel) {
  std::vector<Point2> pts(points.begin(), points.end());
  for (const Point2& p : pts) {
    if (!Finite({p.x, p.y})) return RunError(DiagId::RunPlanNotFinite, "followpath", "point");
  }
  double length = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    length += Distance(pts[i - 1].x, pts[i - 1].y, pts[i].x, pts[i].y);
  }
  if (length > kMaxPathLength) return TooLong("the path", length);
  const int dir = (reverse ? -1 : 1) * (speed_sign < 0 ? -1 : 1);
  if (!travel.empty() && travel.size() == pts.size()) {
    for (const RecordedTravel& t : travel) {
      if (!std::isfinite(t.h)) return RunError(DiagId::RunPlanNotFinite, "followpath", "heading");
    }
    return FollowRecorded(pts, travel, backwards, dir, lim);
  }
  if (backwards) std::reverse(pts.begin(), pts.end());
  RefPath path = PolylinePath(pts, dir, lim.spacing);
  if (path.points.size() < 2) return RunError(DiagId::RunPlanTooFewPoints);
  Plan plan;
  AppendSegment(plan, std::move(path));
  return plan;
}

Result<Plan> JoinPath(const Pose2& start, const Plan& path, const PlanLimits& lim) {
  if (path.segments.empty() || path.segments.front().points.size() < 2) return path;
  const RefPath& seg = path.segments.front();
  const RefPoint& p0 = seg.points.front();
  if (Distance(start.x, start.y, p0.x, p0.y) < kJoinTolerance &&
      std::abs(WrapAngle(start.h - p0.h)) < kJoinHeadingTolerance)
    return path;
  // The robot's projection on the first segment: joins are looked for ahead of it.
  double best = std::numeric_limits<double>::max(), from = 0;
  for (size_t i = 0; i + 1 < seg.points.size(); ++i) {
    const RefPoint &a = seg.points[i], &b = seg.points[i + 1];
    const SegmentProjection pr = ProjectOnSegment(start.x, start.y, a.x, a.y, b.x, b.y);
    if (pr.distance < best) {
      best = pr.distance;
      from = a.s + pr.u * (b.s - a.s);
    }
  }
  const int dir = seg.direction;
  const double c = kJoinCurvatureFraction * lim.max_curvature;
  // The first point along the path a Bezier from `p` reaches within the limit.
  auto bezier_on = [&](const Pose2& p) -> std::optional<std::pair<RefPath, double>> {
    const double last = std::min(seg.points.back().s - kJoinStep, from + kMaxJoinAhead);
    for (double s = from + kJoinStep; s < last; s += kJoinStep) {
      const RefPoint q = PointAt(seg, s);
      RefPath b = BezierPath(p, {q.x, q.y, q.h}, dir, lim);
      if (Admissible(b, lim) && b.MaxAbsCurvature() <= c) return std::pair{std::move(b), s};
    }
    return std::nullopt;
  };
  // A Bezier from the start; else an arc at c towards either side first, a
  // step at a time up to half a circle (at most kMaxJoinArc), then the Bezier (forward arcs: the
  // way ahead is what the robot sees).
  const double turn_len = std::min(kPi / c, kMaxJoinArc);
  const int steps = static_cast<int>(std::ceil(turn_len / kJoinArcStep));
  for (int i = 0; i <= steps; ++i) {
    for (const double side : {1.0, -1.0}) {
      const double len = i * kJoinArcStep;
      const Pose2 p = AdvanceOnArc(start, side * c, dir * len);
      auto b = bezier_on(p);
      if (!b) {
        if (i == 0) break;  // no arc: one try is enough
        continue;
      }
      Plan plan;
      if (i > 0) AppendSegment(plan, ArcPath(start, side * c, len, dir, lim.spacing));
      AppendSegment(plan, std::move(b->first));
      AppendSegment(plan, Tail(seg, b->second));
      for (size_t k = 1; k < path.segments.size(); ++k) AppendSegment(plan, path.segments[k]);
      plan.goal = path.goal;
      return plan;
    }
  }
  return RunError(DiagId::RunPlanNoWayOnto, best);
}

Plan LinkPlans(const Plan& rest, const Plan& next) {
  Plan out = rest;
  for (const RefPath& s : next.segments) AppendSegment(out, s);
  out.reverses_first = rest.empty() ? next.reverses_first : rest.reverses_first;
  if (out.segments.empty()) out.goal = next.goal;
  return out;
}

double LinkHeadingError(double speed, double curvature_step, double curinc) {
  return std::abs(speed) * curvature_step * curvature_step / (8 * std::max(curinc, 1e-6));
}

double LinkCurvatureStep(const RefPath& next, double end, double now) {
  double step = 0;
  for (const RefPoint& p : next.points) {
    if (p.s - next.points.front().s > kLinkCurvatureWindow) break;
    step = std::max({step, std::abs(p.curvature - end), std::abs(p.curvature - now)});
  }
  return step;
}

Plan AdvanceStop(const Plan& plan, double d) {
  Plan out = plan;
  while (d > 0 && !out.segments.empty()) {
    RefPath& last = out.segments.back();
    const double l = last.Length();
    if (d < l || out.segments.size() == 1) {
      last = TrimEnd(last, d);
      break;
    }
    d -= l;
    out.segments.pop_back();
  }
  if (!out.segments.empty()) out.goal = out.segments.back().End();
  return out;
}

}  // namespace ilmr::motion
