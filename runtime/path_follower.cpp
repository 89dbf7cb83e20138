// The movement executor (see path_follower.h).
#include "runtime/path_follower.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace ilmr::motion {

FollowerConfig FollowerConfigFrom(const RobotModel& m) {
  FollowerConfig c;
  c.controller = ControllerConfigFrom(m);
  c.speed = {m.max_speed, m.max_accel, c.controller.dt};
  c.plan = {m.max_curvature, kRefSpacing};
  // The fix helps wherever the heading follows the curvature; an articulated
  // vehicle's front body swings with its joint, and there pre-steering at a
  // standstill turns it into the curve (bench/experiments/README.md).
  c.saturation_fix = m.vehicle != VehicleKind::Articulated;
  return c;
}

PathFollower::PathFollower(Plan plan, const FollowerConfig& cfg, double initial_speed,
                           double initial_curvature)
    : plan_(std::move(plan)), cfg_(cfg), v_mag_(std::abs(initial_speed)) {
  if (!(v_mag_ >= kCreepSpeed)) v_mag_ = 0;  // standing (or NaN)
  if (v_mag_ > 0 && std::isfinite(initial_curvature)) c_cmd_ = initial_curvature;
  if (plan_.segments.empty()) {
    status_ = FollowStatus::Done;
    return;
  }
  // Before the first period the whole first segment is ahead.
  progress_.remaining = plan_.segments[0].Length();
}

double PathFollower::RemainingLength() const {
  if (status_ != FollowStatus::Running) return 0;
  double l = progress_.remaining;
  for (size_t i = seg_ + 1; i < plan_.segments.size(); ++i) l += plan_.segments[i].Length();
  return l;
}

Plan PathFollower::Rest() const {
  Plan rest;
  rest.goal = plan_.goal;
  if (status_ != FollowStatus::Running) return rest;
  AppendSegment(rest, Tail(plan_.segments[seg_], progress_.s));
  for (size_t i = seg_ + 1; i < plan_.segments.size(); ++i) AppendSegment(rest, plan_.segments[i]);
  rest.goal = plan_.goal;
  return rest;
}

// At a standstill before a segment the robot may steer first. Always after
// a change of direction (a cusp of reverse-and-turn); at the start of a
// movement only with the saturation fix, so the fix can be compared.
bool PathFollower::Presteering(const VehicleState& s, const RefPath& path) {
  if (v_mag_ > 0 || (seg_ == 0 && !cfg_.saturation_fix)) return false;
  // Within the robot's maximum: a path's start may be sharper (a recorded
  // path's last short piece, followed backwards), and the HAL refuses more.
  const double cmax = cfg_.controller.max_curvature;
  const double c_ref = std::clamp(PointAt(path, progress_.s).curvature, -cmax, cmax);
  const double step = cfg_.controller.curinc * cfg_.controller.dt;
  const double limit = std::abs(c_ref) / std::max(cfg_.controller.curinc, 1e-6) + 1.0;
  if (std::abs(s.curvature - c_ref) <= step || presteer_time_ >= limit) return false;
  presteer_time_ += cfg_.controller.dt;
  decision_.curvature = c_ref;
  return true;
}

// The fix's second part: where the reference curvature is near the maximum,
// a command turning less than the reference is replaced by the reference
// unless the robot is more than kSaturationDeadband inside the turn.
double PathFollower::HoldAtSaturation(const VehicleState& s, const RefPath& path, double c) const {
  const RefPoint r = PointAt(path, progress_.s);
  if (!cfg_.saturation_fix ||
      std::abs(r.curvature) < kNearMaxCurvatureFraction * cfg_.controller.max_curvature) {
    return c;
  }
  const double sign = r.curvature > 0 ? 1.0 : -1.0;
  const double left = -std::sin(r.h) * (s.pose.x - r.x) + std::cos(r.h) * (s.pose.y - r.y);
  const double inward = sign * WrapAngle(s.pose.h - r.h);
  if (sign * (c - r.curvature) >= 0 || sign * left > kSaturationDeadband ||
      inward > kSaturationHeadingDeadband) {
    return c;
  }
  return std::clamp(r.curvature, -cfg_.controller.max_curvature, cfg_.controller.max_curvature);
}

double PathFollower::SegmentSpeed(const VehicleState& s, const RefPath& path) {
  const SpeedLimits& lim = cfg_.speed;
  const double dv = lim.max_accel * lim.dt;
  const bool at_end = progress_.remaining <= kGoalTolerance || progress_.passed_end;
  if (halting_ || at_end) return std::max(0.0, v_mag_ - dv);
  if (Presteering(s, path)) return 0;
  return NextSpeed(v_mag_, v_set_, progress_.remaining, lim);
}

