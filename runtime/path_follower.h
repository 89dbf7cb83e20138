// PathFollower: one movement command's motion, ticked every controller
// period. It walks a Plan segment by segment, finds the robot's progress on
// the current reference path, runs the position controller for the curvature
// and the speed profile for the speed, and says when the goal is reached.
// Stateful but robot-independent: the caller reads the pose, speed and
// curvature from the HAL and sends the returned command back through it.
// The saturation fix (docs/MOTION.md, seed Test 1 / Figure 48) is a flag.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

#include "runtime/planner.h"
#include "runtime/position_controller.h"
#include "runtime/speed_profile.h"

namespace ilmr::motion {

// The saturation fix acts where the reference curvature is above this
// fraction of the maximum.
inline constexpr double kNearMaxCurvatureFraction = 0.8;
// With the fix, near the maximum curvature the controller may turn less than
// the reference only when the robot is more than this far inside the turn (m):
// pose noise then cannot push it outwards, where it could not come back.
inline constexpr double kSaturationDeadband = 0.03;
// ...or when its heading points this far (rad) into the turn.
inline constexpr double kSaturationHeadingDeadband = 0.05;
// The goal is reached when this close along the path (m).
inline constexpr double kGoalTolerance = 0.02;
// A movement is done (and the next one starts from rest) only when the
// *measured* speed is below this creep threshold (m/s), not when the
// commanded speed reaches zero: the robot still rolls for a period or two.
inline constexpr double kCreepSpeed = 0.01;
// A segment whose curvature changes by at most kSteadyEndCurvature (1/m)
// over its last kSteadyEndLength (m) ends on an arc: the controller sees it
// continued on that arc; any other end continues straight.
inline constexpr double kSteadyEndLength = 0.5;
inline constexpr double kSteadyEndCurvature = 0.05;
// Still moving this long (s) after commanding zero: the movement fails (the
// robot does not obey the stop) instead of waiting for ever.
inline constexpr double kSettleTimeout = 3.0;

struct FollowerConfig {
  ControllerConfig controller;
  SpeedLimits speed;
  PlanLimits plan;
  // The Workpartner fix (seed Test 1, Figure 48; docs/MOTION.md): steer to
  // the path's curvature at a standstill before moving off, and where the
  // reference curvature is near the maximum never turn less than the path
  // unless clearly inside it (noise cannot push the robot outwards, where the
  // clipped controller could not bring it back).
  bool saturation_fix = false;
  bool open_ended = false;  // goahead() without a distance
  // Farther than this from the path (m) the robot is lost: it stops and the
  // movement fails (our addition; the seed does not say).
  double max_deviation = 1.0;
};

// The limits of a robot model; saturation_fix on except for articulated
// vehicles.
FollowerConfig FollowerConfigFrom(const RobotModel& m);

struct MotionCommand {
  double speed = 0;      // m/s, signed
  double curvature = 0;  // 1/m
};

// Running; Done (goal reached, stopped); Halted (Halt(), stopped); Failed
// (lost the path, stopped; failure() says why).
enum class FollowStatus { Running, Done, Halted, Failed };

class PathFollower {
 public:
  // `initial_speed`: the speed magnitude the robot already has (linking
  // continues from the previous movement without a stop); below kCreepSpeed
  // the robot counts as standing. `initial_curvature`: the curvature last
  // commanded when the movement continues one that was moving (linking,
  // re-planning); NaN: the controller starts from the measured curvature.
  PathFollower(Plan plan, const FollowerConfig& cfg, double initial_speed = 0,
               double initial_curvature = std::numeric_limits<double>::quiet_NaN());

  // speed(v): the set speed magnitude, applied from the next period.
  void SetSpeed(double magnitude) { v_set_ = std::abs(magnitude); }
  // One controller period from the measured state.
  MotionCommand Tick(const VehicleState& s);
  // Decelerate to a standstill; status becomes Halted when stopped.
  void Halt() { halting_ = true; }

  FollowStatus status() const { return status_; }
  const std::string& failure() const { return failure_; }
  const Plan& plan() const { return plan_; }
  size_t segment() const { return seg_; }
  const PathProgress& progress() const { return progress_; }
  const ControlDecision& decision() const { return decision_; }
  // Path left over all segments from the current progress (m).
  double RemainingLength() const;
  // What is left of the plan, for linking (LinkPlans(Rest(), next)).
  Plan Rest() const;
  double max_deviation() const { return max_deviation_; }
  double travelled() const { return travelled_; }

 private:
  double SegmentSpeed(const VehicleState& s, const RefPath& path);
  bool Presteering(const VehicleState& s, const RefPath& path);
  double HoldAtSaturation(const VehicleState& s, const RefPath& path, double c) const;
  void NextSegmentIfDone(const VehicleState& s);
  const RefPath& ControlPath();

  Plan plan_;
  FollowerConfig cfg_;
  double v_set_ = 0.3;
  double v_mag_ = 0;  // last commanded speed magnitude
  size_t seg_ = 0;
  double presteer_time_ = 0;
  double settle_time_ = 0;  // s commanding zero while the robot still moves
  // The controller's current curvature: its last command (NaN before the
  // first period: then the measured one).
  double c_cmd_ = std::numeric_limits<double>::quiet_NaN();
  // The current segment with its end continued (the end curvature, one
  // look-ahead farther), so the controller never looks past the end.
  RefPath control_;
  size_t control_seg_ = static_cast<size_t>(-1);
  size_t control_points_ = 0;
  bool halting_ = false;
  std::string failure_;
  FollowStatus status_ = FollowStatus::Running;
  PathProgress progress_;
  ControlDecision decision_;
  double max_deviation_ = 0;
  double travelled_ = 0;
};

}  // namespace ilmr::motion
