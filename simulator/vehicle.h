// Vehicle kinematics of the simulator: moro (front wheel steered and driven),
// workpartner (articulated) and diffdrive. Each takes the HAL's drive command
// (speed, curvature) through the same chain, so that tracking is not
// trivially perfect:
//   commanded curvature → clipped to ±max_curvature → rate-limited to curinc
//   (1/m/s) → converted to the vehicle's own steering variable (front wheel
//   angle, articulation angle, or the wheel-speed difference) → first-order
//   lag with time constant steering_lag → the actual curvature;
//   commanded speed → clipped to ±max_speed → acceleration-limited (max_accel,
//   braking max_decel).
// The reference point (whose pose the HAL reports) is the rear axle centre
// for moro, the front axle centre for workpartner and the axle centre for
// diffdrive. Parameters come from the robot model; the extra geometry has
// defaults derived from robot_length/width and may be given in [PARAMETERS]
// (docs/SIMULATOR.md lists them). Pure functions: no world, no noise.
#pragma once

#include "hal/hal.h"
#include "model/robot_model.h"
#include "simulator/geometry.h"

namespace ilmr::sim {

struct VehicleParams {
  VehicleKind kind = VehicleKind::FrontSteered;
  double max_speed = 0.8;          // m/s
  double max_accel = 0.5;          // m/s²
  double max_decel = 0.75;         // m/s², braking
  double max_curvature = 1.333;    // 1/m
  double curinc = 1.0;             // 1/m/s
  double steering_lag = 0.1;       // s
  double wheelbase = 0.78;         // m, front steered: rear axle to front wheel
  double half_articulated = 0.55;  // m, articulated: joint to each axle
  double track = 0.5;              // m, distance between the odometry wheels
  double length = 1.2;             // m, footprint
  double width = 0.6;              // m, footprint
  double footprint_offset = 0.36;  // m, footprint centre ahead of the reference point

  // The robot model's values; a [PARAMETERS] entry wheelbase, articulation,
  // track, footprint_offset or max_decel overrides the derived default.
  static VehicleParams FromModel(const RobotModel& model);
};

struct VehicleState {
  hal::Pose pose;
  double speed = 0;          // m/s of the reference point
  double curvature = 0;      // 1/m, actual (what the vehicle drives now)
  double curvature_cmd = 0;  // 1/m, the rate-limited command before the lag
  double steer = 0;          // the steering variable: rad (wheel, joint) or 1/m (diffdrive)
  double distance = 0;       // m, total |ds|
  double heading_rate = 0;   // rad/s, of the reference body
};

// The state after dt seconds of `cmd`. Deterministic and pure.
VehicleState StepVehicle(const VehicleParams& p, const VehicleState& s,
                         const hal::DriveCommand& cmd, double dt);

// The curvature a steering value gives at steady state, and its inverse.
double CurvatureOfSteer(const VehicleParams& p, double steer);
double SteerOfCurvature(const VehicleParams& p, double curvature);

// The robot's footprint rectangle (robot_length × robot_width) at a pose.
Rect Footprint(const VehicleParams& p, const hal::Pose& pose);

}  // namespace ilmr::sim