void PathFollower::NextSegmentIfDone(const VehicleState& s) {
  if (v_mag_ > 0) return;
  // Commanded to zero: done only once the robot has (nearly) stopped.
  if (std::abs(s.speed) >= kCreepSpeed) {
    settle_time_ += cfg_.speed.dt;
    if (settle_time_ <= kSettleTimeout) return;
    if (failure_.empty()) {
      failure_ =
          fmt::format("the robot still moves at {:.2f} m/s {:.0f} s after it was commanded to stop",
                      s.speed, kSettleTimeout);
    }
    halting_ = true;
  }
  settle_time_ = 0;
  if (halting_) {
    status_ = failure_.empty() ? FollowStatus::Halted : FollowStatus::Failed;
    return;
  }
  if (progress_.remaining > kGoalTolerance && !progress_.passed_end) return;
  if (seg_ + 1 >= plan_.segments.size()) {
    status_ = FollowStatus::Done;
    return;
  }
  ++seg_;
  progress_ = {};
  presteer_time_ = 0;
}

// The segment as the controller sees it: continued beyond its end on the end
// curvature for the longest look-ahead, so near the end the predicted arcs
// are compared with where the robot will go (on the end's curvature) instead
// of with nothing, and the wheel settles on the end curvature while braking.
const RefPath& PathFollower::ControlPath() {
  const RefPath& seg = plan_.segments[seg_];
  if (control_seg_ == seg_ && control_points_ == seg.points.size()) return control_;
  control_seg_ = seg_;
  control_points_ = seg.points.size();
  if (seg.points.empty()) return control_ = seg;
  const double extra = cfg_.controller.max_lookahead * cfg_.controller.prediction_overshoot;
  // An end on a steady curvature (an arc) continues on it; any other end (a
  // Bezier's, whose end curvature says nothing of what follows) straight.
  const RefPoint& e = seg.points.back();
  const RefPoint before = PointAt(seg, e.s - kSteadyEndLength);
  const bool steady = std::abs(before.curvature - e.curvature) <= kSteadyEndCurvature;
  control_ = JoinPaths(
      seg, ArcPath(seg.End(), steady ? e.curvature : 0.0, extra, seg.direction, cfg_.plan.spacing));
  return control_;
}

MotionCommand PathFollower::Tick(const VehicleState& s) {
  if (status_ != FollowStatus::Running) return {0, s.curvature};
  if (cfg_.open_ended && seg_ + 1 == plan_.segments.size()) {
    ExtendOpenEnded(plan_, progress_.remaining, cfg_.plan);
  }
  const bool finite = std::isfinite(s.pose.x) && std::isfinite(s.pose.y) &&
                      std::isfinite(s.pose.h) && std::isfinite(s.speed) &&
                      std::isfinite(s.curvature);
  if (!finite) {
    // Never steer on a non-finite reading: stop on the last good curvature.
    if (failure_.empty()) failure_ = "the measured pose, speed or curvature is not finite; stopped";
    halting_ = true;
    v_mag_ = std::max(0.0, v_mag_ - cfg_.speed.max_accel * cfg_.speed.dt);
    const MotionCommand cmd{plan_.segments[seg_].direction * v_mag_, decision_.curvature};
    NextSegmentIfDone(s);
    return cmd;
  }
  const RefPath& path = plan_.segments[seg_];
  progress_ = FindProgress(path, s.pose, progress_.index);
  max_deviation_ = std::max(max_deviation_, progress_.deviation);
  if (progress_.deviation > cfg_.max_deviation && failure_.empty()) {
    failure_ = fmt::format("the robot is {:.2f} m from its path (more than {:.2f} m); stopped",
                           progress_.deviation, cfg_.max_deviation);
    halting_ = true;
  }
  if (!std::isfinite(c_cmd_)) c_cmd_ = s.curvature;
  decision_ = ControlStep(ControlPath(), progress_.index, s, c_cmd_, cfg_.controller);
  decision_.curvature = HoldAtSaturation(s, path, decision_.curvature);
  v_mag_ = SegmentSpeed(s, path);
  // Braking at the end of a segment: the wheel holds the end curvature (the
  // next movement or segment starts from it, or pre-steers from it).
  if (progress_.remaining <= kGoalTolerance || progress_.passed_end) {
    decision_.curvature = std::clamp(path.points.back().curvature, -cfg_.controller.max_curvature,
                                     cfg_.controller.max_curvature);
  }
  c_cmd_ = decision_.curvature;
  travelled_ += v_mag_ * cfg_.speed.dt;
  const MotionCommand cmd{path.direction * v_mag_, decision_.curvature};
  NextSegmentIfDone(s);
  return cmd;
}

}  // namespace ilmr::motion
