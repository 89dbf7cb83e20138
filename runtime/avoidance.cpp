// Obstacle avoidance: the map, the check area along the path, detours,
// rejoining and the behaviour's state machine (see avoidance.h).
#include "runtime/avoidance.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/seen_map.h"

namespace ilmr::motion {
namespace {

// A plan's reference points in driving order, arc length counted over all
// segments.
struct Sample {
  double x, y, s;
  double h = 0;  // vehicle heading
};
std::vector<Sample> Flatten(const Plan& plan) {
  std::vector<Sample> out;
  double base = 0;
  for (const RefPath& seg : plan.segments) {
    if (seg.points.empty()) continue;
    const double s0 = seg.points.front().s;
    for (const RefPoint& p : seg.points) {
      const double s = base + p.s - s0;
      if (!out.empty() && s - out.back().s < 1e-9 &&
          Distance(out.back().x, out.back().y, p.x, p.y) < 1e-9)
        continue;
      out.push_back({p.x, p.y, s, p.h});
    }
    base += seg.Length();
  }
  return out;
}

double PlanLength(const Plan& plan) {
  double l = 0;
  for (const RefPath& seg : plan.segments) l += seg.Length();
  return l;
}

// The arc length already driven of a plan a follower walks.
double Progress(const PathFollower& f) {
  const auto& segs = f.plan().segments;
  double s = 0;
  for (size_t i = 0; i < f.segment() && i < segs.size(); ++i) s += segs[i].Length();
  return s + f.progress().s;
}

// The travel direction of the samples at index i.
double TravelHeading(const std::vector<Sample>& pts, size_t i) {
  const size_t a = i == 0 ? 0 : i - 1;
  const size_t b = std::min(i + 1, pts.size() - 1);
  return std::atan2(pts[b].y - pts[a].y, pts[b].x - pts[a].x);
}

// The index of the first sample at arc length ≥ s (the last one beyond).
size_t IndexAt(const std::vector<Sample>& pts, double s) {
  auto it = std::lower_bound(pts.begin(), pts.end(), s,
                             [](const Sample& p, double v) { return p.s < v; });
  return it == pts.end() ? pts.size() - 1 : static_cast<size_t>(it - pts.begin());
}

// The sample (point, heading) at arc length s, shifted `offset` to the left.
Pose2 OffsetAt(const std::vector<Sample>& pts, double s, double offset) {
  const size_t i = IndexAt(pts, s);
  const double h = TravelHeading(pts, i);
  return {pts[i].x - offset * std::sin(h), pts[i].y + offset * std::cos(h), h};
}

// Where map points lie relative to the plan: arc length of the projection and
// signed lateral distance (left positive), for points within `reach`.
struct Projected {
  double s, lateral;
};
std::vector<Projected> ProjectAll(const std::vector<Sample>& pts, double from, double to,
                                  double reach, std::span<const Point2> map) {
  std::vector<Projected> out;
  if (pts.size() < 2) return out;
  for (const Point2& p : map) {
    double best = reach, bs = 0, side = 0;
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      const Sample &a = pts[i], &b = pts[i + 1];
      if (b.s < from || a.s > to) continue;
      const SegmentProjection pr = ProjectOnSegment(p.x, p.y, a.x, a.y, b.x, b.y);
      if (pr.distance < best) {
        best = pr.distance;
        bs = a.s + pr.u * (b.s - a.s);
        side = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
      }
    }
    if (best < reach) out.push_back({bs, side >= 0 ? best : -best});
  }
  return out;
}

std::optional<PathHit> FirstHitIn(const std::vector<Sample>& pts, double from, double to,
                                  double half_width, std::span<const Point2> map) {
  if (pts.size() < 2 || map.empty()) return std::nullopt;
  // Only map points near the samples in [from, to] can hit.
  double lx = std::numeric_limits<double>::max(), ly = lx, hx = -lx, hy = -lx;
  for (const Sample& q : pts) {
    if (q.s < from - 0.1 || q.s > to + 0.1) continue;
    lx = std::min(lx, q.x);
    ly = std::min(ly, q.y);
    hx = std::max(hx, q.x);
    hy = std::max(hy, q.y);
  }
  std::vector<Point2> near;
  for (const Point2& p : map) {
    if (p.x >= lx - half_width && p.x <= hx + half_width && p.y >= ly - half_width &&
        p.y <= hy + half_width)
      near.push_back(p);
  }
  if (near.empty()) return std::nullopt;
  // Each point's foot on the path (its nearest point); a hit lies within
  // half_width of the path with its foot inside [from, to], not beyond the
  // path's ends.
  std::optional<PathHit> best;
  const size_t last = pts.size() - 2;
  for (const Point2& p : near) {
    double dist = std::numeric_limits<double>::max(), foot = 0;
    bool beyond = false;
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      const Sample &a = pts[i], &b = pts[i + 1];
      if (b.s < from - half_width || a.s > to + half_width) continue;
      const SegmentProjection pr = ProjectOnSegment(p.x, p.y, a.x, a.y, b.x, b.y);
      if (pr.distance < dist) {
        dist = pr.distance;
        foot = a.s + pr.u * (b.s - a.s);
        beyond = (i == 0 && pr.u <= 0) || (i == last && pr.u >= 1);
      }
    }
    if (dist >= half_width || beyond || foot < from - 1e-9 || foot > to + 1e-9) continue;
    if (!best || foot < best->s) best = PathHit{foot, p};
  }
  return best;
}

