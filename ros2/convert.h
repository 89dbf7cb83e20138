// Conversions between the HAL's values and the ROS 2 messages, per REP 103
// (SI units; x forward, y left, z up; yaw counter-clockwise from +x) and REP
// 105 (odometry in the odom frame, the body's twist in base_link). Pure
// functions: no DDS entities, so they are tested on their own.
#pragma once

#include <optional>
#include <string_view>

#include "hal/hal.h"
#include "model/robot_model.h"
#include "ros2/ros2_msgs.h"

namespace ilmr::ros2 {

using OdometryMsg = nav_msgs_msg_dds__Odometry_;
using LaserScanMsg = sensor_msgs_msg_dds__LaserScan_;
using BatteryMsg = sensor_msgs_msg_dds__BatteryState_;
using BoolMsg = std_msgs_msg_dds__Bool_;
using TwistMsg = geometry_msgs_msg_dds__Twist_;
using TwistStampedMsg = geometry_msgs_msg_dds__TwistStamped_;
using TfMsg = tf2_msgs_msg_dds__TFMessage_;
using QuaternionMsg = geometry_msgs_msg_dds__Quaternion_;
using TimeMsg = builtin_interfaces_msg_dds__Time_;

// The yaw of a quaternion (rotation about z; roll and pitch ignored), and the
// quaternion of a yaw.
double YawOf(const QuaternionMsg& q);
QuaternionMsg QuaternionOfYaw(double yaw);

// builtin_interfaces/Time of seconds since the epoch, and back.
TimeMsg TimeOf(double seconds);
double SecondsOf(const TimeMsg& t);
// The wall clock (system_clock) as ROS 2 stamps it, in seconds.
double RosNow();

// The HAL's drive command as a body twist: v = speed, ω = speed·curvature
// for every vehicle kind (front-steered and articulated robots steer by
// curvature; a differential drive realises the same arc).
struct BodyTwist {
  double v = 0;      // m/s along base_link x
  double omega = 0;  // rad/s about base_link z
};
BodyTwist TwistOfDrive(const hal::DriveCommand& cmd);

// A twist as the HAL's drive command: curvature ω/v; when |v| is below
// `min_speed` the curvature cannot be told and `previous` is kept (turning
// on the spot is not a command the HAL has). The curvature is clamped to
// ±max_curvature of the model.
hal::DriveCommand DriveOfTwist(const BodyTwist& t, double previous_curvature, double max_curvature,
                               double min_speed = 1e-3);

// Frame transforms: FromFrame, ToFrame, Inverse of grammar/geometry.h.

// The planar pose and twist of an Odometry message (pose in its frame_id,
// twist in child_frame_id as nav_msgs/Odometry defines).
struct PlanarOdometry {
  hal::Pose pose;
  BodyTwist twist;
};
PlanarOdometry PlanarOf(const OdometryMsg& m);

// A ROS scan resampled to the HAL's 361 beams (−90°…+90° of the scanner's
// heading in 0.5° steps), each from the nearest ROS beam:
//   finite and within [range_min, range_max]  → the range;
//   +inf (REP 117: no return)                 → no echo (max_range);
//   −inf (REP 117: too close to measure), or
//     finite below range_min (negative too)   → range_min: an obstacle,
//     never free space (BAD-INPUTS H-06);
//   NaN (REP 117: an erroneous reading), or
//     finite beyond range_max                 → NaN: the HAL's finiteness
//     check then refuses the scan;
//   a HAL beam outside the ROS scan's field   → no echo.
// `origin` is the scanner's pose in the HAL's frame. nullopt when the message
// itself is unusable (no beams, a zero or non-finite angle_increment).
std::optional<hal::LaserScan> HalScanOf(const LaserScanMsg& m, const hal::Pose& origin);
// How many of the message's beams are NaN.
size_t NanBeams(const LaserScanMsg& m);

}  // namespace ilmr::ros2
