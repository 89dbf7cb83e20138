// The HAL's checking layer over the simulator: readings pending, new and
// old; stale and non-finite readings reported once and never handed out;
// harmful drive commands and requests refused with the registry's reason.
#include "hal/hal.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim_test_util.h"
#include "tests/common/null_backend.h"

namespace ilmr::sim {
namespace {

using testing::BundledWorld;
using testing::Robot;

struct Rig {
  RobotModel model = Robot("moro");
  Simulator sim{BundledWorld("open"), model, {.seed = 1}};
  hal::Hal hal{sim, model};
};

// A backend that has published nothing yet.
using EmptyBackend = ilmr::testing_support::NullBackend;

TEST(Hal, NothingYetIsPendingNotAnError) {
  EmptyBackend b;
  hal::Hal hal(b, Robot("moro"));
  EXPECT_EQ(hal.ReadOdometry().status, hal::ReadStatus::Pending);
  EXPECT_EQ(hal.ReadScan().status, hal::ReadStatus::Pending);
  EXPECT_TRUE(hal.Reports().empty());
}

TEST(Hal, NewReadingsAreMarkedNew) {
  Rig r;
  auto a = r.hal.ReadOdometry();
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(a.is_new);
  EXPECT_FALSE(r.hal.ReadOdometry().is_new);  // same reading again
  r.sim.Advance(0.1);
  auto b = r.hal.ReadOdometry();
  EXPECT_TRUE(b.is_new);
  EXPECT_GT(b.reading->seq, a.reading->seq);
}

TEST(Hal, StaleReadingIsReportedOnceAndNotHandedOut) {
  Rig r;
  r.sim.InjectFault({hal::SensorId::Odometry, FaultKind::Freeze, 1.0, 3.0});
  r.sim.Advance(1.3);
  EXPECT_TRUE(r.hal.ReadOdometry().ok());  // 0.3 s old: still fresh enough
  r.sim.Advance(0.5);
  const auto s = r.hal.ReadOdometry();
  EXPECT_EQ(s.status, hal::ReadStatus::Stale);
  EXPECT_FALSE(s.reading.has_value());
  EXPECT_NEAR(s.age, 0.9, 1e-9);  // the last reading was at 0.9 s
  r.hal.ReadOdometry();
  ASSERT_EQ(r.hal.Reports().size(), 1u);
  EXPECT_EQ(r.hal.Reports()[0].id, DiagId::RunSensorStale);
  EXPECT_EQ(r.hal.Reports()[0].message,
            "sensor `odometry` reading is 0.90 s old; the robot is stopped");
  EXPECT_TRUE(r.hal.Faulty(hal::SensorId::Odometry));
  // After the fault it recovers, and a new fault is reported again.
  r.sim.Advance(1.5);
  EXPECT_TRUE(r.hal.ReadOdometry().ok());
  EXPECT_FALSE(r.hal.Faulty(hal::SensorId::Odometry));
}

TEST(Hal, NonFiniteReadingIsReportedAndNotHandedOut) {
  Rig r;
  r.sim.InjectFault({hal::SensorId::Scanner, FaultKind::NonFinite, 0.5, 10});
  r.sim.InjectFault({hal::SensorId::Odometry, FaultKind::NonFinite, 0.5, 10});
  r.sim.Advance(1);
  const auto s = r.hal.ReadScan();
  EXPECT_EQ(s.status, hal::ReadStatus::Invalid);
  EXPECT_FALSE(s.reading.has_value());
  EXPECT_EQ(r.hal.ReadOdometry().status, hal::ReadStatus::Invalid);
  ASSERT_EQ(r.hal.Reports().size(), 2u);
  EXPECT_EQ(r.hal.Reports()[0].id, DiagId::RunSensorNonFinite);
  EXPECT_EQ(r.hal.Reports()[0].message,
            "sensor `scanner` gave a non-finite reading; the robot is stopped");
}

// A backend that publishes what the test sets, at t = 1 s.
struct SetBackend : ilmr::testing_support::NullBackend {
  double Now() const override { return 1; }
  std::optional<hal::Reading<hal::LaserScan>> LatestScan() const override { return scan; }
  std::optional<hal::Reading<hal::BatteryState>> LatestBattery() const override { return battery; }
  std::optional<hal::Reading<hal::Odometry>> LatestOdometry() const override { return odo; }
  std::optional<hal::Reading<std::vector<hal::TargetSighting>>> LatestTargets() const override {
    return targets;
  }
  std::optional<hal::Reading<hal::LaserScan>> scan;
  std::optional<hal::Reading<hal::BatteryState>> battery;
  std::optional<hal::Reading<hal::Odometry>> odo;
  std::optional<hal::Reading<std::vector<hal::TargetSighting>>> targets;
};

hal::Reading<hal::LaserScan> ScanOf(double range, double max_range = 30) {
  hal::LaserScan s;
  s.max_range = max_range;
  s.ranges.fill(max_range);  // no echo anywhere
  s.ranges[180] = range;
  return {s, 1, 1};
}

// BAD-INPUTS H-06: a value a sensor cannot measure is invalid (unknown), not
// free; only a beam at exactly max_range means "no echo".
TEST(Hal, OutOfRangeReadingsAreInvalidNotFree) {
  SetBackend b;
  hal::Hal hal(b, Robot("moro"));  // low_battery 24 V
  b.scan = ScanOf(30);             // max_range: no echo, fine
  EXPECT_TRUE(hal.ReadScan().ok());
  b.scan = ScanOf(2.5);
  EXPECT_TRUE(hal.ReadScan().ok());
  for (double bad : {-0.5, 30.5}) {
    b.scan = ScanOf(bad);
    const auto s = hal.ReadScan();
    EXPECT_EQ(s.status, hal::ReadStatus::Invalid) << bad;
    EXPECT_TRUE(s.faulty());
    EXPECT_FALSE(s.reading.has_value());
    EXPECT_EQ(s.fault_id, DiagId::RunSensorOutOfRange);
    EXPECT_THAT(s.fault, ::testing::HasSubstr("beam 180 at"));
  }
  auto intense = ScanOf(2);
  intense.value.intensity[7] = 1.5f;
  b.scan = intense;
  EXPECT_EQ(hal.ReadScan().status, hal::ReadStatus::Invalid);

  b.battery = hal::Reading<hal::BatteryState>{{26.0, false}, 1, 1};
  EXPECT_TRUE(hal.ReadBattery().ok());
  for (double bad : {-1.0, 48.5}) {  // negative; "150 %": above twice low_battery
    b.battery = hal::Reading<hal::BatteryState>{{bad, false}, 1, 1};
    EXPECT_EQ(hal.ReadBattery().status, hal::ReadStatus::Invalid) << bad;
  }
  hal::Odometry o;
  o.distance = -1;
  b.odo = hal::Reading<hal::Odometry>{o, 1, 1};
  EXPECT_EQ(hal.ReadOdometry().status, hal::ReadStatus::Invalid);
  b.targets = hal::Reading<std::vector<hal::TargetSighting>>{
      {{.color = "red", .distance = -0.2, .width = 0.3}}, 1, 1};
  EXPECT_EQ(hal.ReadTargets().status, hal::ReadStatus::Invalid);

  // Each sensor is reported once, with what was out of range.
  ASSERT_EQ(hal.Reports().size(), 4u);
  EXPECT_EQ(hal.Reports()[0].id, DiagId::RunSensorOutOfRange);
  EXPECT_EQ(hal.Reports()[0].message,
            "sensor `scanner` gave a value out of range (beam 180 at -0.500 m, outside 0…30 m); "
            "the robot is stopped");
  EXPECT_EQ(hal.Reports()[1].message,
            "sensor `battery` gave a value out of range (battery -1.00 V, below 0); the robot is "
            "stopped");
}

TEST(Hal, DeviceReadingsByName) {
  Rig r;
  r.sim.Advance(0.1);
  const auto g = r.hal.ReadDevice("gyro");
  ASSERT_TRUE(g.ok());
  EXPECT_NEAR(g.value(), 0, 1);
  EXPECT_EQ(r.hal.ReadDevice("nosuch").status, hal::ReadStatus::Pending);
  // Each device remembers its own sequence: reading another in between does
  // not make an old reading new.
  EXPECT_TRUE(r.hal.ReadDevice("battery").is_new);
  EXPECT_FALSE(r.hal.ReadDevice("gyro").is_new);
  EXPECT_FALSE(r.hal.ReadDevice("battery").is_new);
}

TEST(Hal, HarmfulDriveCommandsAreRefused) {
  Rig r;
  EXPECT_TRUE(r.hal.Drive(0.8, -1.333));
  EXPECT_TRUE(r.hal.Drive(0.8 * (1 + 1e-15), -1.333));  // rounding at the limit is not a refusal
  const auto v = r.hal.Drive(0.9, 0);
  EXPECT_FALSE(v);
  EXPECT_EQ(v.id, DiagId::RunSpeedAboveMax);
  EXPECT_NE(v.reason.find("±0.8 m/s"), std::string::npos) << v.reason;
  EXPECT_EQ(r.hal.Drive(-0.81, 0).id, DiagId::RunSpeedAboveMax);
  EXPECT_EQ(r.hal.Drive(0.3, 1.5).id, DiagId::RunCurvatureAboveMax);
  EXPECT_EQ(r.hal.Drive(std::nan(""), 0).id, DiagId::RunSpeedAboveMax);
  EXPECT_EQ(r.hal.Drive(0.1, INFINITY).id, DiagId::RunCurvatureAboveMax);
  // The refused commands never reached the robot.
  EXPECT_NEAR(r.sim.Drive().speed, 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(r.sim.Drive().curvature, -1.333);
  EXPECT_EQ(r.hal.Reports().size(), 5u);
  r.hal.Stop();
  EXPECT_DOUBLE_EQ(r.sim.Drive().speed, 0);
}

TEST(Hal, WorkpartnerLimitsComeFromItsModel) {
  RobotModel m = Robot("workpartner");
  Simulator sim(BundledWorld("yard"), m, {.seed = 1});
  hal::Hal hal(sim, m);
  EXPECT_TRUE(hal.Drive(0.6, 0.25));
  EXPECT_EQ(hal.Drive(0.3, 0.3).id, DiagId::RunCurvatureAboveMax);
  EXPECT_EQ(hal.Drive(0.7, 0).id, DiagId::RunSpeedAboveMax);
}

TEST(Hal, RequestsAreCheckedThenAcknowledged) {
  RobotModel m = Robot("workpartner");
  Simulator sim(BundledWorld("yard"), m, {.seed = 1});
  hal::Hal hal(sim, m);
  hal::RequestId id = 0;
  hal::Request pose{hal::RequestKind::BodyPose, "", 0, 10.0, 20.0, 0.5};
  ASSERT_TRUE(hal.Submit(pose, &id));
  EXPECT_FALSE(hal.PollAck(id).has_value());
  sim.Advance(1.1);
  auto ack = hal.PollAck(id);
  ASSERT_TRUE(ack.has_value());
  EXPECT_TRUE(ack->ok);
  EXPECT_NEAR(hal.ReadDevice("pitch").value(), 20, 1e-12);
  // Out of the model's body-pose range.
  hal::Request bad{hal::RequestKind::BodyPose, "", 0, 45.0, {}, {}};
  const auto v = hal.Submit(bad, &id);
  EXPECT_FALSE(v);
  EXPECT_EQ(v.id, DiagId::RunValueOutOfRange);
  EXPECT_NE(v.reason.find("roll"), std::string::npos);
  // locmode and manipulate keywords, movemode identifiers.
  EXPECT_TRUE(hal.Submit({hal::RequestKind::LocMode, "odo", 0, {}, {}, {}}, &id));
  EXPECT_EQ(hal.Submit({hal::RequestKind::LocMode, "sonar", 0, {}, {}, {}}, &id).id,
            DiagId::RunInputRefused);
  EXPECT_EQ(hal.Submit({hal::RequestKind::Manipulate, "juggle", 0, {}, {}, {}}, &id).id,
            DiagId::RunInputRefused);
  EXPECT_TRUE(hal.Submit({hal::RequestKind::MoveMode, "rolking", 4, {}, {}, {}}, &id));
  EXPECT_FALSE(hal.Submit({hal::RequestKind::MoveMode, "flying", 9, {}, {}, {}}, &id));
}

TEST(Hal, ActuatorValuesWithinTheirRange) {
  RobotModel m = Robot("workpartner");
  Simulator sim(BundledWorld("yard"), m, {.seed = 1});
  hal::Hal hal(sim, m);
  const DeviceSpec* ptu = m.FindDevice("ptu");
  ASSERT_NE(ptu, nullptr);
  hal::RequestId id = 0;
  EXPECT_TRUE(hal.Submit({hal::RequestKind::Actuator, "ptu", ptu->max, {}, {}, {}}, &id));
  const auto v = hal.Submit({hal::RequestKind::Actuator, "ptu", ptu->max + 1, {}, {}, {}}, &id);
  EXPECT_EQ(v.id, DiagId::RunValueOutOfRange);
  EXPECT_EQ(hal.Submit({hal::RequestKind::Actuator, "warpdrive", 1, {}, {}, {}}, &id).id,
            DiagId::RunInputRefused);
}

TEST(Hal, LocateRefusesNonFinitePoses) {
  Rig r;
  EXPECT_FALSE(r.hal.Locate({std::nan(""), 0, 0}));
  EXPECT_TRUE(r.hal.Locate({1, 2, 0}));
  EXPECT_DOUBLE_EQ(r.sim.DeadReckoning().x, 1);
}

}  // namespace
}  // namespace ilmr::sim