// The body swept along the plan: the first pose (arc length in [from, to],
// one every kSweepStep) whose footprint — `front` ahead of and `rear` behind
// the reference point, `half_width` either side — holds a map point. In a
// curve this covers what the front and rear sweep outside the path.
constexpr double kSweepStep = 0.1;
std::optional<PathHit> SweepHit(const std::vector<Sample>& pts, double from, double to,
                                const BodyExtent& body, double half_width,
                                std::span<const Point2> map) {
  if (pts.empty() || map.empty()) return std::nullopt;
  const double reach = std::max(body.front, body.rear) + half_width;
  double lx = std::numeric_limits<double>::max(), ly = lx, hx = -lx, hy = -lx;
  for (const Sample& q : pts) {
    if (q.s < from - 1e-9 || q.s > to + 1e-9) continue;
    lx = std::min(lx, q.x);
    ly = std::min(ly, q.y);
    hx = std::max(hx, q.x);
    hy = std::max(hy, q.y);
  }
  std::vector<Point2> near;
  for (const Point2& p : map) {
    if (p.x >= lx - reach && p.x <= hx + reach && p.y >= ly - reach && p.y <= hy + reach)
      near.push_back(p);
  }
  if (near.empty()) return std::nullopt;
  double next = from;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Sample& q = pts[i];
    if (q.s > to + 1e-9) break;
    const bool last = i + 1 == pts.size() || pts[i + 1].s > to + 1e-9;
    if (q.s + 1e-9 < next && !last) continue;
    if (q.s + 1e-9 < from) continue;
    next = q.s + kSweepStep;
    const double c = std::cos(q.h), sn = std::sin(q.h);
    for (const Point2& p : near) {
      const double dx = p.x - q.x, dy = p.y - q.y;
      const double ax = c * dx + sn * dy, ay = -sn * dx + c * dy;
      if (ax <= body.front && ax >= -body.rear && std::abs(ay) < half_width) return PathHit{q.s, p};
    }
  }
  return std::nullopt;
}

// BodyHit on samples: the padded footprint swept along them; a point inside
// the padding at the first pose but outside the body checked against the
// bare body (and the guard's margin) only.
std::optional<PathHit> BodyHitIn(const std::vector<Sample>& pts, double from, double to,
                                 const BodyClearance& bc, std::span<const Point2> map) {
  if (pts.empty() || map.empty()) return std::nullopt;
  const BodyExtent padded{bc.body.front + bc.margin, bc.body.rear + bc.margin};
  const double padded_half = bc.half_width + bc.margin;
  const Sample& q0 = pts.front();
  const double c = std::cos(q0.h), sn = std::sin(q0.h);
  std::vector<Point2> away, beside;
  for (const Point2& p : map) {
    const double dx = p.x - q0.x, dy = p.y - q0.y;
    const double ax = c * dx + sn * dy, ay = -sn * dx + c * dy;
    const bool in_pad = ax <= padded.front && ax >= -padded.rear && std::abs(ay) < padded_half;
    (in_pad ? beside : away).push_back(p);
  }
  auto hit = SweepHit(pts, from, to, padded, padded_half, away);
  if (!beside.empty()) {
    auto bare = SweepHit(pts, from, to, bc.body, bc.half_width + kGuardMargin, beside);
    if (bare && (!hit || bare->s < hit->s)) hit = bare;
  }
  return hit;
}

// The least sideways distance of a map point from the body's centre line
// while the body (front to rear) sweeps along the plan, every kSweepStep; a
// large value when no point comes beside the body.
double SweepClearance(const std::vector<Sample>& pts, const BodyExtent& body,
                      std::span<const Point2> map, double reach, double step = kSweepStep,
                      double* least_at = nullptr) {
  double least = reach;
  double next = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Sample& q = pts[i];
    if (q.s + 1e-9 < next && i + 1 != pts.size()) continue;
    next = q.s + step;
    const double c = std::cos(q.h), sn = std::sin(q.h);
    for (const Point2& p : map) {
      const double dx = p.x - q.x, dy = p.y - q.y;
      if (std::abs(dx) > reach + body.front + body.rear ||
          std::abs(dy) > reach + body.front + body.rear)
        continue;
      const double ax = c * dx + sn * dy, ay = -sn * dx + c * dy;
      if (ax <= body.front && ax >= -body.rear && std::abs(ay) < least) {
        least = std::abs(ay);
        if (least_at != nullptr) *least_at = q.s;
      }
    }
  }
  return least;
}

// The rest of `plan` from the point nearest to the robot on its first
// segment (a movement's rest is from where its follower last looked).
Plan RestFromRobot(const Plan& plan, const Pose2& robot) {
  if (plan.segments.empty()) return plan;
  const RefPath& seg = plan.segments.front();
  double best = std::numeric_limits<double>::max(), bs = 0;
  for (size_t i = 0; i + 1 < seg.points.size(); ++i) {
    const RefPoint &a = seg.points[i], &b = seg.points[i + 1];
    const SegmentProjection pr = ProjectOnSegment(robot.x, robot.y, a.x, a.y, b.x, b.y);
    if (pr.distance < best) {
      best = pr.distance;
      bs = a.s + pr.u * (b.s - a.s);
    }
  }
  Plan out;
  out.goal = plan.goal;
  out.reverses_first = plan.reverses_first;
  AppendSegment(out, Tail(seg, bs));
  for (size_t i = 1; i < plan.segments.size(); ++i) AppendSegment(out, plan.segments[i]);
  out.goal = plan.goal;
  return out;
}

// One way onto the goal: `plan` scored by the room its padded footprint
// keeps; the roomiest so far is kept in `best` when it beats `best_clear`.
void TakeRoomiest(Plan plan, const Pose2& g, std::span<const Point2> map, const BodyExtent& padded,
                  double reach, double* best_clear, std::optional<Detour>* best) {
  plan.goal = g;
  const double clear = SweepClearance(Flatten(plan), padded, map, reach, kOntoSweepStep);
  if (clear <= *best_clear) return;
  *best_clear = clear;
  Detour d;
  d.onto_goal = true;
  d.room = clear;
  d.hand_back = PlanLength(plan);
  d.plan = std::move(plan);
  *best = std::move(d);
}

