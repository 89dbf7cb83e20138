// The small pure helpers the motion code shares on the one planar pose of
// grammar/geometry.h (Pose2 is its name here; x, y in metres, h heading in
// radians, 0 = +x, positive counter-clockwise): distances, moving a pose
// along a constant-curvature arc, frames, segments. π, the angle wrap and
// degree conversions are geometry.h's.
#pragma once

#include <cmath>

#include "grammar/geometry.h"

namespace ilmr::motion {

using Pose2 = ilmr::Pose;
using ilmr::Deg2Rad;
using ilmr::kPi;
using ilmr::Rad2Deg;
using ilmr::WrapAngle;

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

// The frame transforms are grammar/geometry.h's, also as motion::.
using ilmr::FromFrame;
using ilmr::ToFrame;

}  // namespace ilmr::motion
