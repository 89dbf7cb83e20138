// A ROS 2 robot driver in miniature for the tests of tests/ros2 (over real
// DDS on loopback, in the suite's network namespace): it publishes /odom at
// 20 Hz and /scan at 10 Hz as a driver would, and keeps every /cmd_vel
// sample it receives.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hal/hal.h"
#include "ros2/convert.h"
#include "ros2/dds.h"

namespace ilmr::ros2 {

using namespace std::chrono_literals;

// A ROS 2 robot driver in miniature: /odom at 20 Hz, /scan at 10 Hz, and
// every /cmd_vel sample it receives.
class FakeRobot {
 public:
  explicit FakeRobot(bool stamped = false) : stamped_(stamped), p_(MakeParticipant(0)) {
    odom_w_ = MakeWriter(p_.get(), MakeTopic(p_.get(), &nav_msgs_msg_dds__Odometry__desc, "/odom"),
                         {true, false, 10});
    scan_w_ =
        MakeWriter(p_.get(), MakeTopic(p_.get(), &sensor_msgs_msg_dds__LaserScan__desc, "/scan"),
                   {false, false, 5});
    cmd_r_ = MakeReader(p_.get(),
                        MakeTopic(p_.get(),
                                  stamped ? &geometry_msgs_msg_dds__TwistStamped__desc
                                          : &geometry_msgs_msg_dds__Twist__desc,
                                  "/cmd_vel"),
                        {true, false, 100});
    thread_ = std::thread([this] { Loop(); });
  }
  ~FakeRobot() {
    quit_ = true;
    thread_.join();
  }

  std::atomic<bool> publish_odom{true}, publish_scan{true}, nan_scan{false};
  std::atomic<double> x{1}, y{2}, yaw{0.5}, v{0.2}, omega{0.1};

  struct Cmd {
    double t, v, omega;
    std::string frame;
  };
  std::vector<Cmd> Commands() {
    std::lock_guard lock(mu_);
    return cmds_;
  }
  void ClearCommands() {
    std::lock_guard lock(mu_);
    cmds_.clear();
  }
  // Waits until a command satisfies `pred` (at most `timeout`).
  template <typename P>
  bool WaitFor(P pred, std::chrono::duration<double> timeout = 2s) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      for (const Cmd& c : Commands()) {
        if (pred(c)) return true;
      }
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }

 private:
  void Loop() {
    int tick = 0;
    while (!quit_) {
      if (publish_odom) {
        OdometryMsg m{};
        m.header.stamp = TimeOf(RosNow());
        m.header.frame_id = const_cast<char*>("odom");
        m.child_frame_id = const_cast<char*>("base_link");
        m.pose.pose.position = {x, y, 0};
        m.pose.pose.orientation = QuaternionOfYaw(yaw);
        m.twist.twist.linear.x = v;
        m.twist.twist.angular.z = omega;
        dds_write(odom_w_, &m);
      }
      if (publish_scan && tick % 2 == 0) {
        std::vector<float> r(361, 4.0f);
        r[10] = std::numeric_limits<float>::infinity();
        if (nan_scan) r[20] = std::numeric_limits<float>::quiet_NaN();
        LaserScanMsg s{};
        s.header.stamp = TimeOf(RosNow());
        s.header.frame_id = const_cast<char*>("base_link");
        s.angle_min = static_cast<float>(hal::LaserScan::kFirstAngle);
        s.angle_increment = static_cast<float>(hal::LaserScan::kStep);
        s.range_min = 0.05f;
        s.range_max = 30;
        s.ranges._length = s.ranges._maximum = 361;
        s.ranges._buffer = r.data();
        dds_write(scan_w_, &s);
      }
      void* samples[16] = {};
      dds_sample_info_t infos[16];
      const int n = dds_take(cmd_r_, samples, infos, 16, 16);
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        Cmd c{RosNow(), 0, 0, ""};
        if (stamped_) {
          const auto* t = static_cast<const TwistStampedMsg*>(samples[i]);
          c = {c.t, t->twist.linear.x, t->twist.angular.z, t->header.frame_id};
        } else {
          const auto* t = static_cast<const TwistMsg*>(samples[i]);
          c = {c.t, t->linear.x, t->angular.z, ""};
        }
        std::lock_guard lock(mu_);
        cmds_.push_back(c);
      }
      if (n > 0) dds_return_loan(cmd_r_, samples, n);
      ++tick;
      std::this_thread::sleep_for(50ms);
    }
  }

  bool stamped_;
  Entity p_;
  dds_entity_t odom_w_ = 0, scan_w_ = 0, cmd_r_ = 0;
  std::mutex mu_;
  std::vector<Cmd> cmds_;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

// The e-stop button of a robot: /emergency_stop (std_msgs/Bool, latched).
class EStopButton {
 public:
  EStopButton() : p_(MakeParticipant(0)) {
    w_ = MakeWriter(p_.get(), MakeTopic(p_.get(), &std_msgs_msg_dds__Bool__desc, "/emergency_stop"),
                    {true, true, 1});
  }
  void Publish(bool pressed) {
    BoolMsg m{};
    m.data = pressed;
    dds_write(w_, &m);
  }

 private:
  Entity p_;
  dds_entity_t w_ = 0;
};

}  // namespace ilmr::ros2
