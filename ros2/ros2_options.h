// The options of the ROS 2 robot bus (ros2): topic names, frames, QoS,
// the cmd_vel form and rates, with ROS 2's defaults. One table (kOptionTable
// in ros2_options.cpp) gives every option's name, default and meaning;
// `ilmr-run --ros2 KEY=VALUE`, `ilmr-sim-node --ros2 KEY=VALUE` and
// docs/ROS2.md read it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace ilmr::ros2 {

// The two QoS kinds a ROS 2 topic uses here: rclcpp's default (reliable,
// volatile, keep last 10) and SensorDataQoS (best effort, keep last 5).
struct TopicQos {
  bool reliable = true;
  bool transient_local = false;  // /tf_static: late joiners get the last sample
  int depth = 10;
};

struct Ros2Options {
  uint32_t domain = 0;  // ROS_DOMAIN_ID
  // ROS topic names (the DDS topic is "rt" + name, rmw_cyclonedds's prefix).
  std::string odom_topic = "/odom";
  std::string scan_topic = "/scan";
  std::string battery_topic = "/battery_state";
  // std_msgs/Bool, true while the emergency stop is pressed (optional).
  std::string estop_topic = "/emergency_stop";
  std::string cmd_vel_topic = "/cmd_vel";
  std::string tf_topic = "/tf";
  std::string tf_static_topic = "/tf_static";
  // REP 105 frames.
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string scan_frame = "laser";  // the sim node's; a robot's scans carry their own
  // geometry_msgs/TwistStamped instead of Twist on cmd_vel (Jazzy's
  // diff_drive_controller and newer use the stamped form).
  bool cmd_vel_stamped = false;
  // QoS: readers of sensor data are best effort (they match reliable and
  // best-effort publishers); commands are reliable.
  TopicQos odom_qos{false, false, 5};
  TopicQos scan_qos{false, false, 5};
  TopicQos battery_qos{false, false, 5};
  // Best effort and volatile: it matches every publisher (a reliable or
  // transient-local reader would not match rclcpp's default volatile or a
  // best-effort writer, and the e-stop would be silently ignored).
  TopicQos estop_qos{false, false, 10};
  TopicQos cmd_vel_qos{true, false, 10};
  TopicQos tf_qos{true, false, 100};
  TopicQos tf_static_qos{true, true, 1};
  // cmd_vel is republished at this rate while the commanded speed is not
  // zero (many bases stop when commands stop).
  double cmd_rate_hz = 20;
  // A drive command older than this is not republished (zero is sent
  // instead): the runtime refreshes it every control period.
  double cmd_hold_s = 0.3;
  // No odometry or no usable scan for longer than this ⇒ motion refused (the
  // runtime stops and the movement fails). Negative: the robot model's
  // sensor_timeout parameter.
  double sensor_timeout_s = -1;
  // Whether a scan is required to move (a robot without a scanner: false).
  bool require_scan = true;
  // Odometry that moves farther than max_speed allows between two messages
  // (by this factor, plus jump_margin_m) counts as a jump: motion is refused
  // for sensor_timeout afterwards.
  double jump_factor = 2.0;
  double jump_margin_m = 0.05;
  // The scanner's mount on the base when /tf_static does not give it.
  double scan_mount_x = 0, scan_mount_y = 0, scan_mount_yaw = 0;
};

// The DDS topic name of a ROS topic: "rt/odom" for "/odom" (and "odom").
std::string DdsTopicName(std::string_view ros_topic);

// One option of the table: name, its default (as text) and meaning.
struct OptionInfo {
  std::string_view name;
  std::string_view help;
};
std::span<const OptionInfo> OptionTable();
// The option's current value as text ("true", "0.5", "/odom",
// "reliable,10", ...).
std::string OptionValue(const Ros2Options& o, std::string_view name);

// Sets one `KEY=VALUE`; false with `error` naming what is wrong. QoS values
// are `reliable|best_effort[,DEPTH][,transient_local]`.
bool SetOption(Ros2Options& o, std::string_view key_value, std::string* error);

}  // namespace ilmr::ros2