// The goal lies right behind the obstacle (the jambs of a door the movement
// drives into): a Bezier of equation (2) with other handle lengths from the
// robot straight onto the movement's goal: of those whose swept footprint
// (front and rear padded by the margin too) keeps every map point
// body_half_width + kOntoMargin from its centre line, the one with the most
// room.
std::optional<Detour> BezierOntoGoal(const Pose2& robot, const Plan& rest,
                                     std::span<const Point2> map, const DetourConfig& cfg) {
  const Pose2& g = rest.goal;
  const double trajdist = Distance(robot.x, robot.y, g.x, g.y);
  if (trajdist < 0.3) return std::nullopt;
  const BodyExtent padded{cfg.body.front + cfg.margin, cfg.body.rear + cfg.margin};
  std::optional<Detour> best;
  double best_clear = cfg.body_half_width + cfg.onto_margin;
  for (double k1 = kOntoHandleMax; k1 >= kOntoHandleMin - 1e-9; k1 -= kOntoHandleStep) {
    for (double k0 = kOntoHandleMin; k0 <= kOntoHandleMax + 1e-9; k0 += kOntoHandleStep) {
      const CubicBezier b{
          {{robot.x, robot.y},
           {robot.x + k0 * trajdist * std::cos(robot.h),
            robot.y + k0 * trajdist * std::sin(robot.h)},
           {g.x - k1 * trajdist * std::cos(g.h), g.y - k1 * trajdist * std::sin(g.h)},
           {g.x, g.y}}};
      RefPath path = SampleCurves(std::span<const CubicBezier>(&b, 1), 1, cfg.limits.spacing);
      if (path.points.size() < 2 || path.MaxAbsCurvature() > cfg.limits.max_curvature) continue;
      Plan plan;
      AppendSegment(plan, std::move(path));
      TakeRoomiest(std::move(plan), g, map, padded, 2 * cfg.half_width, &best_clear, &best);
    }
  }
  return best;
}

}  // namespace

CheckArea CheckAreaFor(double max_curvature, double speed, double robot_width) {
  CheckArea a;
  const double radius = max_curvature > 0 ? 1.0 / max_curvature : 0;
  a.length = std::max(radius + kCheckSpeedFactor * std::abs(speed), kCheckMinLength);
  a.width = kCheckWidthFactor * robot_width;
  a.body_width = robot_width;
  return a;
}

void ObstacleMap::Update(std::span<const Point2> echoes, const Pose2& scanner, double range,
                         const Pose2& robot, std::span<const double> ranges) {
  const size_t beams = ranges.size();
  const double step = beams > 1 ? kPi / static_cast<double>(beams - 1) : kPi / 360;
  std::erase_if(points_, [&](const Point2& p) {
    if (Distance(p.x, p.y, robot.x, robot.y) > kMapKeep) return true;
    const Pose2 r = ToFrame(scanner, {p.x, p.y, 0});
    const double dist = std::hypot(r.x, r.y);
    const double bearing = std::atan2(r.y, r.x);
    if (dist >= range || std::abs(bearing) > kPi / 2 + step / 2 + 1e-9) return false;  // unseen
    if (beams == 0) return true;
    // The beam towards the point: did it get there (or beyond)?
    const double k = std::round((bearing + kPi / 2) / step);
    const size_t i = static_cast<size_t>(std::clamp(k, 0.0, static_cast<double>(beams - 1)));
    const double beam = std::isfinite(ranges[i]) ? ranges[i] : 0;
    return beam >= dist - kRaySlack;
  });
  for (const Point2& e : echoes) {
    if (!std::isfinite(e.x) || !std::isfinite(e.y)) continue;
    if (Distance(e.x, e.y, scanner.x, scanner.y) <= kMapRange) points_.push_back(e);
  }
}

void ObstacleMap::ForgetUnder(const Pose2& robot, const BodyExtent& body, double half_width) {
  const double c = std::cos(robot.h), sn = std::sin(robot.h);
  std::erase_if(points_, [&](const Point2& p) {
    const double dx = p.x - robot.x, dy = p.y - robot.y;
    const double ax = c * dx + sn * dy, ay = -sn * dx + c * dy;
    return ax < body.front && ax > -body.rear && std::abs(ay) < half_width;
  });
}

std::optional<PathHit> FirstHit(const Plan& plan, double from, double to, double half_width,
                                std::span<const Point2> map) {
  return FirstHitIn(Flatten(plan), from, to, half_width, map);
}

std::optional<PathHit> CheckPath(const Plan& plan, const CheckArea& area, const BodyExtent& body,
                                 std::span<const Point2> map) {
  // The robot's body swept from where it stands until its front has gone
  // area.length further (at most to the plan's end), and the seed's band
  // ahead of the front.
  const std::vector<Sample> pts = Flatten(plan);
  const double body_half = std::min(area.body_width / 2 + kBodyMargin, area.width / 2);
  auto hit = SweepHit(pts, 0, area.length, body, body_half, map);
  if (hit) hit->s += body.front;  // where along the path the obstacle meets the front
  auto ahead = FirstHitIn(pts, body.front, body.front + area.length, area.width / 2, map);
  if (ahead && (!hit || ahead->s < hit->s)) return ahead;
  return hit;
}

std::optional<PathHit> BodyHit(const Plan& plan, double from, double to, const BodyClearance& bc,
                               std::span<const Point2> map) {
  return BodyHitIn(Flatten(plan), from, to, bc, map);
}

double LaneWidthAt(const Plan& plan, double s, const BodyExtent& body, double robot_width,
                   std::span<const Point2> map) {
  const std::vector<Sample> pts = Flatten(plan);
  const double open = 2 * kMaxDetour;
  if (pts.empty()) return open;
  const Sample& q = pts[IndexAt(pts, s)];
  const double c = std::cos(q.h), sn = std::sin(q.h);
  double left = open, right = -open;
  for (const Point2& p : map) {
    const double dx = p.x - q.x, dy = p.y - q.y;
    const double ax = c * dx + sn * dy, ay = -sn * dx + c * dy;
    if (ax > body.front || ax < -body.rear || std::abs(ay) > kMaxDetour) continue;
    if (ay >= 0) left = std::min(left, ay);
    if (ay < 0) right = std::max(right, ay);
  }
  if (left >= open || right <= -open) return open;  // open on one side
  const double lane = left - right;
  // Points on both sides close to the line are something on the path, not
  // the sides of a gap.
  return lane < robot_width / 2 ? open : lane;
}

