// The three vehicle models of the simulator (see vehicle.h for the chain of
// limits every drive command goes through).
#include "simulator/vehicle.h"

#include <algorithm>
#include <cmath>

#include "grammar/geometry.h"
#include "model/body.h"

namespace ilmr::sim {

namespace {
double Param(const RobotModel& m, const char* name, double fallback) {
  auto it = m.parameters.find(name);
  return it != m.parameters.end() && std::isfinite(it->second) && it->second > 0 ? it->second
                                                                                 : fallback;
}

// Moves `value` towards `target` by at most `step`.
double Approach(double value, double target, double step) {
  if (target > value) return std::min(target, value + step);
  return std::max(target, value - step);
}
}  // namespace

VehicleParams VehicleParams::FromModel(const RobotModel& m) {
  VehicleParams p;
  p.kind = m.vehicle;
  p.max_speed = m.max_speed;
  p.max_accel = m.max_accel;
  p.max_decel = Param(m, "max_decel", 1.5 * m.max_accel);
  p.max_curvature = m.max_curvature;
  p.curinc = m.curinc;
  p.steering_lag = m.steering_lag;
  p.length = m.robot_length;
  p.width = m.robot_width;
  p.wheelbase = Param(m, "wheelbase", 0.65 * m.robot_length);
  p.half_articulated = hal::ArticulationHalf(m);
  p.track = Param(m, "track", 0.8 * m.robot_width);
  p.footprint_offset = hal::FootprintOffset(m);
  return p;
}

double CurvatureOfSteer(const VehicleParams& p, double steer) {
  switch (p.kind) {
    case VehicleKind::FrontSteered:
      return std::tan(steer) / p.wheelbase;
    // Equal halves: c = sin φ / (l (1 + cos φ)) = tan(φ/2) / l.
    case VehicleKind::Articulated:
      return std::tan(steer / 2) / p.half_articulated;
    case VehicleKind::DiffDrive:
      return steer;
  }
  return steer;
}

double SteerOfCurvature(const VehicleParams& p, double c) {
  switch (p.kind) {
    case VehicleKind::FrontSteered:
      return std::atan(c * p.wheelbase);
    case VehicleKind::Articulated:
      return 2 * std::atan(c * p.half_articulated);
    case VehicleKind::DiffDrive:
      return c;
  }
  return c;
}

VehicleState StepVehicle(const VehicleParams& p, const VehicleState& s,
                         const hal::DriveCommand& cmd, double dt) {
  VehicleState n = s;
  const double c_goal = std::isfinite(cmd.curvature)
                            ? std::clamp(cmd.curvature, -p.max_curvature, p.max_curvature)
                            : s.curvature_cmd;
  n.curvature_cmd = Approach(s.curvature_cmd, c_goal, p.curinc * dt);
  const double steer_goal = SteerOfCurvature(p, n.curvature_cmd);
  const double k = p.steering_lag > 0 ? 1 - std::exp(-dt / p.steering_lag) : 1;
  n.steer = s.steer + (steer_goal - s.steer) * k;
  // The lag acts on the vehicle's own (nonlinear) steering variable; the
  // curvature it gives is held to curinc as well.
  n.curvature = Approach(s.curvature, CurvatureOfSteer(p, n.steer), p.curinc * dt);
  n.steer = SteerOfCurvature(p, n.curvature);

  const double v_goal =
      std::isfinite(cmd.speed) ? std::clamp(cmd.speed, -p.max_speed, p.max_speed) : 0;
  const bool braking = std::abs(v_goal) < std::abs(s.speed) || v_goal * s.speed < 0;
  n.speed = Approach(s.speed, v_goal, (braking ? p.max_decel : p.max_accel) * dt);

  // Integrate with the mean speed of the step (exact arc at constant c).
  const double v = 0.5 * (s.speed + n.speed);
  const double ds = v * dt;
  double dh = ds * n.curvature;
  if (p.kind == VehicleKind::Articulated) {
    // The front body also swings when the joint moves: h' = (v sin φ + l φ') / (l (1 + cos φ)).
    const double l = p.half_articulated;
    dh = (ds * std::sin(n.steer) + l * (n.steer - s.steer)) / (l * (1 + std::cos(n.steer)));
  }
  const double hm = s.pose.h + dh / 2;
  n.pose.x = s.pose.x + ds * std::cos(hm);
  n.pose.y = s.pose.y + ds * std::sin(hm);
  n.pose.h = WrapAngle(s.pose.h + dh);
  n.distance = s.distance + std::abs(ds);
  n.heading_rate = dt > 0 ? dh / dt : 0;
  return n;
}

Rect Footprint(const VehicleParams& p, const hal::Pose& pose) {
  const Vec2 c{pose.x + p.footprint_offset * std::cos(pose.h),
               pose.y + p.footprint_offset * std::sin(pose.h)};
  return Rect{c, pose.h, p.length / 2, p.width / 2};
}

}  // namespace ilmr::sim
