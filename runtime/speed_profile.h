// The speed profile of a movement: the speed magnitude for the next
// controller period, accelerating towards the set speed and decelerating so
// the robot stops at the end of the path, never changing by more than
// max_accel·Δt per period (a halt is a deceleration, never a jump to zero).
#pragma once

#include <algorithm>
#include <cmath>

namespace ilmr::motion {

struct SpeedLimits {
  double max_speed = 0.8;  // m/s
  double max_accel = 0.5;  // m/s²
  double dt = 0.1;         // s
};

// Next speed magnitude from `v_now` (≥ 0) towards `v_set` (≥ 0) with
// `remaining` metres to the stop. Near the end it keeps a creep speed of at
// most max_accel·Δt so the end is reached (and from it one period stops).
inline double NextSpeed(double v_now, double v_set, double remaining, const SpeedLimits& lim) {
  const double dv = lim.max_accel * lim.dt;
  const double target = std::clamp(v_set, 0.0, lim.max_speed);
  // Braking distance under constant deceleration, measured one period ahead.
  const double r = std::max(0.0, remaining - v_now * lim.dt);
  const double v_stop = std::max(std::sqrt(2 * lim.max_accel * r), std::min(target, dv));
  const double want = std::min(target, v_stop);
  return std::clamp(want, std::max(0.0, v_now - dv), v_now + dv);
}

}  // namespace ilmr::motion