std::optional<Detour> PlanOntoGoal(const Pose2& robot, const Plan& rest,
                                   std::span<const Point2> map, const DetourConfig& cfg) {
  if (cfg.speed_sign < 0 || rest.segments.empty() || rest.segments.front().direction < 0)
    return std::nullopt;
  return BezierOntoGoal(robot, rest, map, cfg);
}

std::optional<Detour> PlanDetour(const Pose2& robot, const Plan& rest_in, const PathHit& hit_in,
                                 std::span<const Point2> map, const DetourConfig& cfg) {
  if (cfg.speed_sign < 0) return std::nullopt;  // the scanner looks forwards
  const Plan rest = RestFromRobot(rest_in, robot);
  if (rest.segments.empty() || rest.segments.front().direction < 0) return std::nullopt;
  const std::vector<Sample> pts = Flatten(rest);
  if (pts.size() < 2) return std::nullopt;
  const double length = pts.back().s;
  auto first = FirstHitIn(pts, 0, length, cfg.half_width, map);
  const PathHit hit = first ? *first : hit_in;
  // The obstacle's extent along the path: blocking points closer together
  // than the robot's length (plus a gap) are one obstacle.
  const double body_len = cfg.body.front + cfg.body.rear;
  std::vector<Projected> blocking =
      ProjectAll(pts, hit.s - 0.5, hit.s + kMaxObstacleExtent, cfg.half_width, map);
  std::sort(blocking.begin(), blocking.end(),
            [](const Projected& a, const Projected& b) { return a.s < b.s; });
  double s_end = hit.s, side_sum = 0;
  for (const Projected& b : blocking) {
    if (b.s < hit.s - 0.5) continue;
    if (b.s > s_end + body_len + kObstacleGap) break;
    s_end = std::max(s_end, b.s);
    side_sum += b.lateral;
  }
  const double s_a = hit.s - cfg.body.front - kDetourMargin;
  const double s_b = s_end + cfg.body.rear + kDetourMargin;
  // The goal lies in or right behind the obstacle: no way around it, but
  // perhaps another way onto the goal.
  // Within a robot's length of the goal there is no room to come back onto
  // the path behind the obstacle: another way onto the goal is looked for.
  const bool onto_goal = cfg.onto_goal || length - hit.s < body_len + kDetourMargin;
  if (s_b > length - 0.05) return onto_goal ? BezierOntoGoal(robot, rest, map, cfg) : std::nullopt;
  // Go round on the side away from the obstacle's blocking points first.
  const double first_side = side_sum > 0 ? -1 : 1;
  const int steps = static_cast<int>(std::floor(cfg.max_offset / kDetourStep + 1e-9));
  // One candidate: a Bezier from the robot to the shifted path at arc length
  // `join` (with reversing when `reverse`), then along it past the obstacle.
  auto candidate = [&](double offset, double join, bool reverse) -> std::optional<Detour> {
    const Pose2 pa = OffsetAt(pts, join, offset);
    const Pose2 pb = OffsetAt(pts, s_b, offset);
    Result<Plan> in =
        PlanGotoXY(robot, pa.x, pa.y, Rad2Deg(pa.h), reverse, cfg.speed_sign, cfg.limits);
    if (!in) return std::nullopt;
    std::vector<Point2> along{{pa.x, pa.y}};
    for (double s = join + 0.2; s < s_b; s += 0.2) {
      const Pose2 q = OffsetAt(pts, s, offset);
      along.push_back({q.x, q.y});
    }
    along.push_back({pb.x, pb.y});
    RefPath mid = PolylinePath(along, 1, cfg.limits.spacing);
    if (mid.points.size() < 2 || mid.MaxAbsCurvature() > cfg.limits.max_curvature)
      return std::nullopt;
    Detour d;
    d.plan = std::move(*in);
    d.offset = offset;
    AppendSegment(d.plan, std::move(mid));
    d.hand_back = PlanLength(d.plan);
    // A straight on beyond the hand-back point, so the follower does not
    // slow down for an end it never reaches.
    AppendSegment(d.plan, ArcPath(pb, 0, 2.0, 1, cfg.limits.spacing));
    d.plan.goal = rest.goal;
    const BodyClearance bc{cfg.body, cfg.body_half_width - cfg.margin, cfg.margin};
    const std::vector<Sample> way = Flatten(d.plan);
    if (BodyHitIn(way, 0, d.hand_back, bc, map)) return std::nullopt;
    d.band_free = !SweepHit(way, 0, d.hand_back, cfg.body, cfg.half_width, map);
    return d;
  };
  // Smallest offset first; for each, the gentlest way in that clears the
  // obstacle (joining the shifted path beside it rather than before it when
  // the robot is close). A detour never reverses: the scanner cannot see
  // behind the robot, so space there is unknown, never free. The padded
  // footprint must be free; the seed's band too where a shift within
  // kBandShiftSteps of the smallest such one keeps it free (a box in the
  // open is passed with the seed's room; a door's jambs leave none).
  std::optional<Detour> padded_only;
  int padded_k = 0;
  for (int k = 1; k <= steps; ++k) {
    if (padded_only && k > padded_k + kBandShiftSteps) break;
    for (const double side : {first_side, -first_side}) {
      const double offset = side * k * kDetourStep;
      for (double join = std::max(s_a, 0.3); join < s_b - 0.3; join += 0.25) {
        auto d = candidate(offset, join, false);
        if (!d) continue;
        if (d->band_free) return d;
        if (!padded_only) {
          padded_only = std::move(d);
          padded_k = k;
        }
      }
    }
  }
  if (padded_only) return padded_only;
  // No shift fits (a door the path crosses at a slant): within kOntoLook of
  // the goal, another way onto it.
  if (onto_goal || length <= kOntoLook) return BezierOntoGoal(robot, rest, map, cfg);
  return std::nullopt;
}

