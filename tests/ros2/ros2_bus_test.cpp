// Ros2Backend against a fake robot over real DDS on loopback (each test runs
// in its own network namespace: tests/ros2/netns.sh is this suite's
// emulator). The fake robot publishes odometry and scans as a ROS 2 driver
// would and reads /cmd_vel; the tests check the values, frames and wire
// types, and every safety rule of the backend.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "hal/hal.h"
#include "model/robot_model.h"
#include "ros2/convert.h"
#include "ros2/dds.h"
#include "ros2/ros2_backend.h"
#include "tests/ros2/fake_robot.h"

namespace ilmr::ros2 {
namespace {

using namespace std::chrono_literals;

RobotModel Model() {
  return DefaultRobotModel();  // moro: max_speed 0.8, sensor_timeout 0.5
}

// Refreshes the drive command every control period for `d` (as the runtime
// does while a movement runs).
void Drive(Ros2Backend& b, hal::DriveCommand cmd, std::chrono::duration<double> d) {
  const auto until = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < until) {
    b.SetDrive(cmd);
    std::this_thread::sleep_for(100ms);
  }
}

TEST(Ros2Bus, OdometryScanAndLocate) {
  FakeRobot robot;
  Ros2Backend bus(Model(), {});
  std::string missing;
  ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
  std::this_thread::sleep_for(200ms);
  auto o = bus.LatestOdometry();
  ASSERT_TRUE(o);
  EXPECT_NEAR(o->value.pose.x, 1, 1e-9);
  EXPECT_NEAR(o->value.pose.y, 2, 1e-9);
  EXPECT_NEAR(o->value.pose.h, 0.5, 1e-9);
  EXPECT_NEAR(o->value.speed, 0.2, 1e-9);
  EXPECT_NEAR(o->value.curvature, 0.5, 1e-9);  // ω / v
  EXPECT_LT(bus.Now() - o->stamp, 0.2);
  auto s = bus.LatestScan();
  ASSERT_TRUE(s);
  EXPECT_FLOAT_EQ(s->value.ranges[0], 4.0f);
  EXPECT_EQ(s->value.ranges[10], s->value.max_range);  // +inf: no echo
  EXPECT_NEAR(s->value.origin.x, 1, 1e-9);             // the scan is in base_link
  EXPECT_TRUE(bus.Warnings().empty());
  EXPECT_FALSE(bus.MotionBlocked());

  // locate(0, 0, 0): the runtime's frame moves; odometry continues in it.
  bus.SetPose({0, 0, 0});
  robot.x = 1 + 0.1 * std::cos(0.5);
  robot.y = 2 + 0.1 * std::sin(0.5);
  std::this_thread::sleep_for(200ms);
  o = bus.LatestOdometry();
  EXPECT_NEAR(o->value.pose.x, 0.1, 1e-6);
  EXPECT_NEAR(o->value.pose.y, 0, 1e-6);
  EXPECT_NEAR(o->value.pose.h, 0, 1e-6);
  EXPECT_NEAR(o->value.distance, 0.1, 1e-6);
}

TEST(Ros2Bus, CmdVelIsVAndOmegaRepublishedWhileMovingAndZeroAtTheEnd) {
  FakeRobot robot;
  std::string missing;
  {
    Ros2Backend bus(Model(), {});
    ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
    Drive(bus, {0.3, 0.5}, 1s);
    // A command not refreshed is not republished: zero after cmd_hold_s.
    std::this_thread::sleep_for(600ms);
    const auto cmds = robot.Commands();
    size_t moving = 0;
    for (const auto& c : cmds) {
      if (c.v != 0) {
        ++moving;
        EXPECT_DOUBLE_EQ(c.v, 0.3);
        EXPECT_DOUBLE_EQ(c.omega, 0.15);  // ω = v·c
      }
    }
    // 20 Hz over 1 s, plus the immediate first command (0.3 s of hold).
    EXPECT_GE(moving, 18u);
    EXPECT_LE(moving, 30u);
    ASSERT_FALSE(cmds.empty());
    EXPECT_EQ(cmds.back().v, 0);  // the hold ran out: zero was sent
    robot.ClearCommands();
    bus.SetDrive({0.2, 0});
    ASSERT_TRUE(robot.WaitFor([](const auto& c) { return c.v == 0.2; }));
    robot.ClearCommands();
  }
  // Destroyed (exit): zero was sent (and acknowledged by the reader before
  // the destructor returned); the robot's next poll sees it.
  ASSERT_TRUE(robot.WaitFor([](const auto& c) { return c.v == 0; }, 500ms));
  EXPECT_EQ(robot.Commands().back().v, 0);
}

TEST(Ros2Bus, TwistStampedByOption) {
  FakeRobot robot(/*stamped=*/true);
  Ros2Options o;
  o.cmd_vel_stamped = true;
  Ros2Backend bus(Model(), o);
  std::string missing;
  ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
  bus.SetDrive({0.4, -0.5});
  ASSERT_TRUE(robot.WaitFor([](const auto& c) { return c.v == 0.4; }));
  const auto c = robot.Commands().back();
  EXPECT_DOUBLE_EQ(c.omega, -0.2);
  EXPECT_EQ(c.frame, "base_link");
}

TEST(Ros2Bus, StaleOdometryBlocksMotionAndZeroesTheCommand) {
  FakeRobot robot;
  Ros2Backend bus(Model(), {});
  std::string missing;
  ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
  robot.publish_odom = false;
  const auto t0 = std::chrono::steady_clock::now();
  while (!bus.MotionBlocked() && std::chrono::steady_clock::now() - t0 < 2s)
    std::this_thread::sleep_for(5ms);
  const double after = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto block = bus.MotionBlocked();
  ASSERT_TRUE(block);
  EXPECT_EQ(block->id, DiagId::RunSensorStale);
  EXPECT_NE(block->reason.find("odometry"), std::string::npos);
  // Blocked within the timeout (0.5 s) after the last message (≤ 50 ms before).
  EXPECT_GT(after, 0.4);
  EXPECT_LT(after, 0.6);
  // Through the Hal: a movement's command is refused.
  hal::Hal hal(bus, Model());
  EXPECT_EQ(hal.Drive(0.3, 0).id, DiagId::RunSensorStale);
  // Odometry gone for twice the timeout: even refreshed commands go out as zero.
  std::this_thread::sleep_for(600ms);
  robot.ClearCommands();
  Drive(bus, {0.3, 0}, 500ms);
  std::this_thread::sleep_for(100ms);
  const auto cmds = robot.Commands();
  EXPECT_FALSE(cmds.empty());
  for (const auto& c : cmds) EXPECT_EQ(c.v, 0);
  robot.publish_odom = true;
  std::this_thread::sleep_for(200ms);
  EXPECT_FALSE(bus.MotionBlocked());
}

TEST(Ros2Bus, MissingOrNonFiniteScansBlockMotion) {
  FakeRobot robot;
  Ros2Backend bus(Model(), {});
  std::string missing;
  ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
  EXPECT_FALSE(bus.MotionBlocked());
  robot.nan_scan = true;
  std::this_thread::sleep_for(800ms);
  auto block = bus.MotionBlocked();
  ASSERT_TRUE(block);
  EXPECT_EQ(block->id, DiagId::RunSensorNonFinite);
  // The HAL sees the NaN beam and refuses the scan.
  hal::Hal hal(bus, Model());
  EXPECT_EQ(hal.ReadScan().status, hal::ReadStatus::Invalid);
  robot.nan_scan = false;
  std::this_thread::sleep_for(300ms);
  EXPECT_FALSE(bus.MotionBlocked());
  robot.publish_scan = false;
  std::this_thread::sleep_for(800ms);
  block = bus.MotionBlocked();
  ASSERT_TRUE(block);
  EXPECT_EQ(block->id, DiagId::RunSensorStale);
  EXPECT_NE(block->reason.find("scanner"), std::string::npos);
  // Without require_scan a robot without a scanner still moves.
  Ros2Options o;
  o.require_scan = false;
  Ros2Backend no_scan(Model(), o);
  ASSERT_TRUE(no_scan.WaitForRobot(5, &missing)) << missing;
  EXPECT_FALSE(no_scan.MotionBlocked());
}

TEST(Ros2Bus, OdometryJumpBlocksMotionForTheTimeout) {
  FakeRobot robot;
  Ros2Backend bus(Model(), {});
  std::string missing;
  ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
  std::this_thread::sleep_for(100ms);
  const double before = bus.LatestOdometry()->value.distance;
  robot.x = robot.x + 5.0;  // 5 m in 50 ms (more than 3 s at max_speed)
  // The block starts when the jumped reading arrives: polled, so a loaded
  // machine that delivers it late does not fail the test (it failed 1 run
  // in the suite with a 150 ms sleep).
  auto block = bus.MotionBlocked();
  for (auto until = std::chrono::steady_clock::now() + 2s;
       !block && std::chrono::steady_clock::now() < until; block = bus.MotionBlocked())
    std::this_thread::sleep_for(5ms);
  ASSERT_TRUE(block);
  EXPECT_EQ(block->id, DiagId::RosOdometryJump);
  EXPECT_NE(block->reason.find("5.00 m"), std::string::npos) << block->reason;
  EXPECT_EQ(bus.Stats().jumps, 1u);
  EXPECT_NEAR(bus.LatestOdometry()->value.distance, before, 1e-9);  // not driven
  std::this_thread::sleep_for(600ms);
  EXPECT_FALSE(bus.MotionBlocked());
}

TEST(Ros2Bus, ASecondCmdVelPublisherBlocksMotion) {
  FakeRobot robot;
  Ros2Backend bus(Model(), {});
  std::string missing;
  ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
  // Our own commands are not someone else's.
  Drive(bus, {0.3, 0}, 300ms);
  EXPECT_FALSE(bus.MotionBlocked());
  EXPECT_EQ(bus.Stats().foreign_cmd, 0u);
  Entity other = MakeParticipant(0);
  const dds_entity_t w = MakeWriter(
      other.get(), MakeTopic(other.get(), &geometry_msgs_msg_dds__Twist__desc, "/cmd_vel"),
      {true, false, 10});
  const auto t0 = std::chrono::steady_clock::now();
  while (!bus.MotionBlocked() && std::chrono::steady_clock::now() - t0 < 3s) {
    TwistMsg m{};
    m.linear.x = 0.5;
    dds_write(w, &m);
    std::this_thread::sleep_for(50ms);
  }
  auto block = bus.MotionBlocked();
  ASSERT_TRUE(block);
  EXPECT_EQ(block->id, DiagId::RosForeignCommand);
  EXPECT_NE(block->reason.find("rt/cmd_vel"), std::string::npos);
}

// BAD-INPUTS H-13 on a ROS 2 robot: the e-stop's std_msgs/Bool latches the
// Hal's protective stop (RunEStop); its release lifts nothing, a reset
// while pressed is refused, and after the release a reset lifts it.
TEST(Ros2Bus, AnEStopMessageLatchesTheProtectiveStopUntilAReset) {
  FakeRobot robot;
  Ros2Backend bus(Model(), {});
  std::string missing;
  ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
  hal::Hal hal(bus, Model());
  EXPECT_FALSE(bus.EStopPressed());
  Entity button = MakeParticipant(0);
  const dds_entity_t w = MakeWriter(
      button.get(), MakeTopic(button.get(), &std_msgs_msg_dds__Bool__desc, "/emergency_stop"),
      {true, true, 1});
  auto publish_until = [&](bool pressed) {
    const auto t0 = std::chrono::steady_clock::now();
    BoolMsg m{};
    m.data = pressed;
    while (bus.EStopPressed() != pressed && std::chrono::steady_clock::now() - t0 < 3s) {
      dds_write(w, &m);
      std::this_thread::sleep_for(20ms);
    }
    return bus.EStopPressed() == pressed;
  };
  ASSERT_TRUE(publish_until(true));
  (void)hal.ReadOdometry();
  EXPECT_TRUE(hal.InEStop());
  EXPECT_FALSE(hal.Drive(0.2, 0));
  EXPECT_FALSE(hal.ResetProtectiveStop());
  ASSERT_TRUE(publish_until(false));
  (void)hal.ReadOdometry();
  EXPECT_TRUE(hal.InEStop()) << "the release lifts nothing";
  EXPECT_TRUE(hal.ResetProtectiveStop());
  EXPECT_TRUE(hal.Drive(0.2, 0));
  EXPECT_GE(bus.Stats().estops, 2u);
}

TEST(Ros2Bus, WireTypesAndQosAreRos2s) {
  FakeRobot robot;
  Ros2Backend bus(Model(), {});
  std::string missing;
  ASSERT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
  // What the backend's endpoints announce in Cyclone's discovery data.
  Entity p = MakeParticipant(0);
  std::set<std::string> seen;
  const dds_entity_t pubs =
      dds_create_reader(p.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const dds_entity_t subs =
      dds_create_reader(p.get(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  const std::set<std::string> want = {
      "pub rt/cmd_vel geometry_msgs::msg::dds_::Twist_ reliable",
      "sub rt/odom nav_msgs::msg::dds_::Odometry_ best_effort",
      "sub rt/scan sensor_msgs::msg::dds_::LaserScan_ best_effort",
      "sub rt/battery_state sensor_msgs::msg::dds_::BatteryState_ best_effort",
      "sub rt/emergency_stop std_msgs::msg::dds_::Bool_ best_effort",
      "sub rt/tf_static tf2_msgs::msg::dds_::TFMessage_ reliable",
  };
  const auto t0 = std::chrono::steady_clock::now();
  auto all_seen = [&] {
    for (const auto& w : want) {
      if (!seen.count(w)) return false;
    }
    return true;
  };
  while (!all_seen() && std::chrono::steady_clock::now() - t0 < 3s) {
    for (auto [reader, kind] : {std::pair{pubs, "pub"}, std::pair{subs, "sub"}}) {
      void* samples[32] = {};
      dds_sample_info_t infos[32];
      const int n = dds_read(reader, samples, infos, 32, 32);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        dds_reliability_kind_t rel{};
        dds_duration_t block = 0;
        dds_qget_reliability(e->qos, &rel, &block);
        seen.insert(fmt::format("{} {} {} {}", kind, e->topic_name, e->type_name,
                                rel == DDS_RELIABILITY_RELIABLE ? "reliable" : "best_effort"));
      }
      if (n > 0) dds_return_loan(reader, samples, n);
    }
    std::this_thread::sleep_for(20ms);
  }
  for (const auto& w : want) EXPECT_TRUE(seen.count(w)) << w;
}

TEST(Ros2Bus, NoRobotOnTheBus) {
  Ros2Backend bus(Model(), {});
  std::string missing;
  EXPECT_FALSE(bus.WaitForRobot(0.3, &missing));
  EXPECT_EQ(missing, "odometry on rt/odom");
  auto block = bus.MotionBlocked();
  ASSERT_TRUE(block);
  EXPECT_EQ(block->id, DiagId::RosNoRobot);
  EXPECT_FALSE(bus.LatestOdometry());
  // Odometry but no scanner: the scan is what is missing.
  FakeRobot robot;
  robot.publish_scan = false;
  Ros2Backend bus2(Model(), {});
  EXPECT_FALSE(bus2.WaitForRobot(1.0, &missing));
  EXPECT_EQ(missing, "scan on rt/scan");
}

TEST(Ros2Bus, RequestsAreRefusedWithAReason) {
  FakeRobot robot;
  Ros2Backend bus(Model(), {});
  bus.Submit(7, {hal::RequestKind::Actuator, "gripper", 1, {}, {}, {}});
  auto ack = bus.TakeAck(7);
  ASSERT_TRUE(ack);
  EXPECT_FALSE(ack->ok);
  EXPECT_NE(ack->reason.find("no ROS 2 standard"), std::string::npos);
  EXPECT_FALSE(bus.TakeAck(7));
}

}  // namespace
}  // namespace ilmr::ros2
