// Vehicle kinematics: straight lines, circles of the commanded radius, the
// curvature-rate limit, the steering lag, acceleration limits and diffdrive
// turning on the spot.
#include "simulator/vehicle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim_test_util.h"

namespace ilmr::sim {
namespace {

using testing::Robot;

VehicleState Drive(const VehicleParams& p, VehicleState s, hal::DriveCommand cmd, double seconds,
                   double dt = 0.01) {
  for (int i = 0; i < static_cast<int>(std::lround(seconds / dt)); ++i)
    s = StepVehicle(p, s, cmd, dt);
  return s;
}

TEST(Vehicle, StraightLineForEachVehicle) {
  for (const char* name : {"moro", "workpartner", "diffdrive"}) {
    const VehicleParams p = VehicleParams::FromModel(Robot(name));
    const VehicleState s = Drive(p, {}, {0.3, 0}, 20);
    EXPECT_NEAR(s.speed, 0.3, 1e-9) << name;
    EXPECT_NEAR(s.pose.y, 0, 1e-9) << name;
    EXPECT_NEAR(s.pose.h, 0, 1e-9) << name;
    // Accelerating at max_accel costs v²/(2a) of distance against 0.3·t.
    EXPECT_NEAR(s.pose.x, 0.3 * 20 - 0.09 / (2 * p.max_accel), 0.01) << name;
  }
}

TEST(Vehicle, ConstantCurvatureGivesItsCircle) {
  struct Case {
    const char* robot;
    double c;
  };
  for (const Case& k :
       {Case{"moro", 0.6}, Case{"moro", 1.2}, Case{"workpartner", 0.25}, Case{"diffdrive", 2.0}}) {
    const VehicleParams p = VehicleParams::FromModel(Robot(k.robot));
    VehicleState s = Drive(p, {}, {0.2, k.c}, 10);  // settle on the circle
    double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
    const double lap = 2 * std::numbers::pi / (0.2 * k.c);
    for (int i = 0; i < static_cast<int>(lap / 0.01) + 1; ++i) {
      s = StepVehicle(p, s, {0.2, k.c}, 0.01);
      lo_x = std::min(lo_x, s.pose.x), hi_x = std::max(hi_x, s.pose.x);
      lo_y = std::min(lo_y, s.pose.y), hi_y = std::max(hi_y, s.pose.y);
    }
    EXPECT_NEAR((hi_x - lo_x) / 2, 1 / k.c, 0.01 / k.c) << k.robot << " c=" << k.c;
    EXPECT_NEAR((hi_y - lo_y) / 2, 1 / k.c, 0.01 / k.c) << k.robot << " c=" << k.c;
    EXPECT_NEAR(s.curvature, k.c, 1e-6);
  }
}

TEST(Vehicle, CurvatureIsClippedToTheMaximum) {
  const VehicleParams p = VehicleParams::FromModel(Robot("workpartner"));
  const VehicleState s = Drive(p, {}, {0.3, 5.0}, 20);
  EXPECT_NEAR(s.curvature, 0.25, 1e-6);
}

TEST(Vehicle, CurvatureRateLimitRespected) {
  for (const char* name : {"moro", "workpartner", "diffdrive"}) {
    const VehicleParams p = VehicleParams::FromModel(Robot(name));
    VehicleState s;
    double max_rate = 0;
    for (int i = 0; i < 300; ++i) {
      const double c = i < 150 ? p.max_curvature : -p.max_curvature;
      const VehicleState n = StepVehicle(p, s, {0.3, c}, 0.01);
      max_rate = std::max(max_rate, std::abs(n.curvature - s.curvature) / 0.01);
      s = n;
    }
    EXPECT_LE(max_rate, p.curinc * 1.0001) << name;
    EXPECT_GT(max_rate, p.curinc * 0.5) << name;  // it does use the rate it has
  }
}

TEST(Vehicle, SteeringLagIsVisible) {
  const VehicleParams p = VehicleParams::FromModel(Robot("moro"));
  // The rate-limited command reaches 0.5 after 0.5 s; the actual curvature
  // trails it by about curinc × steering_lag.
  VehicleState s = Drive(p, {}, {0.3, 0.5}, 0.4);
  EXPECT_NEAR(s.curvature_cmd, 0.4, 1e-9);
  EXPECT_LT(s.curvature, s.curvature_cmd - 0.5 * p.curinc * p.steering_lag);
  s = Drive(p, s, {0.3, 0.5}, 2);
  EXPECT_NEAR(s.curvature, 0.5, 1e-4);
}

TEST(Vehicle, AccelerationAndBrakingLimits) {
  const VehicleParams p = VehicleParams::FromModel(Robot("moro"));
  VehicleState s = Drive(p, {}, {0.8, 0}, 0.5);
  EXPECT_NEAR(s.speed, 0.5 * p.max_accel, 1e-9);
  s = Drive(p, s, {0.8, 0}, 5);
  s = Drive(p, s, {0, 0}, 0.2);
  EXPECT_NEAR(s.speed, 0.8 - 0.2 * p.max_decel, 1e-9);
  s = Drive(p, {}, {-0.4, 0}, 5);
  EXPECT_NEAR(s.speed, -0.4, 1e-9);
  EXPECT_LT(s.pose.x, -1);  // reversing goes backwards
}

TEST(Vehicle, DiffdriveTurnsOnTheSpot) {
  const VehicleParams p = VehicleParams::FromModel(Robot("diffdrive"));
  VehicleState s;
  double total = 0, reach = 0;
  for (int i = 0; i < 3000 && total < 2 * std::numbers::pi; ++i) {
    const VehicleState n = StepVehicle(p, s, {0.1, p.max_curvature}, 0.01);
    total += std::abs(std::remainder(n.pose.h - s.pose.h, 2 * std::numbers::pi));
    reach = std::max(reach, std::hypot(n.pose.x, n.pose.y));
    s = n;
  }
  EXPECT_GE(total, 2 * std::numbers::pi);
  // A full turn inside a circle smaller than the robot's own footprint.
  EXPECT_LT(reach, 2.0 / p.max_curvature + 0.05);
  EXPECT_LT(reach, p.length);
}

TEST(Vehicle, ArticulatedBodySwingsWhenSteeringAtStandstill) {
  const VehicleParams p = VehicleParams::FromModel(Robot("workpartner"));
  const VehicleState s = Drive(p, {}, {0, 0.25}, 3);
  EXPECT_NEAR(s.pose.x, 0, 1e-12);
  EXPECT_GT(s.pose.h, 0.05);  // the front body turned with the joint
  EXPECT_NEAR(s.curvature, 0.25, 1e-3);
}

TEST(Vehicle, FootprintIsTheRobotRectangle) {
  const VehicleParams p = VehicleParams::FromModel(Robot("moro"));
  const Rect r = Footprint(p, {1, 2, std::numbers::pi / 2});
  EXPECT_DOUBLE_EQ(r.half_length * 2, 1.2);
  EXPECT_DOUBLE_EQ(r.half_width * 2, 0.6);
  EXPECT_NEAR(r.center.x, 1, 1e-12);
  EXPECT_NEAR(r.center.y, 2 + p.footprint_offset, 1e-12);
}

}  // namespace
}  // namespace ilmr::sim
