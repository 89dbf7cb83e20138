// The planar pose and its angle conventions, for every layer: a variable's
// x, y (metres) and h (radians, 0 = +x, positive counter-clockwise) fields
// are a Pose (grammar/fields.def), the HAL reports and takes Poses, the VM
// hands them to commands, the runtime's motion code and the simulator
// compute with them. One type, one π, one angle wrap, one pair of frame
// transforms; the motion-specific helpers (arcs, segments) are runtime/pose2.h.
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

// Frames. A pose given in the frame of `origin` (x ahead, y left), in the
// frame `origin` is in: origin ∘ rel.
inline Pose FromFrame(const Pose& origin, const Pose& rel) {
  const double c = std::cos(origin.h), s = std::sin(origin.h);
  return {origin.x + c * rel.x - s * rel.y, origin.y + s * rel.x + c * rel.y,
          WrapAngle(origin.h + rel.h)};
}
// The pose `p` expressed in the frame of `origin` (the inverse of FromFrame).
inline Pose ToFrame(const Pose& origin, const Pose& p) {
  const double dx = p.x - origin.x, dy = p.y - origin.y;
  const double c = std::cos(origin.h), s = std::sin(origin.h);
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(p.h - origin.h)};
}
// The inverse transform: FromFrame(a, Inverse(a)) is the identity.
inline Pose Inverse(const Pose& a) {
  const double c = std::cos(a.h), s = std::sin(a.h);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, WrapAngle(-a.h)};
}

}  // namespace ilmr
