// The robot under a RobotStack: the backend the HAL reads and writes, and
// what the host needs beyond the HAL's view — how one tick passes, the
// contacts, and what the tools show of the robot (the ground truth where
// there is one, else the odometry). The simulator is one body (SimBody,
// host/sim_body.h), a ROS 2 robot another (BusBody, host/bus_body.h).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "hal/hal.h"

namespace ilmr::host {

// What the tools show of the robot: its pose (world frame: the plot's and
// the trace's), speed and curvature, and the distance it drove.
struct BodyState {
  hal::Pose pose;
  double speed = 0;      // m/s
  double curvature = 0;  // 1/m
  double distance = 0;   // m
};

class Body {
 public:
  virtual ~Body() = default;
  virtual hal::RobotBackend& Backend() = 0;
  const hal::RobotBackend& Backend() const { return const_cast<Body*>(this)->Backend(); }

  // One tick passes: the simulator advances its virtual time by `dt`; a
  // real robot moves on by itself (the pacer waits on the wall clock).
  virtual void Advance(double dt) = 0;

  // Whether State() is the ground truth (the simulator) or what the robot
  // measures of itself (a real robot: the odometry).
  virtual bool HasTruth() const = 0;
  // nullopt before a real robot published its first odometry.
  virtual std::optional<BodyState> State() const = 0;
  // The true pose in the runtime's (dead-reckoning) frame, for the reports'
  // true deviation; nullopt without a ground truth. Nothing steers by it.
  virtual std::optional<hal::Pose> TrueNavPose() const { return std::nullopt; }
  // A pose of the runtime's frame in the world frame of State().
  virtual hal::Pose NavToWorld(const hal::Pose& p) const { return p; }

  // Contacts of the body with anything so far (0 where they are not known).
  virtual size_t Contacts() const { return 0; }
  // The robot's own immediate stop, after the controlled stop failed or was
  // cut short (ROS 2: a zero twist now). The simulator needs none.
  virtual void StopNow() {}
  // The link's counters for the progress line (ROS 2: messages in and out).
  virtual std::string LinkStats() const { return {}; }
  // What the robot's link said in passing (ROS 2 warnings), for the notes.
  virtual std::vector<std::string> Warnings() const { return {}; }
};

}  // namespace ilmr::host
