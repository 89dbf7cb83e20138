// The planar pose and its angle conventions, for every layer: a variable's
// x, y (metres) and h (radians, 0 = +x, positive counter-clockwise) fields
// are a Pose (grammar/fields.def), the HAL reports and takes Poses, the VM
// hands them to commands, the runtime's motion code and the simulator
// compute with them. One type, one π, one angle wrap; the motion-specific
// helpers (arcs, frames, segments) are runtime/pose2.h.
#pragma once

#include <cmath>
#include <numbers>

namespace ilmr {

struct Pose {
  double x = 0;
  double y = 0;
  double h = 0;  // radians
};

inline constexpr double kPi = std::numbers::pi;
// Degrees per radian: the display unit of headings (traces, reports).
inline constexpr double kDegPerRad = 180.0 / kPi;

// The angle in (−π, π].
inline double WrapAngle(double a) {
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

inline double Deg2Rad(double d) {
  return d * kPi / 180.0;
}
inline double Rad2Deg(double r) {
  return r * 180.0 / kPi;
}

}  // namespace ilmr