Result<Plan> RejoinPlan(const Pose2& robot, const Plan& rest_in, int speed_sign,
                        const PlanLimits& lim) {
  if (rest_in.segments.empty()) return RunError(DiagId::RunRejoinNothingLeft);
  const Plan rest = RestFromRobot(rest_in, robot);
  const RefPath& seg = rest.segments.front();
  auto with_tail = [&](Plan head, double s) {
    AppendSegment(head, Tail(seg, s));
    for (size_t i = 1; i < rest.segments.size(); ++i) AppendSegment(head, rest.segments[i]);
    head.goal = rest.goal;
    return head;
  };
  if (!seg.points.empty() && seg.direction == (speed_sign < 0 ? -1 : 1)) {
    const RefPoint& p0 = seg.points.front();
    const double dev = Distance(robot.x, robot.y, p0.x, p0.y);
    if (dev < 0.05 && std::abs(WrapAngle(robot.h - p0.h)) < 0.1) return rest;
    // The nearest point ahead that a Bezier within the gentler curvature
    // reaches, else the nearest within the limit.
    for (const double fraction : {kRejoinCurvatureFraction, 1.0}) {
      PlanLimits l = lim;
      l.max_curvature *= fraction;
      for (double s = std::max(0.3, 1.5 * dev); s < seg.Length() - 0.05; s += 0.1) {
        const RefPoint q = PointAt(seg, s);
        Result<Plan> head = PlanGotoXY(robot, q.x, q.y, Rad2Deg(q.h), false, speed_sign, l);
        if (head) return with_tail(std::move(*head), s);
      }
    }
  }
  const Pose2& g = rest.goal;
  if (Distance(robot.x, robot.y, g.x, g.y) < 0.05) {
    Plan stay;
    stay.goal = g;
    return stay;
  }
  return PlanGotoXY(robot, g.x, g.y, Rad2Deg(g.h), true, speed_sign, lim);
}

std::optional<double> GuardHit(const VehicleState& s, const BodyExtent& body, double robot_width,
                               double max_accel, double period, std::span<const Point2> map) {
  const double v = std::abs(s.speed);
  if (map.empty() || !std::isfinite(v) || !std::isfinite(s.curvature)) return std::nullopt;
  const double stop = max_accel > 0 ? v * v / (2 * max_accel) : 0;
  const double reach = stop + v * period + kGuardReach;
  const int dir = s.speed < 0 ? -1 : 1;
  Plan way;
  AppendSegment(way, ArcPath(s.pose, s.curvature, reach, dir, kRefSpacing));
  auto hit = SweepHit(Flatten(way), 0, reach, body, robot_width / 2 + kGuardMargin, map);
  if (!hit) return std::nullopt;
  return hit->s;
}

namespace {
// The poses every kSeenCell along `pts` (and its last), for SweepSeen.
std::vector<Pose2> PosesAlong(const std::vector<Sample>& pts, double from, double to) {
  std::vector<Pose2> out;
  double next = from;
  for (size_t i = 0; i < pts.size(); ++i) {
    const Sample& q = pts[i];
    if (q.s + 1e-9 < from) continue;
    if (q.s > to + 1e-9) break;
    const bool last = i + 1 == pts.size() || pts[i + 1].s > to + 1e-9;
    if (q.s + 1e-9 < next && !last) continue;
    next = q.s + kSeenCell;
    out.push_back({q.x, q.y, q.h});
  }
  return out;
}
}  // namespace

SeenMap::Cell PlanSeen(const Plan& plan, const SeenMap& map, const BodyExtent& body,
                       double half_width) {
  const std::vector<Sample> pts = Flatten(plan);
  if (pts.empty()) return SeenMap::Cell::Free;
  return SweepSeen(map, PosesAlong(pts, 0, pts.back().s), body, half_width);
}

bool PlanSeenFree(const Plan& plan, const SeenMap& map, const BodyExtent& body, double half_width) {
  return PlanSeen(plan, map, body, half_width) == SeenMap::Cell::Free;
}

std::optional<Plan> PlanTurnAbout(const Pose2& start, double heading, const SeenMap& map,
                                  const BodyExtent& body, double half_width,
                                  const PlanLimits& lim) {
  const double k = kTurnAboutCurvature * lim.max_curvature;
  if (!(k > 0)) return std::nullopt;
  const BodyExtent padded{body.front + kTurnAboutMargin, body.rear + kTurnAboutMargin};
  const double hw = half_width + kTurnAboutMargin;
  std::optional<Plan> best;
  int best_moves = 0;
  for (const int side : {1, -1}) {
    Plan plan;
    Pose2 at = start;
    double turned = 0;
    int moves = 0;
    bool ok = false;
    // The turn to make this way round: left (side +1) counter-clockwise.
    double total = WrapAngle(heading - start.h) * side;
    if (total < 0) total += 2 * kPi;
    while (moves < kMaxTurnAboutMoves) {
      const double rest = total - turned;
      if (rest <= kTurnAboutDone) {
        ok = true;
        break;
      }
      // Forwards turning to `side`; reversing with the steering the other
      // way, which turns the heading the same way.
      const int dir = moves % 2 == 0 ? 1 : -1;
      const double c = side * dir * k;
      RefPath arc = ArcPath(at, c, rest / k, dir, lim.spacing);
      Plan one;
      AppendSegment(one, arc);
      const std::vector<Sample> pts = Flatten(one);
      const std::vector<Pose2> poses = PosesAlong(pts, 0, pts.back().s);
      size_t free_to = poses.size();
      SweepSeen(map, poses, padded, hw, &free_to);
      // The last pose whose sweep is free; the arc up to it.
      double len = 0;
      if (free_to >= poses.size()) {
        len = rest / k;
      } else if (free_to >= 2) {
        // Poses lie at least kSeenCell apart along the arc: this is no
        // farther than the last free one.
        len = std::min(rest / k, kSeenCell * static_cast<double>(free_to - 1));
      }
      if (len < kMinTurnAboutMove) break;
      RefPath piece = ArcPath(at, c, len, dir, lim.spacing);
      at = piece.End();
      turned += len * k;
      AppendSegment(plan, std::move(piece));
      ++moves;
    }
    if (!ok) continue;
    plan.goal = at;
    if (!best || moves < best_moves || (moves == best_moves && plan.Length() < best->Length())) {
      best = std::move(plan);
      best_moves = moves;
    }
  }
  return best;
}

