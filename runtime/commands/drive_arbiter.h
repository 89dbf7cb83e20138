// Who drives the robot: at most one movement owns the drive output at a
// time (Take / Release); when none does, a started stop ramp brings the
// commanded speed to zero within max_accel per control period (a halt is
// never a jump to zero). Linking: the running movement leaves the rest of
// its plan and its speed for the next one, and says on which curvature its
// path ends, so the next one links only where the steering can follow.
#pragma once

#include <optional>
#include <utility>

#include "hal/hal.h"
#include "runtime/planner.h"

namespace ilmr::runtime {

// Period of the position controller and of the stop ramp (seed: 100 ms).
inline constexpr double kControlPeriod = 0.1;  // s

class DriveArbiter {
 public:
  DriveArbiter(hal::Hal& hal, double max_accel) : hal_(hal), max_accel_(max_accel) {}

  void Take(const void* owner);
  void Release(const void* owner);
  bool Owns(const void* owner) const { return owner_ == owner; }
  // A movement owns the drive.
  bool Active() const { return owner_ != nullptr; }

  // Starts the controlled stop (the owner, if any, gives up the drive).
  void BeginStop();
  bool Stopping() const { return ramp_; }
  // One step of the ramp, every control period while no movement drives.
  void Step();

  void OfferRest(motion::Plan rest, double speed) { rest_.emplace(std::move(rest), speed); }
  std::optional<std::pair<motion::Plan, double>> TakeRest();
  void SetPathEndCurvature(double c) { path_end_curvature_ = c; }
  double PathEndCurvature() const { return path_end_curvature_; }

 private:
  hal::Hal& hal_;
  double max_accel_;
  const void* owner_ = nullptr;
  bool ramp_ = false;
  double ramp_speed_ = 0;
  double next_ramp_ = 0;
  std::optional<std::pair<motion::Plan, double>> rest_;
  double path_end_curvature_ = 0;
};

}  // namespace ilmr::runtime
