// A ROS 2 robot as a RobotStack's body (`ilmr-run --robot-bus ros2`): the
// robot moves on by itself on the wall clock, so a tick passes nothing on;
// there is no ground truth — what the tools show is the odometry, in the
// odometry's frame — and no contacts are known.
#pragma once

#include <fmt/format.h>

#include "host/body.h"
#include "ros2/ros2_backend.h"

namespace ilmr::host {

class BusBody final : public Body {
 public:
  explicit BusBody(ros2::Ros2Backend& bus) : bus_(bus) {}

  hal::RobotBackend& Backend() override { return bus_; }
  void Advance(double /*dt*/) override {}
  bool HasTruth() const override { return false; }
  std::optional<BodyState> State() const override {
    const auto odo = bus_.LatestOdometry();
    if (!odo) return std::nullopt;
    const hal::Odometry& o = odo->value;
    return BodyState{o.pose, o.speed, o.curvature, o.distance};
  }
  void StopNow() override { bus_.StopNow(); }
  std::string LinkStats() const override {
    const ros2::BusStats st = bus_.Stats();
    return fmt::format("[odom {} scan {} cmd {}]", st.odometry, st.scans, st.cmd_sent);
  }
  std::vector<std::string> Warnings() const override { return bus_.Warnings(); }

  ros2::Ros2Backend& Bus() { return bus_; }

 private:
  ros2::Ros2Backend& bus_;
};

}  // namespace ilmr::host
