// followwall(left|right|middle[, distance]) (seed 4.5.3): a simple version
// over the laser scanner. From the latest scan it fits the wall on the given
// side as a line (middle: the line half-way between the nearest points on
// both sides, bin by bin) and plans a Bezier to a point kAhead metres on, at
// the distance from the wall, facing along it, then a straight beyond; it
// re-plans every kWallReplanDistance metres driven, as the seed says. A
// steep wall (a corner, a wall converging on the path) is followed turning
// at most kMaxWallTurn per plan; walls are seen up to the desired distance
// plus kWallSearchMargin to the side. Without a wall in sight it goes
// straight ahead. It never ends by itself (break(followwall)); it writes the distance
// driven into dist and value.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "model/body.h"
#include "runtime/commands/args.h"
#include "runtime/commands/factories.h"
#include "runtime/commands/movement.h"
#include "runtime/commands/scan_features.h"

namespace ilmr::runtime {
namespace {

using motion::Plan;
using motion::Pose2;

constexpr double kWallReplanDistance = 2.0;  // m, seed 4.5.3
constexpr double kAhead = 3.0;               // m, where the plan reaches the desired line
constexpr double kBeyond = 2.0;              // m of straight after it
// Each plan moves the robot at most this far sideways (m): the desired
// distance is reached within kAhead (the seed: within 3 m) from up to this
// far off, a wall farther away in a few plans.
constexpr double kMaxLateralStep = 1.2;
// A wall at a steeper angle than this (rad) is followed by turning at most
// this much per plan (a corner, a wall converging on the path).
constexpr double kMaxWallTurn = 0.8;
// Walls are looked for up to this much farther to the side than the
// desired distance (at least kWallSearchRange).
constexpr double kWallSearchMargin = 2.0;  // m
// A re-plan keeps the running plan while its Bezier's end is still this far
// ahead (m) and the new goal is on the same line (m, rad).
constexpr double kKeepPlanAhead = 0.5;
constexpr double kKeepPlanOffset = 0.05;
constexpr double kKeepPlanHeading = 0.05;
// The body's front corners keep at least this far (m) off the followed
// wall's line along a plan; an approach that would bring them closer is
// stretched kApproachStretch times longer, up to kStretches − 1 times.
constexpr double kWallClearance = 0.1;
constexpr double kApproachStretch = 1.25;
constexpr int kStretches = 5;
constexpr double kMidBin = 0.25;  // m of x per bin of the middle line
constexpr int kMinMidBins = 3;

// The line half-way between the nearest points on the left and the right,
// bin by bin (0.25 m of x), fitted by least squares: y = offset + slope·x.
// Where a side is interrupted (a door frame, a room beyond a door) the bins
// there still have their nearest points on both sides, so the line passes
// the middle of the narrowest opening instead of averaging two fits the
// opening's edges pulled apart.
std::optional<WallLine> MiddleLine(const std::vector<motion::Point2>& pts, double range) {
  std::map<int, std::pair<double, double>> bins;  // bin -> (nearest left y, nearest right y)
  for (const auto& p : pts) {
    if (std::abs(p.y) <= 0.05 || std::abs(p.y) > range || p.x < 0 || p.x > kWallAhead) continue;
    auto [it, fresh] = bins.try_emplace(static_cast<int>(std::floor(p.x / kMidBin)), 1e9, -1e9);
    if (p.y > 0) it->second.first = std::min(it->second.first, p.y);
    if (p.y < 0) it->second.second = std::max(it->second.second, p.y);
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (const auto& [bin, lr] : bins) {
    if (lr.first > 1e8 || lr.second < -1e8) continue;
    const double x = (bin + 0.5) * kMidBin, y = (lr.first + lr.second) / 2;
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  if (n < kMinMidBins) return std::nullopt;
  const double den = n * sxx - sx * sx;
  if (std::abs(den) < 1e-9) return std::nullopt;
  WallLine w;
  w.slope = (n * sxy - sx * sy) / den;
  w.offset = (sy - w.slope * sx) / n;
  w.points = n;
  return w;
}

class FollowWall : public PlannedMovement {
 protected:
  bool OpenEnded() const override { return true; }
  bool ExtendsAtEnd() const override { return true; }

  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    const std::string side = WordArg(ctx, "side");
    side_ = side == "right" ? -1 : side == "middle" ? 0 : 1;
    distance_ = NumberArg(ctx, "distance").value_or(env.Model().followwall_d);
    if (!std::isfinite(distance_) || distance_ <= 0) {
      return Error{Refusal(DiagId::RunValueOutOfRange, "followwall distance", distance_, 0, "∞")};
    }
    replanned_at_ = Travelled();
    return PlanAlongWall(start, env);
  }

  Error SensorFaultNote(RuntimeEnv& env) override {
    auto scan = env.Hal().ReadScan();
    return scan.faulty() ? FaultNote(scan) : Error();
  }

  std::optional<Plan> Replan(const motion::VehicleState& s, CommandContext&,
                             RuntimeEnv& env) override {
    if (Travelled() < replanned_at_ + kWallReplanDistance) return std::nullopt;
    replanned_at_ = Travelled();
    std::optional<Pose2> previous = approach_goal_;
    // Still on the way to the line: the new plan reaches it where the old one
    // would have (a Bezier from a heading that points at the line, ending
    // kAhead on, would cross the line and come back).
    double ahead = kAhead;
    if (previous) {
      const double left = motion::ToFrame(s.pose, *previous).x;
      if (left > kKeepPlanAhead) ahead = std::min(kAhead, left);
    }
    Result<Plan> p = PlanAlongWall(s.pose, env, ahead);
    if (!p) return std::nullopt;
    // The wall is where it was and the robot is still on its way to the
    // line: a new Bezier from a heading that points at the line would cross
    // it and come back; keep the plan.
    if (previous && approach_goal_ && StillOnTheWay(s.pose, *previous, *approach_goal_)) {
      approach_goal_ = previous;
      return std::nullopt;
    }
    return std::move(*p);
  }

 private:
  // The line to follow in the robot's frame (the wall moved in by the
  // desired distance, or the middle line); nullopt without a wall in sight.
  std::optional<WallLine> Target(const Pose2& pose, RuntimeEnv& env) {
    auto scan = env.Hal().ReadScan();
    if (!scan.ok()) return std::nullopt;
    const auto pts = ScanPointsInFrame(scan.value(), pose);
    const double range = std::max(kWallSearchRange, distance_ + kWallSearchMargin);
    wall_.reset();
    if (side_ == 0) return MiddleLine(pts, range);
    auto w = FitWall(pts, side_, range);
    if (!w) return std::nullopt;
    wall_ = *w;
    w->offset -= side_ * distance_ * std::sqrt(1 + w->slope * w->slope);
    return w;
  }

  // A Bezier to the target line kAhead on (at most kMaxLateralStep sideways,
  // turning at most kMaxWallTurn), then a straight along it. A path beyond
  // the maximum curvature is tried with half the sideways step, twice; then
  // the robot turns towards the line's direction on an arc.
  Result<Plan> PlanAlongWall(const Pose2& start, RuntimeEnv& env, double ahead = kAhead) {
    const motion::PlanLimits lim = Limits(env);
    const int sign = SpeedSign(env);
    auto line = Target(start, env);
    approach_goal_.reset();
    if (!line) return motion::PlanGoahead(start, kAhead + kBeyond, sign, lim);
    const double heading = std::clamp(std::atan(line->slope), -kMaxWallTurn, kMaxWallTurn);
    double lateral =
        std::clamp(line->offset + line->slope * ahead, -kMaxLateralStep, kMaxLateralStep);
    for (int attempt = 0; attempt < 3; ++attempt, lateral /= 2) {
      std::optional<Plan> p, first;
      Pose2 goal, first_goal;
      // Towards the wall, an approach whose front corner would come within
      // kWallClearance of it is stretched (the heading it needs to reach
      // the line shrinks with the length); the first admissible one is kept
      // when none clears.
      double along = ahead;
      for (int stretch = 0; stretch < kStretches && !p; ++stretch, along *= kApproachStretch) {
        goal = motion::FromFrame(start, {along, lateral, heading});
        Result<Plan> r =
            motion::PlanGotoXY(start, goal.x, goal.y, motion::Rad2Deg(goal.h), false, sign, lim);
        if (!r) continue;
        if (sign < 0 || ClearsWall(*r, start, env)) {
          p = std::move(*r);
        } else if (!first) {
          first = std::move(*r);
          first_goal = goal;
        }
      }
      if (!p && first) p = std::move(first), goal = first_goal;
      if (!p) continue;
      approach_goal_ = goal;
      Result<Plan> beyond = motion::PlanGoahead(p->goal, kBeyond, sign, lim);
      if (!beyond) return std::move(*p);
      for (auto& seg : beyond->segments) motion::AppendSegment(*p, std::move(seg));
      p->goal = beyond->goal;
      return std::move(*p);
    }
    // Too sharp for a Bezier: turn towards the line's direction.
    const double c = motion::kReverseCurvatureFraction * lim.max_curvature;
    Result<Plan> turn = motion::PlanTurn(start, motion::Rad2Deg(heading), c, sign, lim);
    if (!turn || std::abs(heading) < 1e-3)
      return motion::PlanGoahead(start, kAhead + kBeyond, sign, lim);
    return turn;
  }

  // Whether the front corners along the plan stay kWallClearance off the
  // wall's line (fitted in the frame of `start`); true without a wall.
  bool ClearsWall(const Plan& plan, const Pose2& start, RuntimeEnv& env) const {
    if (!wall_) return true;
    const double front = hal::FrontOffset(env.Model());
    const double half_width = env.Model().robot_width / 2;
    const double norm = std::sqrt(1 + wall_->slope * wall_->slope);
    for (const auto& seg : plan.segments) {
      for (const auto& q : seg.points) {
        const Pose2 r = motion::ToFrame(start, {q.x, q.y, q.h});
        const double c = std::cos(r.h), sn = std::sin(r.h);
        // The front corner on the wall's side.
        const double x = r.x + front * c - side_ * half_width * sn;
        const double y = r.y + front * sn + side_ * half_width * c;
        const double gap = side_ * (wall_->offset + wall_->slope * x - y) / norm;
        if (gap < kWallClearance) return false;
      }
    }
    return true;
  }

  // Whether the previous approach still leads to the newly planned one: its
  // goal is still ahead, and the new goal lies on the old goal's line
  // (within kKeepPlanOffset, heading within kKeepPlanHeading).
  static bool StillOnTheWay(const Pose2& robot, const Pose2& old_goal, const Pose2& new_goal) {
    if (motion::ToFrame(robot, old_goal).x < kKeepPlanAhead) return false;
    const Pose2 rel = motion::ToFrame(old_goal, new_goal);
    return std::abs(rel.y) <= kKeepPlanOffset &&
           std::abs(motion::WrapAngle(new_goal.h - old_goal.h)) <= kKeepPlanHeading;
  }

  std::optional<Pose2> approach_goal_;  // where the current plan's Bezier ends
  std::optional<WallLine> wall_;        // the followed wall of the last scan, robot's frame
  int side_ = 1;
  double distance_ = 1;
  double replanned_at_ = 0;
};

// The registration: one row per command, id → factory (factories.h).
constexpr CommandRow kRows[] = {{CommandId::FollowWall, Make<FollowWall>}};

}  // namespace

std::span<const CommandRow> FollowWallCommands() {
  return kRows;
}

}  // namespace ilmr::runtime
