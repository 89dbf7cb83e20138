// Pose2: a planar pose (x, y in metres, h heading in radians, 0 = +x, positive
// counter-clockwise) and the small pure helpers the motion code shares:
// angle wrapping, distances, moving a pose along a constant-curvature arc.
#pragma once

#include <cmath>
#include <numbers>

namespace ilmr::motion {

struct Pose2 {
  double x = 0;
  double y = 0;
  double h = 0;
};

inline constexpr double kPi = std::numbers::pi;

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

inline double Distance(double ax, double ay, double bx, double by) {
  return std::hypot(ax - bx, ay - by);
}
inline double Distance(const Pose2& a, const Pose2& b) {
  return Distance(a.x, a.y, b.x, b.y);
}

// The pose after travelling `ds` metres (negative = backwards) along the
// vehicle's heading with vehicle curvature `c` (dh/ds, 1/m): the exact arc of
// the kinematic model x' = v cos h, y' = v sin h, h' = v c.
inline Pose2 AdvanceOnArc(const Pose2& p, double c, double ds) {
  const double dh = c * ds;
  if (std::abs(dh) < 1e-9) {
    return {p.x + ds * std::cos(p.h), p.y + ds * std::sin(p.h), p.h};
  }
  const double r = 1.0 / c;
  return {p.x + r * (std::sin(p.h + dh) - std::sin(p.h)),
          p.y - r * (std::cos(p.h + dh) - std::cos(p.h)), WrapAngle(p.h + dh)};
}

// Distance from point (px, py) to segment (ax, ay)–(bx, by), and the segment
// parameter u in [0, 1] of the closest point.
struct SegmentProjection {
  double distance;
  double u;
};
inline SegmentProjection ProjectOnSegment(double px, double py, double ax, double ay, double bx,
                                          double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  double u = len2 > 0 ? ((px - ax) * dx + (py - ay) * dy) / len2 : 0.0;
  u = u < 0 ? 0 : (u > 1 ? 1 : u);
  return {Distance(px, py, ax + u * dx, ay + u * dy), u};
}

// The pose expressed in the frame of `origin` (x ahead, y left).
inline Pose2 ToFrame(const Pose2& origin, const Pose2& p) {
  const double dx = p.x - origin.x, dy = p.y - origin.y;
  const double c = std::cos(origin.h), s = std::sin(origin.h);
  return {c * dx + s * dy, -s * dx + c * dy, WrapAngle(p.h - origin.h)};
}
// The inverse of ToFrame: a pose given in the frame of `origin`, in world.
inline Pose2 FromFrame(const Pose2& origin, const Pose2& rel) {
  const double c = std::cos(origin.h), s = std::sin(origin.h);
  return {origin.x + c * rel.x - s * rel.y, origin.y + s * rel.x + c * rel.y,
          WrapAngle(origin.h + rel.h)};
}

}  // namespace ilmr::motion
