// The ROS 2 bus options' table, parser and printer (see ros2_options.h).
#include "ros2/ros2_options.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace ilmr::ros2 {

std::string DdsTopicName(std::string_view ros_topic) {
  while (!ros_topic.empty() && ros_topic.front() == '/') ros_topic.remove_prefix(1);
  return "rt/" + std::string(ros_topic);
}

namespace {

enum class Kind : uint8_t { Text, Number, Count, Flag, Qos };

struct Row {
  OptionInfo info;
  Kind kind;
  void* (*field)(Ros2Options&);
  double min = 0, max = 0;  // Number, Count
};

#define ILMR_FIELD(member) [](Ros2Options& o) -> void* { return &o.member; }

const Row kRows[] = {
    {{"domain", "DDS domain id (ROS_DOMAIN_ID)"}, Kind::Count, ILMR_FIELD(domain), 0, 232},
    {{"odom_topic", "nav_msgs/msg/Odometry in"}, Kind::Text, ILMR_FIELD(odom_topic)},
    {{"scan_topic", "sensor_msgs/msg/LaserScan in"}, Kind::Text, ILMR_FIELD(scan_topic)},
    {{"battery_topic", "sensor_msgs/msg/BatteryState in (optional)"},
     Kind::Text,
     ILMR_FIELD(battery_topic)},
    {{"estop_topic", "std_msgs/msg/Bool in, true while the emergency stop is pressed (optional)"},
     Kind::Text,
     ILMR_FIELD(estop_topic)},
    {{"cmd_vel_topic", "geometry_msgs/msg/Twist (or TwistStamped) out"},
     Kind::Text,
     ILMR_FIELD(cmd_vel_topic)},
    {{"tf_topic", "tf2_msgs/msg/TFMessage (the sim node publishes odom -> base_link)"},
     Kind::Text,
     ILMR_FIELD(tf_topic)},
    {{"tf_static_topic", "tf2_msgs/msg/TFMessage with the scanner's mount"},
     Kind::Text,
     ILMR_FIELD(tf_static_topic)},
    {{"odom_frame", "REP 105 odometry frame"}, Kind::Text, ILMR_FIELD(odom_frame)},
    {{"base_frame", "REP 105 body frame"}, Kind::Text, ILMR_FIELD(base_frame)},
    {{"scan_frame", "the scanner's frame (the sim node's scans)"},
     Kind::Text,
     ILMR_FIELD(scan_frame)},
    {{"cmd_vel_stamped", "publish geometry_msgs/msg/TwistStamped instead of Twist"},
     Kind::Flag,
     ILMR_FIELD(cmd_vel_stamped)},
    {{"odom_qos", "QoS of the odometry reader"}, Kind::Qos, ILMR_FIELD(odom_qos)},
    {{"scan_qos", "QoS of the scan reader"}, Kind::Qos, ILMR_FIELD(scan_qos)},
    {{"battery_qos", "QoS of the battery reader"}, Kind::Qos, ILMR_FIELD(battery_qos)},
    {{"estop_qos", "QoS of the e-stop reader"}, Kind::Qos, ILMR_FIELD(estop_qos)},
    {{"cmd_vel_qos", "QoS of the cmd_vel writer"}, Kind::Qos, ILMR_FIELD(cmd_vel_qos)},
    {{"tf_qos", "QoS of /tf"}, Kind::Qos, ILMR_FIELD(tf_qos)},
    {{"tf_static_qos", "QoS of /tf_static"}, Kind::Qos, ILMR_FIELD(tf_static_qos)},
    {{"cmd_rate_hz", "cmd_vel republishing rate while moving (Hz)"},
     Kind::Number,
     ILMR_FIELD(cmd_rate_hz),
     1,
     200},
    {{"cmd_hold_s", "a drive command older than this is replaced by zero (s)"},
     Kind::Number,
     ILMR_FIELD(cmd_hold_s),
     0.05,
     5},
    {{"sensor_timeout_s",
      "no odometry or usable scan for this long stops the robot (s; -1: the model's "
      "sensor_timeout)"},
     Kind::Number,
     ILMR_FIELD(sensor_timeout_s),
     -1,
     10},
    {{"require_scan", "refuse motion without a recent usable scan"},
     Kind::Flag,
     ILMR_FIELD(require_scan)},
    {{"jump_factor", "odometry faster than this times max_speed is a jump"},
     Kind::Number,
     ILMR_FIELD(jump_factor),
     1,
     100},
    {{"jump_margin_m", "slack of the jump check (m)"},
     Kind::Number,
     ILMR_FIELD(jump_margin_m),
     0,
     10},
    {{"scan_mount_x", "scanner ahead of base_frame when /tf_static has no mount (m)"},
     Kind::Number,
     ILMR_FIELD(scan_mount_x),
     -100,
     100},
    {{"scan_mount_y", "scanner left of base_frame (m)"},
     Kind::Number,
     ILMR_FIELD(scan_mount_y),
     -100,
     100},
    {{"scan_mount_yaw", "scanner yaw on base_frame (rad)"},
     Kind::Number,
     ILMR_FIELD(scan_mount_yaw),
     -7,
     7},
};

#undef ILMR_FIELD

const Row* Find(std::string_view name) {
  for (const Row& r : kRows) {
    if (r.info.name == name) return &r;
  }
  return nullptr;
}

std::vector<std::string_view> Split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    size_t at = s.find(sep, start);
    out.push_back(s.substr(start, at == std::string_view::npos ? at : at - start));
    if (at == std::string_view::npos) return out;
    start = at + 1;
  }
}

