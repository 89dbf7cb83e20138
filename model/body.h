// Where a robot's body is relative to its reference point (the point whose
// pose odometry reports): the simulator's footprint and the runtime's
// "measured from the robot's front" (approach, followtarget, findtarget)
// read the same numbers from the robot model, so they cannot disagree.
//   reference point: moro the rear axle centre, workpartner the front axle
//   centre, diffdrive the axle centre (docs/SIMULATOR.md, Vehicles).
#pragma once

#include <cmath>

#include "model/robot_model.h"

namespace ilmr::hal {

// An articulated body's half length, axle to joint (m): the model's
// `articulation`, else 0.25 × length.
inline double ArticulationHalf(const RobotModel& m) {
  auto a = m.parameters.find("articulation");
  return a != m.parameters.end() && std::isfinite(a->second) && a->second > 0
             ? a->second
             : 0.25 * m.robot_length;
}

// The footprint centre ahead of the reference point (m): the model's
// `footprint_offset`, else moro 0.3 × length, workpartner −articulation
// (default 0.25 × length), diffdrive 0.
inline double FootprintOffset(const RobotModel& m) {
  auto it = m.parameters.find("footprint_offset");
  if (it != m.parameters.end() && std::isfinite(it->second)) return it->second;
  switch (m.vehicle) {
    case VehicleKind::FrontSteered:
      return 0.3 * m.robot_length;
    case VehicleKind::Articulated:
      return -ArticulationHalf(m);
    case VehicleKind::DiffDrive:
      return 0;
  }
  return 0;
}

// The front of the body ahead of the reference point (m).
inline double FrontOffset(const RobotModel& m) {
  return FootprintOffset(m) + m.robot_length / 2;
}

}  // namespace ilmr::hal
