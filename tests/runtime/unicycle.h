// A kinematic unicycle with a curvature-rate limit, a first-order steering
// lag and an acceleration limit: the test vehicle for the runtime's motion
// code (the simulator's vehicles are not a dependency of runtime tests).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "runtime/path_follower.h"

namespace ilmr::motion::testing {

struct VehicleParams {
  double max_curvature = 1.333;
  double curinc = 1.0;        // 1/m/s
  double steering_lag = 0.1;  // s
  double max_accel = 0.5;     // m/s²
};

struct Unicycle {
  VehicleParams p;
  Pose2 pose;
  double v = 0;
  double c = 0;
  double c_lag = 0;  // lagged steering demand

  // Advances dt seconds in `substeps` steps with the command held.
  void Step(const MotionCommand& cmd, double dt, int substeps = 10) {
    const double h = dt / substeps;
    const double demand = std::clamp(cmd.curvature, -p.max_curvature, p.max_curvature);
    for (int i = 0; i < substeps; ++i) {
      c_lag += (demand - c_lag) * std::min(1.0, h / std::max(p.steering_lag, 1e-6));
      c += std::clamp(c_lag - c, -p.curinc * h, p.curinc * h);
      v += std::clamp(cmd.speed - v, -p.max_accel * h * 1.001, p.max_accel * h * 1.001);
      pose = AdvanceOnArc(pose, c, v * h);
    }
  }
  VehicleState State() const { return {pose, v, c}; }
};

struct DriveResult {
  bool done = false;
  double max_deviation = 0;
  std::vector<MotionCommand> commands;
  std::vector<Pose2> poses;
  Pose2 final_pose;
};

// Runs a follower on the vehicle until it ends or `max_time` passes.
inline DriveResult Drive(Unicycle& car, PathFollower& f, double max_time = 120) {
  DriveResult r;
  const double dt = 0.1;
  for (double t = 0; t < max_time && f.status() == FollowStatus::Running; t += dt) {
    const MotionCommand cmd = f.Tick(car.State());
    r.commands.push_back(cmd);
    car.Step(cmd, dt);
    r.poses.push_back(car.pose);
  }
  r.done = f.status() == FollowStatus::Done;
  r.max_deviation = f.max_deviation();
  r.final_pose = car.pose;
  return r;
}

inline FollowerConfig ConfigFor(const VehicleParams& v, double max_speed = 0.8) {
  FollowerConfig c;
  c.controller.curinc = v.curinc;
  c.controller.max_curvature = v.max_curvature;
  c.speed = {max_speed, v.max_accel, 0.1};
  c.plan = {v.max_curvature, kRefSpacing};
  return c;
}

}  // namespace ilmr::motion::testing