SideTurn PlanSideTurn(const Pose2& start, int side, double curvature, std::span<const Point2> map,
                      const BodyExtent& body, double half_width, double look_ahead,
                      const PlanLimits& lim, const SeenSpace& seen) {
  SideTurn out;
  const Pose2 far = AdvanceOnArc(start, 0, look_ahead + body.front);
  Plan ahead;
  AppendSegment(ahead, ArcPath(start, 0, look_ahead, 1, lim.spacing));
  ahead.goal = far;
  const std::vector<Sample> straight = Flatten(ahead);
  auto block = SweepHit(straight, 0, look_ahead, body, half_width, map);
  out.free_ahead = block ? block->s : look_ahead;
  // How far straight on the body sweeps only space the scanner has seen
  // free: a turn is planned no farther than that (a committed plan is never
  // planned through unseen space).
  double seen_ahead = out.free_ahead;
  if (seen.map != nullptr) {
    const std::vector<Pose2> poses = PosesAlong(straight, 0, out.free_ahead);
    size_t at = poses.size();
    if (SweepSeen(*seen.map, poses, body, seen.half_width, &at) != SeenMap::Cell::Free) {
      seen_ahead = std::max(0.0, kSeenCell * (static_cast<double>(at) - 1));
    }
    out.seen_ahead = seen_ahead;
  } else {
    out.seen_ahead = out.free_ahead;
  }
  enum class Room : uint8_t { Free, Blocked, Unseen };
  auto room_at = [&](double d) {
    if (d > seen_ahead + 1e-9) return Room::Unseen;
    const Pose2 p = AdvanceOnArc(start, 0, d);
    Plan cand;
    RefPath arc =
        ArcPath(p, side * std::abs(curvature), kPi / 2 / std::abs(curvature), 1, lim.spacing);
    const Pose2 end = arc.End();
    AppendSegment(cand, std::move(arc));
    AppendSegment(cand, ArcPath(end, 0, kTurnExit, 1, lim.spacing));
    // The whole body swept along the arc and the straight after it.
    const std::vector<Sample> pts = Flatten(cand);
    if (SweepHit(pts, 0, cand.Length(), body, half_width, map)) return Room::Blocked;
    if (seen.map != nullptr) {
      const std::vector<Pose2> poses = PosesAlong(pts, 0, cand.Length());
      switch (SweepSeen(*seen.map, poses, body, seen.half_width)) {
        case SeenMap::Cell::Free:
          break;
        case SeenMap::Cell::Occupied:
          return Room::Blocked;
        case SeenMap::Cell::Unknown:
          return Room::Unseen;
      }
    }
    return Room::Free;
  };
  std::optional<double> first, last;
  bool closed = false;        // the free stretch ended (blocked, or long enough)
  bool unseen = false;        // it ended where the scanner has not looked yet
  bool after_unseen = false;  // it began where unseen space ended
  bool far_jamb = false;      // it ended blocked within kTurnOpening: an opening
  Room before = Room::Blocked;
  for (double d = 0; d <= out.free_ahead + 1e-9; d += kTurnStep) {
    const Room r = room_at(d);
    const bool ok = r == Room::Free;
    if (ok && !first) {
      first = d;
      after_unseen = before == Room::Unseen;
    }
    before = r;
    if (ok) last = d;
    if (first && d - *first >= kTurnOpening) {
      closed = true;
      break;
    }
    if (first && !ok) {
      closed = r == Room::Blocked;
      far_jamb = closed;
      unseen = r == Room::Unseen;
      break;
    }
  }
  if (!first) return out;
  // A stretch that runs on to the edge of what the scan shows, or into
  // space not seen yet, may go on beyond it: wait until its end is in view
  // (unless the way ahead is blocked there, or there is room at once).
  if (!closed && *first > 0 && (unseen || out.free_ahead >= look_ahead - 1e-9)) return out;
  // In an opening closed on its far side (a door) the turn begins in the
  // middle of the free stretch even where unseen space lies before it: the
  // stretch's first turn clears the near jamb by the check's margin alone,
  // which the controller's pre-steer into the arc eats (the office's right1
  // door, 1.0 m, for MoRo's 0.6 m body: 0.06 m to spare, and the side swept
  // onto the jamb).
  const bool from_first = after_unseen && !(far_jamb && *last > *first);
  out.turn_at = *first < kTurnStep / 2 ? 0 : from_first ? *first : (*first + *last) / 2;
  Plan plan;
  const Pose2 p = AdvanceOnArc(start, 0, out.turn_at);
  if (out.turn_at > 0) AppendSegment(plan, ArcPath(start, 0, out.turn_at, 1, lim.spacing));
  RefPath arc =
      ArcPath(p, side * std::abs(curvature), kPi / 2 / std::abs(curvature), 1, lim.spacing);
  plan.goal = arc.End();
  AppendSegment(plan, std::move(arc));
  out.plan = std::move(plan);
  return out;
}

// ---- the behaviour -------------------------------------------------------

std::string_view AvoidStateName(AvoidanceBehaviour::State s) {
  return NameIn(AvoidanceBehaviour::kStateNames, s);
}

void AvoidanceBehaviour::Reset() {
  state_ = State::Watching;
  follower_.reset();
  onto_goal_ = false;
  held_total_ = 0;
  free_since_ = 0;
  last_step_ = -1e9;
  last_check_ = -1e9;
  reason_ = {};
  fault_ = false;
}

CheckArea AvoidanceBehaviour::Area(double speed) const {
  return CheckAreaFor(cfg_.max_curvature, speed, cfg_.robot_width);
}

DetourConfig AvoidanceBehaviour::DetourCfg() const {
  DetourConfig d;
  d.body = cfg_.body;
  d.half_width = Area(0).width / 2;
  d.body_half_width = cfg_.robot_width / 2 + cfg_.margin;
  d.margin = cfg_.margin;
  d.limits = cfg_.follower.plan;
  // Margin for the controller: detours use at most 0.8 of the curvature.
  d.limits.max_curvature *= 0.8;
  return d;
}

