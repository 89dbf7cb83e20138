// HAL ↔ ROS 2 message conversions (see convert.h).
#include "ros2/convert.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "grammar/geometry.h"

namespace ilmr::ros2 {

double YawOf(const QuaternionMsg& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

QuaternionMsg QuaternionOfYaw(double yaw) {
  return {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)};
}

TimeMsg TimeOf(double seconds) {
  double whole = std::floor(seconds);
  auto ns = static_cast<int64_t>(std::llround((seconds - whole) * 1e9));
  if (ns >= 1000000000) {
    whole += 1;
    ns -= 1000000000;
  }
  return {static_cast<int32_t>(whole), static_cast<uint32_t>(ns)};
}

double SecondsOf(const TimeMsg& t) {
  return t.sec + t.nanosec * 1e-9;
}

double RosNow() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

BodyTwist TwistOfDrive(const hal::DriveCommand& cmd) {
  return {cmd.speed, cmd.speed * cmd.curvature};
}

hal::DriveCommand DriveOfTwist(const BodyTwist& t, double previous_curvature, double max_curvature,
                               double min_speed) {
  hal::DriveCommand d;
  d.speed = std::isfinite(t.v) ? t.v : 0;
  double c = previous_curvature;
  if (std::abs(d.speed) >= min_speed && std::isfinite(t.omega)) c = t.omega / d.speed;
  d.curvature = std::clamp(std::isfinite(c) ? c : 0.0, -max_curvature, max_curvature);
  return d;
}

PlanarOdometry PlanarOf(const OdometryMsg& m) {
  const auto& p = m.pose.pose;
  return {{p.position.x, p.position.y, YawOf(p.orientation)},
          {m.twist.twist.linear.x, m.twist.twist.angular.z}};
}

size_t NanBeams(const LaserScanMsg& m) {
  size_t n = 0;
  for (uint32_t i = 0; i < m.ranges._length; ++i) n += std::isnan(m.ranges._buffer[i]) ? 1 : 0;
  return n;
}

std::optional<hal::LaserScan> HalScanOf(const LaserScanMsg& m, const hal::Pose& origin) {
  const double inc = m.angle_increment;
  const uint32_t n = m.ranges._length;
  if (n == 0 || m.ranges._buffer == nullptr || !std::isfinite(inc) || inc == 0 ||
      !std::isfinite(m.angle_min) || !std::isfinite(m.range_max) || !(m.range_max > 0)) {
    return std::nullopt;
  }
  hal::LaserScan s;
  s.max_range = m.range_max;
  s.origin = origin;
  // The scanner's own stamp (the Hal's stuck check: one scan sent again keeps it).
  if (const double t = SecondsOf(m.header.stamp); std::isfinite(t) && t > 0) s.acquired = t;
  const double rmin = std::isfinite(m.range_min) ? std::max(0.0f, m.range_min) : 0.0;
  for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
    const double a = hal::LaserScan::BeamAngle(i);
    const double k = std::round((a - m.angle_min) / inc);
    double r = s.max_range;
    if (k >= 0 && k < n) {
      const double v = m.ranges._buffer[static_cast<uint32_t>(k)];
      // REP 117: NaN is an erroneous beam, +Inf no echo within range (free),
      // −Inf an object too close to measure. Out of the limits is never free
      // (BAD-INPUTS H-06): below range_min (negative included) is "too
      // close" as well, and a finite value beyond range_max is erroneous.
      if (std::isnan(v) || (std::isfinite(v) && v > m.range_max)) {
        r = std::numeric_limits<double>::quiet_NaN();
      } else if (v < rmin) {
        r = rmin;
      } else if (std::isfinite(v)) {
        r = std::min(v, s.max_range);
      }
    }
    s.ranges[static_cast<size_t>(i)] = r;
  }
  return s;
}

}  // namespace ilmr::ros2
