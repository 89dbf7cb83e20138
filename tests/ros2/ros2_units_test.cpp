// The ROS 2 bus without a network: options, the REP 103 conversions, the
// scan resampling with REP 117's special values, and Hal's rule that a
// backend's motion block lets only slowing commands through.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "grammar/result.h"
#include "hal/hal.h"
#include "ros2/convert.h"
#include "ros2/ros2_options.h"
#include "tests/common/null_backend.h"

namespace ilmr::ros2 {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(Ros2Options, DefaultsAreRos2s) {
  Ros2Options o;
  EXPECT_EQ(DdsTopicName(o.odom_topic), "rt/odom");
  EXPECT_EQ(DdsTopicName("cmd_vel"), "rt/cmd_vel");
  EXPECT_EQ(DdsTopicName("/robot1/scan"), "rt/robot1/scan");
  EXPECT_EQ(OptionValue(o, "scan_qos"), "best_effort,5");
  EXPECT_EQ(OptionValue(o, "cmd_vel_qos"), "reliable,10");
  EXPECT_EQ(OptionValue(o, "tf_static_qos"), "reliable,1,transient_local");
  EXPECT_EQ(OptionValue(o, "cmd_vel_stamped"), "false");
  EXPECT_EQ(OptionValue(o, "base_frame"), "base_link");
  EXPECT_EQ(OptionValue(o, "odom_frame"), "odom");
  // Every table row has a value.
  for (const OptionInfo& i : OptionTable()) EXPECT_FALSE(OptionValue(o, i.name).empty()) << i.name;
}

TEST(Ros2Options, EveryOptionIsDocumented) {
  auto doc = ReadFile(std::string(ILMR_SOURCE_DIR) + "/docs/ROS2.md");
  ASSERT_TRUE(doc);
  for (const OptionInfo& i : OptionTable())
    EXPECT_NE(doc->find("`" + std::string(i.name) + "`"), std::string::npos) << i.name;
}

TEST(Ros2Options, SetAndRefuse) {
  Ros2Options o;
  std::string e;
  EXPECT_TRUE(SetOption(o, "cmd_vel_stamped=true", &e)) << e;
  EXPECT_TRUE(o.cmd_vel_stamped);
  EXPECT_TRUE(SetOption(o, "domain=42", &e)) << e;
  EXPECT_EQ(o.domain, 42u);
  EXPECT_TRUE(SetOption(o, "odom_qos=reliable,20", &e)) << e;
  EXPECT_TRUE(o.odom_qos.reliable);
  EXPECT_EQ(o.odom_qos.depth, 20);
  EXPECT_TRUE(SetOption(o, "odom_topic=/wheel/odometry", &e)) << e;
  EXPECT_EQ(DdsTopicName(o.odom_topic), "rt/wheel/odometry");

  EXPECT_FALSE(SetOption(o, "domain=233", &e));
  EXPECT_NE(e.find("domain"), std::string::npos);
  EXPECT_FALSE(SetOption(o, "domain=1.5", &e));
  EXPECT_FALSE(SetOption(o, "cmd_rate_hz=nan", &e));
  EXPECT_FALSE(SetOption(o, "cmd_rate_hz=0", &e));
  EXPECT_FALSE(SetOption(o, "scan_qos=fast", &e));
  EXPECT_FALSE(SetOption(o, "scan_qos=10", &e));  // no reliability kind
  EXPECT_FALSE(SetOption(o, "odom_topic=", &e));
  EXPECT_FALSE(SetOption(o, "cmd_vel_stamped=maybe", &e));
  EXPECT_FALSE(SetOption(o, "no_such=1", &e));
  EXPECT_NE(e.find("known:"), std::string::npos);
  EXPECT_FALSE(SetOption(o, "domain", &e));
  EXPECT_EQ(o.domain, 42u);  // a refused value changes nothing
}

TEST(Ros2Convert, YawQuaternionRoundTrip) {
  for (double yaw : {0.0, 0.3, -1.2, 3.0, -3.1}) {
    EXPECT_NEAR(YawOf(QuaternionOfYaw(yaw)), yaw, 1e-12);
  }
  // A quaternion with roll: the yaw is still the rotation about z.
  const QuaternionMsg q{std::sin(0.1), 0, 0, std::cos(0.1)};  // roll 0.2 rad
  EXPECT_NEAR(YawOf(q), 0, 1e-12);
}

TEST(Ros2Convert, TimeStamps) {
  const TimeMsg t = TimeOf(12.25);
  EXPECT_EQ(t.sec, 12);
  EXPECT_EQ(t.nanosec, 250000000u);
  EXPECT_DOUBLE_EQ(SecondsOf(t), 12.25);
  EXPECT_LT(TimeOf(0.9999999999).nanosec, 1000000000u);
}

TEST(Ros2Convert, SpeedAndCurvatureAreVAndOmega) {
  // ω = v·c, for forwards and reverse (REP 103: ω > 0 turns left).
  const BodyTwist t = TwistOfDrive({0.3, 0.5});
  EXPECT_DOUBLE_EQ(t.v, 0.3);
  EXPECT_DOUBLE_EQ(t.omega, 0.15);
  const BodyTwist r = TwistOfDrive({-0.2, 0.5});
  EXPECT_DOUBLE_EQ(r.omega, -0.1);
  // And back: c = ω / v, clamped to the model; v ≈ 0 keeps the curvature.
  const hal::DriveCommand d = DriveOfTwist({0.3, 0.15}, 0, 1.333);
  EXPECT_DOUBLE_EQ(d.curvature, 0.5);
  EXPECT_DOUBLE_EQ(DriveOfTwist({0.1, 1.0}, 0, 1.333).curvature, 1.333);
  EXPECT_DOUBLE_EQ(DriveOfTwist({0.0, 1.0}, 0.4, 1.333).curvature, 0.4);
  EXPECT_DOUBLE_EQ(DriveOfTwist({0.0, 1.0}, 0.4, 1.333).speed, 0);
  EXPECT_DOUBLE_EQ(DriveOfTwist({std::nan(""), 1.0}, 0.4, 1.333).speed, 0);
}

// A scan message over `ranges` (owned by the caller).
LaserScanMsg Scan(std::vector<float>& ranges, double angle_min, double inc) {
  LaserScanMsg m{};
  m.angle_min = static_cast<float>(angle_min);
  m.angle_increment = static_cast<float>(inc);
  m.angle_max = static_cast<float>(angle_min + inc * (ranges.size() - 1));
  m.range_min = 0.1f;
  m.range_max = 20.0f;
  m.ranges._length = m.ranges._maximum = static_cast<uint32_t>(ranges.size());
  m.ranges._buffer = ranges.data();
  return m;
}

TEST(Ros2Convert, ScanOfTheSameLayoutIsCopied) {
  std::vector<float> r(361);
  for (size_t i = 0; i < r.size(); ++i) r[i] = 1.0f + 0.01f * static_cast<float>(i);
  const LaserScanMsg m = Scan(r, hal::LaserScan::kFirstAngle, hal::LaserScan::kStep);
  auto s = HalScanOf(m, {1, 2, 0.5});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->max_range, 20);
  EXPECT_EQ(s->origin.x, 1);
  EXPECT_EQ(s->origin.h, 0.5);
  for (size_t i = 0; i < r.size(); ++i) EXPECT_FLOAT_EQ(s->ranges[i], r[i]) << i;
}