BodyClearance AvoidanceBehaviour::Clearance() const {
  return {cfg_.body, cfg_.robot_width / 2, cfg_.margin};
}

std::optional<PathHit> AvoidanceBehaviour::WayHit(const Plan& plan, double v) const {
  return BodyHit(plan, 0, Area(v).length, Clearance(), map_.Points());
}

Error AvoidanceBehaviour::HeldNote(const Plan& plan, const PathHit& hit) const {
  const double ahead = std::max(0.0, hit.s);
  // The body's length there with the margin: the hit may lie in it.
  const BodyExtent padded{cfg_.body.front + cfg_.margin, cfg_.body.rear + cfg_.margin};
  const double lane = LaneWidthAt(plan, hit.s, padded, cfg_.robot_width, map_.Points());
  if (lane < cfg_.robot_width + 2 * cfg_.margin) {
    return RunError(DiagId::RunGapTooNarrow, ahead, lane, cfg_.robot_width, cfg_.margin);
  }
  return RunError(DiagId::RunObstacleAhead, ahead, cfg_.drive_around ? " (no way around it)" : "");
}

// Before a held movement drives on: the way it will really drive from
// where the robot stands (the rejoin onto its path, which RestFromRobot's
// trimmed path is not when the robot stands off it) and the guard's
// footprint just ahead of the body must both be free. Otherwise a robot
// stopped by the guard beside a door's jamb crept on, a few centimetres per
// security wait, into it.
bool AvoidanceBehaviour::ResumeBlocked(const VehicleState& s, const Plan& rest, double v) const {
  const std::span<const Point2> map = map_.Points();
  if (GuardHit(s, cfg_.body, cfg_.robot_width, cfg_.follower.speed.max_accel,
               cfg_.follower.controller.dt, map))
    return true;
  if (rest.segments.empty()) return false;
  Result<Plan> back = RejoinPlan(s.pose, rest, rest.segments.front().direction, cfg_.follower.plan);
  return back && WayHit(*back, v).has_value();
}

AvoidanceBehaviour::Decision AvoidanceBehaviour::Hold(Error note) {
  Decision d{Output::Stop, {}, {}};
  follower_.reset();
  if (state_ != State::Holding || note.message != reason_.message) d.note = note;
  state_ = State::Holding;
  reason_ = std::move(note);
  return d;
}

AvoidanceBehaviour::Decision AvoidanceBehaviour::StartDetour(const VehicleState& s,
                                                             const Plan& rest, const PathHit& hit,
                                                             double set_speed) {
  DetourConfig dc = DetourCfg();
  dc.speed_sign = 1;
  // Standing, the map is as good as it gets from here: a way onto the goal
  // needs only the padded footprint free (it is driven slowly, tight).
  if (std::abs(s.speed) < kStandstill) dc.onto_margin = 0;
  auto detour = PlanDetour(s.pose, rest, hit, map_.Points(), dc);
  if (!detour) return {Output::Stop, {}, {}};
  return FollowDetour(s, std::move(*detour), std::max(0.0, hit.s - cfg_.body.front), set_speed);
}

AvoidanceBehaviour::Decision AvoidanceBehaviour::FollowDetour(const VehicleState& s, Detour detour,
                                                              double ahead, double set_speed) {
  FollowerConfig fc = cfg_.follower;
  fc.open_ended = false;
  follower_.emplace(std::move(detour.plan), fc, std::abs(s.speed));
  follower_->SetSpeed(set_speed);
  hand_back_ = detour.hand_back;
  onto_goal_ = detour.onto_goal;
  room_ = detour.room;
  state_ = State::Avoiding;
  reason_ = {};
  Decision d{Output::Drive, follower_->Tick(s), {}};
  d.note = RunError(DiagId::RunObstacleDetour, ahead, std::abs(detour.offset),
                    detour.offset > 0 ? "left" : "right");
  return d;
}

void AvoidanceBehaviour::RefineOntoGoal(const VehicleState& s) {
  const Plan ahead = follower_->Rest();
  const bool blocked = WayHit(ahead, std::abs(s.speed)).has_value();
  DetourConfig dc = DetourCfg();
  const BodyExtent padded{cfg_.body.front + cfg_.margin, cfg_.body.rear + cfg_.margin};
  const double room = blocked ? 0
                              : SweepClearance(Flatten(ahead), padded, map_.Points(),
                                               2 * dc.half_width, kOntoSweepStep);
  room_ = room;
  if (room >= dc.body_half_width + kOntoMargin + kOntoRefine) return;
  dc.speed_sign = 1;
  auto better = PlanOntoGoal(s.pose, ahead, map_.Points(), dc);
  if (!better || better->room <= room + 1e-3) return;
  FollowerConfig fc = cfg_.follower;
  fc.open_ended = false;
  follower_.emplace(std::move(better->plan), fc, std::abs(s.speed));
  hand_back_ = better->hand_back;
  room_ = better->room;
}

// The goal within kOntoLook and the padded footprint along the rest of the
// way touching something by the goal (the jambs of the door it lies in):
// the way onto the goal that keeps the margin, while there is room to plan
// it. nullopt when there is nothing there or no such way (the seed's check
// then meets it as before).
std::optional<AvoidanceBehaviour::Decision> AvoidanceBehaviour::OntoGoalEarly(const VehicleState& s,
                                                                              const Plan& rest,
                                                                              double set_speed) {
  if (rest.segments.empty() || rest.segments.front().direction < 0) return std::nullopt;
  const double length = PlanLength(rest);
  if (length > kOntoLook) return std::nullopt;
  auto hit = BodyHit(rest, 0, length, Clearance(), map_.Points());
  DetourConfig dc = DetourCfg();
  // Free but with less room than a way onto the goal is planned with (the
  // movement's Bezier cutting the far jamb's corner by a few centimetres):
  // a roomier way, if there is one.
  double room = 0, tight_at = 0;
  if (hit) {
    tight_at = hit->s;
  } else {
    const BodyExtent padded{cfg_.body.front + cfg_.margin, cfg_.body.rear + cfg_.margin};
    room = SweepClearance(Flatten(rest), padded, map_.Points(), 2 * dc.half_width, kOntoSweepStep,
                          &tight_at);
    if (room >= dc.body_half_width + kOntoMargin + kOntoRefine) return std::nullopt;
  }
  const double body_len = cfg_.body.front + cfg_.body.rear;
  if (length - tight_at > body_len + kDetourMargin) return std::nullopt;
  dc.speed_sign = 1;
  auto onto = PlanOntoGoal(s.pose, rest, map_.Points(), dc);
  if (!onto || onto->room <= room + 0.01) return std::nullopt;
  return FollowDetour(s, std::move(*onto), std::max(0.0, tight_at), set_speed);
}

