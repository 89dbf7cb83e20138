// A real robot on a ROS 2 bus: the HAL backend (hal::RobotBackend) that
// speaks ROS 2's DDS wire protocol through Cyclone DDS, with no ROS
// installation. It subscribes nav_msgs/Odometry (/odom), sensor_msgs/
// LaserScan (/scan), sensor_msgs/BatteryState (/battery_state, optional),
// std_msgs/Bool (/emergency_stop, optional: true while the robot's e-stop is
// pressed, which the Hal latches as RunEStop) and
// tf2_msgs/TFMessage (/tf_static, for the scanner's mount), and publishes
// geometry_msgs/Twist or TwistStamped on /cmd_vel (ros2_options.h).
//
// Time is the wall clock (steady, seconds since the backend was made); a
// reading's stamp is when it arrived, so staleness does not depend on the
// robot's clock. The runtime's frame is the odom frame moved by locate().
//
// Safety, on top of Hal's checks (which refuse harmful speeds and
// curvatures exactly as for the simulator):
//   - no odometry, or no usable (finite) scan, for longer than the sensor
//     timeout; odometry that jumps farther than max_speed allows; another
//     node publishing on /cmd_vel: MotionBlocked() is set, Hal::Drive
//     refuses every command that does not slow down, the movement fails with
//     the note and the runtime's controlled stop ramps to zero;
//   - cmd_vel is republished at cmd_rate_hz while the command is not zero;
//     a command the runtime has not refreshed for cmd_hold_s, or with
//     odometry older than twice the timeout, is sent as zero;
//   - zero is sent (reliably, acknowledged) by StopNow() and on destruction.
// Requests (actuators, manipulation, modes, body pose) have no ROS standard
// and are acknowledged as refused; there are no navigation fixes or camera.
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hal/hal.h"
#include "model/robot_model.h"
#include "ros2/dds.h"
#include "ros2/ros2_options.h"

namespace ilmr::ros2 {

// Counters of the bus, for progress lines and tests.
struct BusStats {
  uint64_t odometry = 0, scans = 0, nan_scans = 0, unusable_scans = 0, batteries = 0, estops = 0;
  uint64_t cmd_sent = 0, foreign_cmd = 0, jumps = 0;
  bool mount_from_tf = false;
};

class Ros2Backend : public hal::RobotBackend {
 public:
  // Joins the domain and starts the bus thread. Throws DdsError.
  Ros2Backend(const RobotModel& model, Ros2Options options);
  ~Ros2Backend() override;
  Ros2Backend(const Ros2Backend&) = delete;
  Ros2Backend& operator=(const Ros2Backend&) = delete;

  // Blocks until odometry (and, if required, a scan) has arrived, at most
  // `timeout_s`; false with `missing` ("odometry on rt/odom") otherwise.
  bool WaitForRobot(double timeout_s, std::string* missing);
  // Sends a zero command now and waits (at most 0.5 s) until the reliable
  // readers acknowledged it; later SetDrive calls are ignored.
  void StopNow();

  double SensorTimeout() const { return timeout_; }
  const Ros2Options& Options() const { return opts_; }
  BusStats Stats() const;
  // Things noticed once each (unexpected frame ids, a scanner without a
  // mount): for the run's summary.
  std::vector<std::string> Warnings() const;

  // hal::RobotBackend
  double Now() const override;
  std::optional<hal::Reading<hal::Odometry>> LatestOdometry() const override;
  std::optional<hal::Reading<hal::LaserScan>> LatestScan() const override;
  std::optional<hal::Reading<hal::NavFix>> LatestFix() const override { return std::nullopt; }
  std::optional<hal::Reading<hal::BatteryState>> LatestBattery() const override;
  std::optional<hal::Reading<std::vector<hal::TargetSighting>>> LatestTargets() const override {
    return std::nullopt;
  }
  std::optional<hal::Reading<double>> LatestDevice(std::string_view name) const override;
  void SetDrive(const hal::DriveCommand& cmd) override;
  void SetPose(const hal::Pose& pose) override;
  void Submit(hal::RequestId id, const hal::Request& request) override;
  std::optional<hal::Ack> TakeAck(hal::RequestId id) override;
  std::optional<hal::MotionBlock> MotionBlocked() const override;
  // The last std_msgs/Bool on estop_topic (false until one came).
  bool EStopPressed() const override;
  // `require_scan=false`: a robot without a scanner, whose motion the Hal
  // does not hold for a first scan.
  bool HasScanner() const override { return opts_.require_scan; }

 private:
  void Loop();
  void TakeOdometry();
  void TakeScans();
  void TakeBattery();
  void TakeEStop();
  void TakeTfStatic();
  void TakeForeignCommands();
  // Publishes what is due; with `force` the current command now.
  void PublishCommand(bool force);
  void Write(const hal::DriveCommand& cmd);
  void Warn(std::string text);  // under mu_
  std::optional<hal::MotionBlock> BlockedLocked(double now) const;

  RobotModel model_;
  Ros2Options opts_;
  double timeout_;
  std::chrono::steady_clock::time_point start_;

  Entity participant_;
  dds_entity_t odom_reader_ = 0, scan_reader_ = 0, battery_reader_ = 0, tf_static_reader_ = 0;
  dds_entity_t estop_reader_ = 0;
  dds_entity_t cmd_reader_ = 0, cmd_writer_ = 0;
  dds_entity_t waitset_ = 0;

  mutable std::mutex mu_;
  std::optional<hal::Reading<hal::Odometry>> odo_;
  std::optional<hal::Reading<hal::LaserScan>> scan_;
  std::optional<hal::Reading<hal::BatteryState>> battery_;
  std::optional<hal::Reading<double>> laser_;
  bool estop_pressed_ = false;
  double last_press_ = -1;  // when the last `true` came
  uint64_t seq_ = 0;
  // Odometry as received (odom frame) and the locate() transform into the
  // runtime's frame: nav = frame_ ∘ raw.
  std::optional<hal::Pose> raw_pose_;
  double raw_stamp_ = 0;
  hal::Pose frame_;
  std::optional<hal::Pose> pending_locate_;
  double odometer_ = 0, curvature_ = 0;
  double last_odom_ = -1, last_usable_scan_ = -1;
  bool last_scan_nan_ = false;
  double jump_until_ = -1;
  std::string jump_note_;
  double foreign_until_ = -1;
  // Frames mounted on the base (/tf_static, one hop), by child frame id.
  std::map<std::string, hal::Pose> mounts_;
  BusStats stats_;
  std::vector<std::string> warnings_;
  std::map<hal::RequestId, hal::Ack> acks_;

  // The command side.
  hal::DriveCommand cmd_;
  double cmd_time_ = -1;
  double last_sent_ = -1;
  int zeros_to_send_ = 0;
  bool stopped_ = false;

  std::atomic<bool> quit_{false};
  std::thread thread_;
};

}  // namespace ilmr::ros2
