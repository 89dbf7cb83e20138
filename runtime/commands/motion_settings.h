// What the define commands set for the movements that follow them (seed
// 4.5.1): the speed and a pending `speed(v,w)`, the current movemode's speed
// cap, `use(goalpos)` with the last goal pose, a pending `advancestop`, and
// the obstacle-avoidance mode. Plain state: the movements read it when they
// plan and drive.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <utility>

#include "model/robot_model.h"
#include "runtime/pose2.h"

namespace ilmr::runtime {

enum class ObsAvoidMode : uint8_t { Off, On, Stop };

class MotionSettings {
 public:
  explicit MotionSettings(const RobotModel& model)
      : speed_(model.default_speed), speed_cap_(model.max_speed) {}

  // The set speed, within the vehicle's current mode's limit (movemode).
  double Speed() const { return std::clamp(speed_, -speed_cap_, speed_cap_); }
  double SetSpeedValue() const { return speed_; }
  void SetSpeed(double v) { speed_ = v; }
  // `speed(v,w)`: `v` takes effect when the running movement ends.
  void SetSpeedAfterMovement(double v) { pending_speed_ = v; }
  // A movement ended (done, linked or halted): `speed(v,w)` takes effect.
  void MovementEnded() {
    if (pending_speed_) speed_ = *pending_speed_;
    pending_speed_.reset();
  }
  // movemode: the robot reported a new speed limit for `mode`; a limit of 0
  // (Workpartner's parking) holds the robot still (RuntimeEnv::HeldStill).
  void SetSpeedCap(double cap, std::string mode = {}) {
    speed_cap_ = cap;
    mode_ = std::move(mode);
  }
  double SpeedCap() const { return speed_cap_; }
  // The movement mode the robot last acknowledged (empty before any).
  const std::string& Mode() const { return mode_; }

  bool UseGoalPos() const { return use_goalpos_; }
  void SetUseGoalPos(bool on) { use_goalpos_ = on; }
  const std::optional<motion::Pose2>& LastGoal() const { return last_goal_; }
  void SetLastGoal(const motion::Pose2& p) { last_goal_ = p; }

  void SetAdvanceStop(double d) { advance_stop_ = d; }
  // The pending advancestop distance, consumed by the next movement.
  std::optional<double> TakeAdvanceStop() {
    auto d = advance_stop_;
    advance_stop_.reset();
    return d;
  }

  ObsAvoidMode ObsAvoid() const { return obsavoid_; }
  void SetObsAvoid(ObsAvoidMode m) { obsavoid_ = m; }

 private:
  double speed_;
  double speed_cap_;
  std::string mode_;
  std::optional<double> pending_speed_;
  bool use_goalpos_ = false;
  std::optional<motion::Pose2> last_goal_;
  std::optional<double> advance_stop_;
  ObsAvoidMode obsavoid_ = ObsAvoidMode::Off;
};

}  // namespace ilmr::runtime
