// The HAL's checking layer over the simulator: readings pending, new and
// old; stale and non-finite readings reported once and never handed out;
// harmful drive commands and requests refused with the registry's reason.
#include "hal/hal.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <vector>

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

// fuzz_image (2026-12-25): locate(0, -1.9e289, 0) was taken, and the 91 m
// gotorelxy after it sampled a Bezier 1e277 m long (a double's step there is
// ~1e273 m), converting its point count to int out of range. A position
// beyond kMaxPoseCoordinate is refused and the estimate stays where it was.
TEST(Hal, LocateRefusesPositionsBeyondTheBound) {
  Rig r;
  const double lim = hal::kMaxPoseCoordinate;
  EXPECT_TRUE(r.hal.Locate({lim, -lim, 0}));
  EXPECT_DOUBLE_EQ(r.sim.DeadReckoning().x, lim);
  EXPECT_TRUE(r.hal.Locate({1, 2, 0}));
  for (const ilmr::Pose p :
       {ilmr::Pose{0, -1.9490628022799998e+289, 0}, ilmr::Pose{lim * 1.01, 0, 0},
        ilmr::Pose{0, -lim * 1.01, 0}, ilmr::Pose{-1e300, 1e300, 0}}) {
    const hal::Verdict v = r.hal.Locate(p);
    EXPECT_FALSE(v);
    EXPECT_EQ(v.id, DiagId::RunInputRefused);
    EXPECT_NE(v.reason.find("beyond"), std::string::npos) << v.reason;
  }
  EXPECT_DOUBLE_EQ(r.sim.DeadReckoning().x, 1);
  EXPECT_DOUBLE_EQ(r.sim.DeadReckoning().y, 2);
}

// A backend whose clock and readings the test sets.
struct ClockBackend : ilmr::testing_support::NullBackend {
  double now = 0;
  bool scanner = true;
  std::optional<hal::Reading<hal::LaserScan>> scan;
  std::optional<hal::Reading<hal::Odometry>> odo;
  std::vector<hal::DriveCommand> sent;
  double Now() const override { return now; }
  std::optional<hal::Reading<hal::LaserScan>> LatestScan() const override { return scan; }
  std::optional<hal::Reading<hal::Odometry>> LatestOdometry() const override { return odo; }
  void SetDrive(const hal::DriveCommand& c) override { sent.push_back(c); }
  bool HasScanner() const override { return scanner; }
};

hal::Reading<hal::LaserScan> WallScan(double stamp, uint64_t seq, std::optional<double> acquired) {
  hal::LaserScan s;
  s.ranges.fill(2.0);  // a wall all round: plenty of echoes
  s.acquired = acquired;
  return {s, stamp, seq};
}

int Count(const hal::Hal& hal, DiagId id) {
  int n = 0;
  for (const auto& r : hal.Reports()) n += r.id == id;
  return n;
}

// BAD-INPUTS H-02: before every safety source has given a valid reading no
// motion command reaches the robot; the command is accepted but held, the
// wait noted once; once they have, commands pass.
TEST(Hal, MotionIsHeldUntilEverySafetySourceHasGivenAValidReading) {
  ClockBackend b;
  hal::Hal hal(b, Robot("moro"));
  b.odo = hal::Reading<hal::Odometry>{{}, 0, 1};
  hal::Verdict v = hal.Drive(0.3, 0);
  EXPECT_TRUE(v.ok);
  EXPECT_TRUE(v.held);
  EXPECT_TRUE(b.sent.empty());
  EXPECT_EQ(hal.LastDrive().speed, 0);
  EXPECT_EQ(Count(hal, DiagId::RunAwaitingSensors), 1);
  EXPECT_THAT(hal.Reports().back().message, ::testing::HasSubstr("waiting for `scanner`"));
  // A stop always passes.
  EXPECT_TRUE(hal.Drive(0, 0).ok);
  EXPECT_EQ(b.sent.size(), 1u);
  b.now = 0.5;
  b.odo = hal::Reading<hal::Odometry>{{}, 0.5, 2};
  EXPECT_TRUE(hal.Drive(0.3, 0).held);
  EXPECT_EQ(Count(hal, DiagId::RunAwaitingSensors), 1);  // noted once
  b.scan = WallScan(0.5, 3, 0.5);
  v = hal.Drive(0.3, 0);
  EXPECT_TRUE(v.ok);
  EXPECT_FALSE(v.held);
  EXPECT_TRUE(hal.SourcesReady());
  ASSERT_EQ(b.sent.size(), 2u);
  EXPECT_EQ(b.sent.back().speed, 0.3);
  EXPECT_FALSE(hal.InProtectiveStop());
}

