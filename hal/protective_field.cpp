// The protective field's geometry (protective_field.h).
#include "hal/protective_field.h"

#include <algorithm>
#include <cmath>

#include "model/body.h"

namespace ilmr::hal {
namespace {
// Travel between two tested poses of the swept footprint (m of the
// reference point's arc): fine enough for the margin.
constexpr double kSweepStep = 0.01;
// Below this curvature (1/m) the way ahead is straight.
constexpr double kStraight = 1e-6;
}  // namespace

FieldConfig FieldConfigFrom(const RobotModel& m) {
  FieldConfig c;
  c.on = m.field != 0;
  c.margin = m.field_margin;
  c.side = m.field_side;
  c.reaction = m.field_reaction;
  c.hold = m.field_hold;
  c.timeout = m.stall_timeout;
  c.accel = m.max_accel;
  // The vehicle brakes at max_decel (the simulator's default 1.5 x max_accel,
  // docs/SIMULATOR.md); the field never asks for more.
  auto it = m.parameters.find("max_decel");
  c.brake = it != m.parameters.end() && std::isfinite(it->second) && it->second > 0
                ? std::max(it->second, m.max_accel)
                : 1.5 * m.max_accel;
  const double front = FrontOffset(m);
  c.front = front;
  c.rear = m.robot_length - front;
  c.half_width = m.robot_width / 2;
  return c;
}

double StopDistance(const FieldConfig& c, double v) {
  v = std::abs(v);
  return v * c.reaction + v * v / (2 * c.brake) + c.margin;
}

double AllowedSpeed(const FieldConfig& c, double free) {
  const double room = free - c.margin;
  if (room <= 0) return 0;
  // v t + v^2 / 2a = room
  const double t = c.reaction, a = c.brake;
  return a * (-t + std::sqrt(t * t + 2 * room / a));
}

namespace {
bool Under(const FieldConfig& c, double side, double x, double y) {
  return x <= c.front + side && x >= -c.rear - side && std::abs(y) <= c.half_width + side;
}
}  // namespace

double FreeTravel(const FieldConfig& c, std::span<const FieldPoint> points, double curvature,
                  int dir, double reach) {
  if (dir == 0 || reach <= 0) return reach;
  const double sgn = dir > 0 ? 1.0 : -1.0;
  const double lead = dir > 0 ? c.front : c.rear;  // the body's end that leads
  const double w = c.half_width + c.side;
  // Farthest a point can be from the reference point and still be reached.
  const double far = reach + std::hypot(std::max(c.front, c.rear) + c.side, w);
  double free = reach;
  for (const FieldPoint& p : points) {
    if (std::hypot(p.x, p.y) > far) continue;
    // Beside the body already (under the widening only): it counts when the
    // body itself would reach it.
    const double side = Under(c, c.side, p.x, p.y) ? 0.0 : c.side;
    if (Under(c, 0, p.x, p.y)) return 0;
    if (std::abs(curvature) < kStraight) {
      // Straight: the leading edge meets the point after x - lead.
      if (std::abs(p.y) > c.half_width + side) continue;
      const double ahead = sgn * p.x - lead - side;
      if (ahead >= 0) free = std::min(free, ahead);
      continue;
    }
    // On an arc: the body turns about the centre (0, 1/k); test the point in
    // the body's frame at each step of travel up to what is already free.
    const double k = curvature;
    const double cy = 1 / k;
    const double r = std::hypot(p.x, p.y - cy);
    const double outer = std::hypot(std::max(c.front, c.rear) + side, std::abs(cy) + w);
    const double inner = std::max(0.0, std::abs(cy) - w);
    if (r > outer || (r < inner && std::abs(cy) > w)) continue;
    for (double s = kSweepStep; s < free; s += kSweepStep) {
      const double phi = k * sgn * s;
      // The point in the frame of the body after it turned by phi about the
      // centre: rotate by -phi about (0, cy).
      const double dx = p.x, dy = p.y - cy;
      const double cs = std::cos(phi), sn = std::sin(phi);
      const double bx = cs * dx + sn * dy;
      const double by = -sn * dx + cs * dy + cy;
      if (Under(c, side, bx, by)) {
        free = s;
        break;
      }
    }
  }
  return free;
}

}  // namespace ilmr::hal