TEST(Ros2Convert, ScanSpecialValuesPerRep117) {
  std::vector<float> r(361, 5.0f);
  r[0] = std::numeric_limits<float>::infinity();   // no return
  r[1] = -std::numeric_limits<float>::infinity();  // too close
  r[2] = std::numeric_limits<float>::quiet_NaN();  // erroneous
  r[3] = 0.0f;                                     // below range_min: too close
  r[4] = -2.0f;                                    // negative: too close
  r[5] = 25.0f;                                    // above range_max: erroneous
  const LaserScanMsg m = Scan(r, hal::LaserScan::kFirstAngle, hal::LaserScan::kStep);
  EXPECT_EQ(NanBeams(m), 1u);
  auto s = HalScanOf(m, {});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->ranges[0], s->max_range);
  EXPECT_FLOAT_EQ(s->ranges[1], 0.1f);
  EXPECT_TRUE(std::isnan(s->ranges[2]));
  // Out of the limits is never free space (BAD-INPUTS H-06).
  EXPECT_FLOAT_EQ(s->ranges[3], 0.1f);
  EXPECT_FLOAT_EQ(s->ranges[4], 0.1f);
  EXPECT_TRUE(std::isnan(s->ranges[5]));
  EXPECT_EQ(s->ranges[6], 5.0);
  // The HAL's check then refuses the whole scan.
  EXPECT_FALSE(hal::AllFinite(*s));
}

TEST(Ros2Convert, ScanOfAWiderFinerScannerIsResampled) {
  // A 270° scanner at 0.25° (1081 beams, like many LMS/UST models), whose
  // beam k is at −135° + k·0.25°: range = its angle in degrees + 200.
  const double inc = 0.25 * M_PI / 180;
  std::vector<float> r(1081);
  for (size_t k = 0; k < r.size(); ++k) r[k] = static_cast<float>((-135 + 0.25 * k + 200) / 20);
  auto s = HalScanOf(Scan(r, -135 * M_PI / 180, inc), {});
  ASSERT_TRUE(s);
  for (int i = 0; i < hal::LaserScan::kBeams; i += 60) {
    const double deg = hal::LaserScan::BeamAngle(i) * 180 / M_PI;
    EXPECT_NEAR(s->ranges[static_cast<size_t>(i)], (deg + 200) / 20, 1e-4) << i;
  }
}