// ...and a source still without one its max age after the first held
// command is a protective stop with its own id; a robot without a scanner
// (ros2's require_scan=false) waits for its odometry only.
TEST(Hal, ASourceThatNeverGivesAValidReadingIsAProtectiveStop) {
  ClockBackend b;
  hal::Hal hal(b, Robot("moro"));
  b.odo = hal::Reading<hal::Odometry>{{}, 0, 1};
  b.now = 0.2;
  EXPECT_FALSE(hal.SuperviseSources(/*motion_wanted=*/false));
  EXPECT_EQ(Count(hal, DiagId::RunAwaitingSensors), 0);  // nothing wants motion yet
  EXPECT_FALSE(hal.SuperviseSources(/*motion_wanted=*/true));
  EXPECT_EQ(Count(hal, DiagId::RunAwaitingSensors), 1);
  b.now = 1.7;  // 1.5 s (max_scan_age) after the wait began
  b.odo = hal::Reading<hal::Odometry>{{}, 1.7, 2};
  EXPECT_FALSE(hal.SuperviseSources(true));
  EXPECT_FALSE(hal.InProtectiveStop());
  b.now = 1.8;
  b.odo = hal::Reading<hal::Odometry>{{}, 1.8, 3};
  EXPECT_FALSE(hal.Drive(0.3, 0).ok);
  ASSERT_TRUE(hal.InProtectiveStop());
  EXPECT_EQ(hal.ProtectiveStopCause()->id, DiagId::RunSensorNeverValid);
  EXPECT_THAT(hal.ProtectiveStopCause()->message,
              ::testing::HasSubstr("sensor `scanner` gave no valid reading within 1.5 s of the "
                                   "first motion command (nothing was published)"));
  EXPECT_EQ(hal.Drive(0.3, 0).id, DiagId::RunProtectiveStop);
  EXPECT_TRUE(b.sent.empty());

  ClockBackend n;
  n.scanner = false;
  hal::Hal no_scanner(n, Robot("moro"));
  EXPECT_TRUE(no_scanner.Drive(0.2, 0).held);  // no odometry yet
  n.odo = hal::Reading<hal::Odometry>{{}, 0, 1};
  EXPECT_FALSE(no_scanner.Drive(0.2, 0).held);
  EXPECT_EQ(n.sent.size(), 1u);
}

// H-05 while standing: the same ranges under one scanner stamp of its own,
// while new readings arrive, are a stuck scanner after kStuckScans; the
// same ranges with advancing stamps while standing are not (a scanner
// without noise in a still room).
TEST(Hal, AScanRepeatedWithItsOwnStampIsStuckWhileStanding) {
  ClockBackend b;
  hal::Hal hal(b, Robot("moro"));
  b.odo = hal::Reading<hal::Odometry>{{}, 0, 1};
  for (int i = 0; i < 2 * hal::kStuckScans; ++i) {
    b.now = 0.2 * i;
    b.odo = hal::Reading<hal::Odometry>{{}, b.now, static_cast<uint64_t>(100 + i)};
    b.scan = WallScan(b.now, static_cast<uint64_t>(i + 1), b.now);  // its own stamp advances
    EXPECT_TRUE(hal.ReadScan().ok()) << i;
  }
  for (int i = 0; i < hal::kStuckScans; ++i) {
    b.now += 0.2;
    b.odo = hal::Reading<hal::Odometry>{{}, b.now, static_cast<uint64_t>(200 + i)};
    b.scan = WallScan(b.now, static_cast<uint64_t>(50 + i), 7.0);  // one scan sent again
    const auto r = hal.ReadScan();
    EXPECT_EQ(r.ok(), i + 1 < hal::kStuckScans) << i;
    if (!r.ok()) EXPECT_EQ(r.fault_id, DiagId::RunSensorStuckStanding);
  }
  EXPECT_EQ(Count(hal, DiagId::RunSensorStuckStanding), 1);
  EXPECT_THAT(hal.Reports().back().message,
              ::testing::HasSubstr("repeated the same scan 5 times with its own timestamp standing "
                                   "at 7.00 s"));
}

// The steering watchdog follows where the steering should be by now: a
// steering that follows the model is no fault, one that stays put while
// the robot drives is a protective stop with its own id within
// steering_follow_time of leaving the tolerance.
TEST(Hal, AStuckSteeringIsAProtectiveStopOfItsOwn) {
  const RobotModel model = Robot("moro");
  ClockBackend b;
  b.scan = WallScan(0, 1, 0);
  hal::Hal hal(b, model);
  double measured = 0;
  uint64_t seq = 1;
  auto odometry = [&](double t) {
    b.now = t;
    hal::Odometry o;
    o.speed = 0.4;
    o.curvature = measured;
    b.odo = hal::Reading<hal::Odometry>{o, t, ++seq};
    (void)hal.ReadOdometry();
  };
  odometry(0);
  ASSERT_TRUE(hal.Drive(0.4, 0.8).ok);
  // A steering that follows: curinc 1 1/m/s, so it takes 0.8 s (and the lag).
  for (double t = 0.1; t < 3; t += 0.1) {
    measured = std::min(0.8, std::max(0.0, t - 0.1) * model.curinc);
    odometry(t);
  }
  EXPECT_FALSE(hal.InProtectiveStop()) << hal.ProtectiveStopCause()->message;
  // Now it sticks at 0.8 while the command goes to -0.8.
  ASSERT_TRUE(hal.Drive(0.4, -0.8).ok);
  double t = 3;
  while (!hal.InProtectiveStop() && t < 6) odometry(t += 0.1);
  ASSERT_TRUE(hal.InProtectiveStop());
  EXPECT_EQ(hal.ProtectiveStopCause()->id, DiagId::RunSteeringNotFollowing);
  EXPECT_LT(t, 3 + 1.5);  // the old rule took a full swing (1.6 s) + lag + 1 s
  EXPECT_THAT(hal.ProtectiveStopCause()->message,
              ::testing::HasSubstr("commanded curvature -0.80 1/m"));
}

}  // namespace
}  // namespace ilmr::sim
