// A robot backend that has published nothing and ignores what it is sent:
// the base of the tests' fake backends (override what a test needs, e.g.
// SetDrive to record commands or MotionBlocked to block motion).
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "hal/hal.h"

namespace ilmr::testing_support {

class NullBackend : public hal::RobotBackend {
 public:
  double Now() const override { return 0; }
  std::optional<hal::Reading<hal::Odometry>> LatestOdometry() const override { return {}; }
  std::optional<hal::Reading<hal::LaserScan>> LatestScan() const override { return {}; }
  std::optional<hal::Reading<hal::NavFix>> LatestFix() const override { return {}; }
  std::optional<hal::Reading<hal::BatteryState>> LatestBattery() const override { return {}; }
  std::optional<hal::Reading<std::vector<hal::TargetSighting>>> LatestTargets() const override {
    return {};
  }
  std::optional<hal::Reading<double>> LatestDevice(std::string_view) const override { return {}; }
  void SetDrive(const hal::DriveCommand&) override {}
  void SetPose(const hal::Pose&) override {}
  void Submit(hal::RequestId, const hal::Request&) override {}
  std::optional<hal::Ack> TakeAck(hal::RequestId) override { return {}; }
};

}  // namespace ilmr::testing_support