AvoidanceBehaviour::Decision AvoidanceBehaviour::Step(double now, const VehicleState& s,
                                                      const Plan& rest, bool plan_changed,
                                                      ScanState scan, bool new_map,
                                                      double set_speed, const Error& scan_note) {
  const double dt = std::clamp(now - last_step_, 0.0, 0.5);
  // A gap in the calls: the movement was stopped and continued, or is new.
  if (now - last_step_ > 0.5) {
    follower_.reset();
    if (state_ == State::Avoiding) state_ = State::Watching;
    plan_changed = true;
  }
  last_step_ = now;
  if (state_ == State::Holding || state_ == State::Waiting) held_total_ += dt;
  auto stall = [&](Decision d) {
    if (held_total_ + 1e-9 < cfg_.stall_timeout) return d;
    return Decision{Output::Fail, {}, reason_};
  };
  if (scan != ScanState::Ok) {
    fault_ = true;
    return stall(Hold(scan_note));
  }
  const bool due =
      plan_changed || fault_ || (new_map && now - last_check_ >= cfg_.check_period - 1e-9);
  fault_ = false;
  if (due) last_check_ = now;
  // The guard: wherever the path goes, never drive the body into a map point.
  if ((state_ == State::Watching || state_ == State::Avoiding) &&
      std::abs(s.speed) >= kStandstill) {
    if (auto g = GuardHit(s, cfg_.body, cfg_.robot_width, cfg_.follower.speed.max_accel,
                          cfg_.follower.controller.dt, map_.Points())) {
      return stall(Hold(RunError(DiagId::RunObstacleOffPath, *g)));
    }
  }
  const double v = std::max(std::abs(s.speed), set_speed);
  switch (state_) {
    case State::Watching: {
      // Two seconds of driving freely end a stall.
      if (now - free_since_ > 2.0) held_total_ = 0;
      if (!due) return {};
      if (cfg_.drive_around) {
        if (auto d = OntoGoalEarly(s, rest, set_speed)) return *d;
      }
      // The seed's check area finds the obstacle; a detour keeps the padded
      // footprint off it. Without one the robot stops only where its own
      // footprint and margin would touch it (a door's jamb inside the band).
      auto hit = CheckPath(rest, Area(v), cfg_.body, map_.Points());
      if (!hit) return {};
      if (cfg_.drive_around) {
        Decision d = StartDetour(s, rest, *hit, set_speed);
        if (d.out == Output::Drive) return d;
      }
      auto way = WayHit(rest, v);
      if (!way) return {};
      return stall(Hold(HeldNote(rest, *way)));
    }
    case State::Avoiding: {
      if (due) {
        if (onto_goal_) RefineOntoGoal(s);
        const Plan ahead = follower_->Rest();
        if (auto hit = WayHit(ahead, v)) {
          return stall(Hold(RunError(DiagId::RunObstacleOnDetour, std::max(0.0, hit->s))));
        }
      }
      // Little room onto the goal: slowly, so the body tracks the way it
      // was planned on and each scan refines it sooner.
      const bool tight =
          onto_goal_ && room_ < cfg_.robot_width / 2 + cfg_.margin + kOntoMargin + kOntoRefine;
      follower_->SetSpeed(tight ? std::min(set_speed, kOntoTightSpeed) : set_speed);
      Decision d{Output::Drive, follower_->Tick(s), {}};
      if (follower_->status() == FollowStatus::Failed) {
        return stall(Hold(RunError(DiagId::RunDetourLost, follower_->failure())));
      }
      if (Progress(*follower_) >= hand_back_ - 1e-6 || follower_->status() == FollowStatus::Done) {
        follower_.reset();
        state_ = State::Watching;
        free_since_ = now;
        return {Output::HandBack, {}, RunError(DiagId::RunObstaclePassed)};
      }
      return d;
    }
    case State::Holding: {
      Decision d{Output::Stop, {}, {}};
      if (due) {
        const Plan here = RestFromRobot(rest, s.pose);
        auto hit = WayHit(here, v);
        if (!hit && !ResumeBlocked(s, rest, v)) {
          state_ = State::Waiting;
          free_since_ = now;
          d.note = RunError(DiagId::RunWayFree, cfg_.security_wait);
        } else if (hit && cfg_.drive_around && std::abs(s.speed) < kStandstill &&
                   !GuardHit(s, cfg_.body, cfg_.robot_width, cfg_.follower.speed.max_accel,
                             cfg_.follower.controller.dt, map_.Points())) {
          // PlanDetour's hit is where the obstacle meets the front.
          PathHit front_hit = *hit;
          front_hit.s += cfg_.body.front;
          Decision det = StartDetour(s, here, front_hit, set_speed);
          if (det.out == Output::Drive) return det;
        }
      }
      return stall(d);
    }
    case State::Waiting: {
      if (due && (WayHit(RestFromRobot(rest, s.pose), v) || ResumeBlocked(s, rest, v))) {
        state_ = State::Holding;
        return stall({Output::Stop, {}, RunError(DiagId::RunWayBlockedAgain)});
      }
      if (now - free_since_ + 1e-9 >= cfg_.security_wait) {
        state_ = State::Watching;
        free_since_ = now;
        return {Output::HandBack, {}, {}};
      }
      return stall({Output::Stop, {}, {}});
    }
  }
  return {};
}

}  // namespace ilmr::motion
