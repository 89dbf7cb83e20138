// PlannedMovement: what every movement command shares (seed 4.5.3). On
// Start it plans a reference path with the runtime planner — from the
// measured pose, from the previous goal after `use(goalpos)`, or, when it
// links, from the handed-over goal with the predecessor's remaining path
// joined before it (Test 5) — applies a pending advancestop, and then every
// controller period reads odometry through the HAL, runs the path follower
// (position controller, equations 4–8, and the speed profile) and sends the
// drive command back through the HAL. It writes dist and value while it runs
// and the final pose at the end. Halt and stop hand the robot to the
// environment's stop ramp (deceleration within max_accel); cont re-plans the
// rest from the standstill. Stale or non-finite odometry stops the robot and
// fails the command with a note. A subclass only says how to plan, and
// optionally re-plans on the way (followwall, followtarget).
#pragma once

#include <optional>
#include <string>

#include "grammar/result.h"
#include "runtime/commands/runtime_env.h"
#include "runtime/path_follower.h"
#include "runtime/planner.h"
#include "vm/command.h"

namespace ilmr::runtime {

class PlannedMovement : public MovementCommand {
 public:
  CommandStatus Start(CommandContext& ctx) override;
  CommandStatus Tick(CommandContext& ctx) override;
  void Halt(CommandContext& ctx) override;
  void Suspend(CommandContext& ctx) override;
  void Resume(CommandContext& ctx) override;

  double RemainingPath() const override;
  Pose FinalPose() const override;
  bool HandOver(const MovementCommand& next, CommandContext& ctx) override;
  bool CanLinkFrom(const Handover& from, CommandContext& ctx) override;

  // The running path (for tools): the plan being followed.
  const motion::PathFollower* Follower() const { return follower_ ? &*follower_ : nullptr; }
  double MaxDeviation() const { return max_deviation_; }

 protected:
  // The plan from `start` with the command's arguments.
  virtual Result<motion::Plan> MakePlan(const motion::Pose2& start, CommandContext& ctx,
                                        RuntimeEnv& env) = 0;
  // Open-ended movements never end by themselves and never link.
  virtual bool OpenEnded() const { return false; }
  // Whether the follower lengthens the last straight while it runs (goahead()).
  virtual bool ExtendsAtEnd() const { return false; }
  // Called every controller period before the follower: a subclass may
  // return a new plan from the measured state (it replaces the current one).
  virtual std::optional<motion::Plan> Replan(const motion::VehicleState& /*s*/,
                                             CommandContext& /*ctx*/, RuntimeEnv& /*env*/) {
    return std::nullopt;
  }
  // A sensor the movement depends on besides odometry (followwall: the
  // scanner) that is stale or non-finite: the note to stop and fail with.
  virtual Error SensorFaultNote(RuntimeEnv& /*env*/) { return {}; }
  // Whether a robot standing where obstacle avoidance holds it has arrived
  // all the same (approach: its front at the target's face, which is what
  // holds it); the movement is then done.
  virtual bool ArrivedWhereHeld(const motion::VehicleState& /*s*/, RuntimeEnv& /*env*/) {
    return false;
  }
  // The sign of the set speed (negative: reverse driving).
  int SpeedSign(const RuntimeEnv& env) const { return motion::SpeedSign(env.Settings().Speed()); }
  double Travelled() const { return travelled_; }
  motion::PlanLimits Limits(const RuntimeEnv& env) const;

 private:
  CommandStatus Fail(CommandContext& ctx, RuntimeEnv& env, const Error& why);
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env, const motion::VehicleState& s);
  CommandStatus ControlStep(CommandContext& ctx, RuntimeEnv& env);
  CommandStatus Finish(CommandContext& ctx, RuntimeEnv& env, const motion::VehicleState& s);
  void Follow(motion::Plan plan, double initial_speed, RuntimeEnv& env);
  void UpdateDistance(CommandContext& ctx, RuntimeEnv& env);
  bool Blocked(CommandContext& ctx, RuntimeEnv& env, const motion::VehicleState& s,
               CommandStatus* status);

  std::optional<motion::PathFollower> follower_;
  std::optional<motion::Plan> link_plan_;  // planned in CanLinkFrom
  // CanLinkFrom found a change of direction or a curvature step: never links.
  bool no_link_ = false;
  std::optional<motion::Plan> rest_;  // the predecessor's rest, given in HandOver
  double handed_speed_ = 0;
  motion::Pose2 goal_;
  double next_control_ = 0;
  double start_odometer_ = -1;
  double travelled_ = 0;
  double max_deviation_ = 0;
  bool stepped_ = false;  // the follower ran at least one period
  bool suspended_ = false;
  bool replanned_ = false;     // a new plan since the last obstacle check
  double waiting_since_ = -1;  // waiting for a first odometry reading since
  bool halted_ = false;
};

}  // namespace ilmr::runtime