bool ParseDouble(std::string_view s, double* out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, *out);
  return ec == std::errc{} && p == end && std::isfinite(*out);
}

bool ParseQos(std::string_view s, TopicQos* q, std::string* error) {
  TopicQos out;
  out.transient_local = false;
  bool have_kind = false;
  for (std::string_view part : Split(s, ',')) {
    double depth = 0;
    if (part == "reliable" || part == "best_effort") {
      out.reliable = part == "reliable";
      have_kind = true;
    } else if (part == "transient_local" || part == "volatile") {
      out.transient_local = part == "transient_local";
    } else if (ParseDouble(part, &depth) && depth >= 1 && depth <= 10000 &&
               depth == std::floor(depth)) {
      out.depth = static_cast<int>(depth);
    } else {
      *error = fmt::format(
          "`{}` is not a QoS part (reliable, best_effort, volatile, transient_local or a depth "
          "1..10000)",
          part);
      return false;
    }
  }
  if (!have_kind) {
    *error = "a QoS needs `reliable` or `best_effort`";
    return false;
  }
  *q = out;
  return true;
}

}  // namespace

std::span<const OptionInfo> OptionTable() {
  static const std::vector<OptionInfo> table = [] {
    std::vector<OptionInfo> t;
    for (const Row& r : kRows) t.push_back(r.info);
    return t;
  }();
  return table;
}

std::string OptionValue(const Ros2Options& o, std::string_view name) {
  const Row* r = Find(name);
  if (r == nullptr) return {};
  void* f = r->field(const_cast<Ros2Options&>(o));
  switch (r->kind) {
    case Kind::Text:
      return *static_cast<std::string*>(f);
    case Kind::Number:
      return fmt::format("{}", *static_cast<double*>(f));
    case Kind::Count:
      return fmt::format("{}", *static_cast<uint32_t*>(f));
    case Kind::Flag:
      return *static_cast<bool*>(f) ? "true" : "false";
    case Kind::Qos: {
      const auto* q = static_cast<const TopicQos*>(f);
      return fmt::format("{},{}{}", q->reliable ? "reliable" : "best_effort", q->depth,
                         q->transient_local ? ",transient_local" : "");
    }
  }
  return {};
}

bool SetOption(Ros2Options& o, std::string_view key_value, std::string* error) {
  const size_t eq = key_value.find('=');
  if (eq == std::string_view::npos) {
    *error = fmt::format("`{}` is not KEY=VALUE", key_value);
    return false;
  }
  const std::string_view key = key_value.substr(0, eq), value = key_value.substr(eq + 1);
  const Row* r = Find(key);
  if (r == nullptr) {
    std::string names;
    for (const Row& row : kRows) names += (names.empty() ? "" : ", ") + std::string(row.info.name);
    *error = fmt::format("unknown ROS 2 option `{}` (known: {})", key, names);
    return false;
  }
  void* f = r->field(o);
  switch (r->kind) {
    case Kind::Text:
      if (value.empty()) {
        *error = fmt::format("{} must not be empty", key);
        return false;
      }
      *static_cast<std::string*>(f) = std::string(value);
      return true;
    case Kind::Number:
    case Kind::Count: {
      double v = 0;
      if (!ParseDouble(value, &v) || v < r->min || v > r->max ||
          (r->kind == Kind::Count && v != std::floor(v))) {
        *error = fmt::format("{}={} is not a {} in [{}, {}]", key, value,
                             r->kind == Kind::Count ? "whole number" : "number", r->min, r->max);
        return false;
      }
      if (r->kind == Kind::Count) {
        *static_cast<uint32_t*>(f) = static_cast<uint32_t>(v);
      } else {
        *static_cast<double*>(f) = v;
      }
      return true;
    }
    case Kind::Flag:
      if (value == "true" || value == "1") {
        *static_cast<bool*>(f) = true;
      } else if (value == "false" || value == "0") {
        *static_cast<bool*>(f) = false;
      } else {
        *error = fmt::format("{}={} is not true or false", key, value);
        return false;
      }
      return true;
    case Kind::Qos:
      if (!ParseQos(value, static_cast<TopicQos*>(f), error)) {
        *error = fmt::format("{}: {}", key, *error);
        return false;
      }
      return true;
  }
  return false;
}

}  // namespace ilmr::ros2