TEST(Ros2Convert, ScanOutsideTheFieldIsNoEcho) {
  // A 90° scanner straight ahead: the HAL's side beams see nothing.
  const double inc = 0.5 * M_PI / 180;
  std::vector<float> r(181, 3.0f);
  auto s = HalScanOf(Scan(r, -M_PI / 4, inc), {});
  ASSERT_TRUE(s);
  EXPECT_EQ(s->ranges[0], s->max_range);    // −90°
  EXPECT_EQ(s->ranges[180], 3.0);           // 0°
  EXPECT_EQ(s->ranges[360], s->max_range);  // +90°
}

TEST(Ros2Convert, ReversedScannerIncrement) {
  // Beams listed from left to right (negative increment).
  std::vector<float> r(361);
  for (size_t i = 0; i < r.size(); ++i) r[i] = 1 + 0.05f * static_cast<float>(i);
  auto s = HalScanOf(Scan(r, -hal::LaserScan::kFirstAngle, -hal::LaserScan::kStep), {});
  ASSERT_TRUE(s);
  EXPECT_FLOAT_EQ(s->ranges[0], 19);  // rightmost HAL beam = last ROS beam
  EXPECT_FLOAT_EQ(s->ranges[360], 1);
}

TEST(Ros2Convert, UnusableScanMessages) {
  std::vector<float> r(10, 1.0f);
  EXPECT_FALSE(HalScanOf(Scan(r, 0, 0), {}));
  EXPECT_FALSE(HalScanOf(Scan(r, 0, std::nan("")), {}));
  std::vector<float> none;
  EXPECT_FALSE(HalScanOf(Scan(none, 0, 0.01), {}));
  LaserScanMsg m = Scan(r, 0, 0.01);
  m.range_max = 0;
  EXPECT_FALSE(HalScanOf(m, {}));
}

// A backend whose motion can be blocked, for Hal's rule.
class BlockingBackend : public testing_support::NullBackend {
 public:
  void SetDrive(const hal::DriveCommand& cmd) override { sent.push_back(cmd); }
  std::optional<hal::MotionBlock> MotionBlocked() const override { return block; }
  // Valid readings from the start (the block is under test, not the Hal's
  // start-up rule, H-02).
  std::optional<hal::Reading<hal::Odometry>> LatestOdometry() const override {
    return hal::Reading<hal::Odometry>{{}, 0, 1};
  }
  std::optional<hal::Reading<hal::LaserScan>> LatestScan() const override {
    return hal::Reading<hal::LaserScan>{{}, 0, 2};
  }

  std::optional<hal::MotionBlock> block;
  std::vector<hal::DriveCommand> sent;
};

TEST(Ros2Hal, MotionBlockLetsOnlySlowingCommandsThrough) {
  BlockingBackend b;
  hal::Hal hal(b, DefaultRobotModel());
  ASSERT_TRUE(hal.Drive(0.3, 0.2));
  b.block = hal::MotionBlock{DiagId::RosForeignCommand, "another node publishes"};
  // Faster, or the same speed: refused, with the backend's reason.
  hal::Verdict v = hal.Drive(0.4, 0.2);
  EXPECT_FALSE(v);
  EXPECT_EQ(v.id, DiagId::RosForeignCommand);
  EXPECT_EQ(v.reason, "another node publishes");
  EXPECT_FALSE(hal.Drive(0.3, 0.2));  // holding the speed is not slowing down
  EXPECT_FALSE(hal.Drive(-0.1, 0));   // reversing is not slowing down
  // Slowing (a controlled stop's ramp, curvature kept or changed): accepted.
  EXPECT_TRUE(hal.Drive(0.25, 0.2));
  EXPECT_TRUE(hal.Drive(0.3 - 0.1, 0.1));
  EXPECT_TRUE(hal.Drive(0, 0.1));
  EXPECT_EQ(hal.LastDrive().speed, 0);
  EXPECT_FALSE(hal.Drive(0.05, 0));
  // Harmful commands are refused before the block is asked.
  EXPECT_EQ(hal.Drive(5, 0).id, DiagId::RunSpeedAboveMax);
  b.block.reset();
  EXPECT_TRUE(hal.Drive(0.3, 0));
  EXPECT_EQ(b.sent.back().speed, 0.3);
}

}  // namespace
}  // namespace ilmr::ros2
