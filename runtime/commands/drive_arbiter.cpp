// Who drives the robot, and the stop ramp (drive_arbiter.h).
#include "runtime/commands/drive_arbiter.h"

#include <algorithm>
#include <cmath>

namespace ilmr::runtime {
namespace {
constexpr double kRampRoundOff = 1e-9;  // of one step
}  // namespace

void DriveArbiter::Take(const void* owner) {
  owner_ = owner;
  ramp_ = false;
}

void DriveArbiter::Release(const void* owner) {
  if (owner_ == owner) owner_ = nullptr;
}

void DriveArbiter::BeginStop() {
  owner_ = nullptr;
  if (ramp_) return;
  ramp_ = true;
  ramp_speed_ = hal_.LastDrive().speed;
  next_ramp_ = hal_.Now();
}

std::optional<std::pair<motion::Plan, double>> DriveArbiter::TakeRest() {
  auto r = std::move(rest_);
  rest_.reset();
  return r;
}

// The controlled stop: the commanded speed falls by max_accel per second.
void DriveArbiter::Step() {
  if (!ramp_ || owner_ != nullptr || hal_.Now() + 1e-9 < next_ramp_) return;
  next_ramp_ = hal_.Now() + kControlPeriod;
  const double dv = max_accel_ * kControlPeriod;
  // What rounding leaves of a speed that is a whole number of steps is zero,
  // not one more control period at 1e-17 m/s.
  double mag = std::abs(ramp_speed_) - dv;
  if (mag < kRampRoundOff * dv) mag = 0;
  ramp_speed_ = std::copysign(mag, ramp_speed_);
  if (!hal_.Drive(ramp_speed_, hal_.LastDrive().curvature)) hal_.Stop();
  if (mag <= 0) ramp_ = false;
}

}  // namespace ilmr::runtime
