// ilmr-sim-node: the bundled simulator as a ROS 2 node over Cyclone DDS (no
// ROS installation). It runs the simulator on the wall clock (10 ms physics
// steps) and
//   publishes  /odom        nav_msgs/Odometry      (odom -> base_link, 10 Hz, reliable)
//              /scan        sensor_msgs/LaserScan  (frame laser, 10 Hz, best effort;
//                                                   no echo is +inf per REP 117)
//              /battery_state sensor_msgs/BatteryState (1 Hz, best effort)
//              /emergency_stop std_msgs/Bool      (on change and at 1 Hz, reliable,
//                                                   transient local; `--fault estop@T`)
//              /tf          tf2_msgs/TFMessage     (odom -> base_link with each odometry)
//              /tf_static   tf2_msgs/TFMessage     (base_link -> laser, transient local)
//   obeys      /cmd_vel     geometry_msgs/Twist (or TwistStamped): v and ω become
//                           speed and curvature ω/v, checked by the same Hal as
//                           ilmr-run's (a harmful command stops the robot); no
//                           command for --cmd-timeout seconds stops it, as real
//                           bases do.
// Test hooks: --fault injects ilmr-run's faults (simulator/faults.h), --report writes the ground
// truth at exit (SIGINT/SIGTERM or --duration).
//   ilmr-sim-node [--robot NAME|FILE] [--world NAME|FILE] [--seed N] [--domain N]
//                 [--ros2 KEY=VALUE].. [--cmd-timeout S] [--duration S]
//                 [--fault KIND@T[:VALUE][,until=U]].. [--report FILE] [--trace FILE]
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <thread>

#include "grammar/geometry.h"
#include "hal/hal.h"
#include "model/robot_model.h"
#include "ros2/convert.h"
#include "ros2/dds.h"
#include "ros2/ros2_options.h"
#include "simulator/faults.h"
#include "simulator/simulator.h"
#include "simulator/world.h"
#include "tools/cli_checks.h"

namespace {

using namespace ilmr;
using namespace ilmr::ros2;

std::atomic<bool> g_quit{false};
void OnSignal(int) {
  g_quit = true;
}

class SimNode {
 public:
  SimNode(sim::World world, const RobotModel& model, sim::SimConfig config, Ros2Options opts,
          double cmd_timeout, const std::vector<sim::Fault>& faults)
      : model_(model),
        opts_(std::move(opts)),
        // ilmr-run's faults (simulator/faults.h), in the simulator from its
        // start-up readings on: what it does not publish the node does not
        // either, and readings keep their age.
        sim_(std::move(world), model_, config, faults),
        hal_(sim_, model_),
        cmd_timeout_(cmd_timeout),
        participant_(MakeParticipant(opts_.domain)) {
    const dds_entity_t p = participant_.get();
    // What ROS 2 publishers use: odometry with the default QoS, sensor
    // data best effort, tf reliable (depth 100), tf_static transient local.
    odom_w_ = MakeWriter(p, MakeTopic(p, &nav_msgs_msg_dds__Odometry__desc, opts_.odom_topic),
                         {true, false, 10});
    scan_w_ = MakeWriter(p, MakeTopic(p, &sensor_msgs_msg_dds__LaserScan__desc, opts_.scan_topic),
                         {false, false, 5});
    battery_w_ =
        MakeWriter(p, MakeTopic(p, &sensor_msgs_msg_dds__BatteryState__desc, opts_.battery_topic),
                   {false, false, 5});
    tf_w_ = MakeWriter(p, MakeTopic(p, &tf2_msgs_msg_dds__TFMessage__desc, opts_.tf_topic),
                       opts_.tf_qos);
    // The e-stop's state as robots publish it: reliable and latched.
    estop_w_ = MakeWriter(p, MakeTopic(p, &std_msgs_msg_dds__Bool__desc, opts_.estop_topic),
                          {true, true, 1});
    tf_static_w_ =
        MakeWriter(p, MakeTopic(p, &tf2_msgs_msg_dds__TFMessage__desc, opts_.tf_static_topic),
                   opts_.tf_static_qos);
    const dds_topic_descriptor_t* cmd_type = opts_.cmd_vel_stamped
                                                 ? &geometry_msgs_msg_dds__TwistStamped__desc
                                                 : &geometry_msgs_msg_dds__Twist__desc;
    cmd_r_ = MakeReader(p, MakeTopic(p, cmd_type, opts_.cmd_vel_topic), opts_.cmd_vel_qos);
  }

  // Runs until a signal or `duration` seconds; returns the exit status.
  int Run(double duration, bool quiet, std::ostream* trace);
  void WriteReport(const std::string& path) const;

 private:
  void TakeCommands(double now);
  void PublishTfStatic();
  void PublishOdometry();
  void PublishScan();
  void PublishBattery();
  void PublishEStop(bool pressed);

  RobotModel model_;
  Ros2Options opts_;
  sim::Simulator sim_;
  hal::Hal hal_;
  double cmd_timeout_;
  Entity participant_;
  dds_entity_t odom_w_ = 0, scan_w_ = 0, battery_w_ = 0, tf_w_ = 0, tf_static_w_ = 0, cmd_r_ = 0;
  dds_entity_t estop_w_ = 0;
  double last_cmd_ = -1;
  double curvature_ = 0;
  uint64_t commands_ = 0, refused_ = 0, timeouts_ = 0;
  double max_cmd_speed_ = 0;
  std::string last_refusal_;
};

void SimNode::PublishTfStatic() {
  const hal::Pose m = sim_.ScannerMount();
  geometry_msgs_msg_dds__TransformStamped_ t{};
  t.header.stamp = TimeOf(RosNow());
  t.header.frame_id = opts_.base_frame.data();
  t.child_frame_id = opts_.scan_frame.data();
  t.transform.translation = {m.x, m.y, 0.3};
  t.transform.rotation = QuaternionOfYaw(m.h);
  TfMsg msg{};
  msg.transforms._length = msg.transforms._maximum = 1;
  msg.transforms._buffer = &t;
  dds_write(tf_static_w_, &msg);
}

void SimNode::TakeCommands(double now) {
  auto apply = [&](const TwistMsg& t) {
    ++commands_;
    last_cmd_ = now;
    max_cmd_speed_ = std::max(max_cmd_speed_, std::abs(t.linear.x));
    const hal::DriveCommand d = DriveOfTwist({t.linear.x, t.angular.z}, curvature_,
                                             std::numeric_limits<double>::infinity());
    // The same checks as ilmr-run's HAL: a harmful command stops the robot.
    hal::Verdict v = hal_.Drive(d.speed, d.curvature);
    if (!v) {
      ++refused_;
      if (v.reason != last_refusal_) fmt::print(stderr, "ilmr-sim-node: refused: {}\n", v.reason);
      last_refusal_ = v.reason;
      hal_.Stop();
      return;
    }
    curvature_ = d.curvature;
  };
  void* samples[8] = {};
  dds_sample_info_t infos[8];
  int n = 0;
  while ((n = dds_take(cmd_r_, samples, infos, 8, 8)) > 0) {
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      if (opts_.cmd_vel_stamped) {
        apply(static_cast<const TwistStampedMsg*>(samples[i])->twist);
      } else {
        apply(*static_cast<const TwistMsg*>(samples[i]));
      }
    }
    dds_return_loan(cmd_r_, samples, n);
    if (n < 8) break;
  }
  // Bases stop when commands stop.
  if (last_cmd_ >= 0 && now - last_cmd_ > cmd_timeout_ && hal_.LastDrive().speed != 0) {
    ++timeouts_;
    hal_.Stop();
  }
}

// A message's stamp: now on the ROS clock, less the reading's age (a stale
// reading stays stale on the bus).
TimeMsg StampOf(double sim_now, double reading_stamp) {
  return TimeOf(RosNow() - (sim_now - reading_stamp));
}

void SimNode::PublishOdometry() {
  const hal::Reading<hal::Odometry> r = *sim_.LatestOdometry();
  const hal::Pose pose = r.value.pose;
  OdometryMsg m{};
  m.header.stamp = StampOf(sim_.Now(), r.stamp);
  m.header.frame_id = opts_.odom_frame.data();
  m.child_frame_id = opts_.base_frame.data();
  m.pose.pose.position = {pose.x, pose.y, 0};
  m.pose.pose.orientation = QuaternionOfYaw(pose.h);
  // Diagonal covariances (x, y, yaw) of the simulator's noise model.
  m.pose.covariance[0] = m.pose.covariance[7] = 1e-4;
  m.pose.covariance[35] = 1e-4;
  m.twist.twist.linear.x = r.value.speed;
  m.twist.twist.angular.z = r.value.speed * r.value.curvature;
  m.twist.covariance[0] = m.twist.covariance[35] = 1e-4;
  dds_write(odom_w_, &m);

  geometry_msgs_msg_dds__TransformStamped_ tf{};
  tf.header = m.header;
  tf.child_frame_id = m.child_frame_id;
  tf.transform.translation = {pose.x, pose.y, 0};
  tf.transform.rotation = m.pose.pose.orientation;
  TfMsg msg{};
  msg.transforms._length = msg.transforms._maximum = 1;
  msg.transforms._buffer = &tf;
  dds_write(tf_w_, &msg);
}

void SimNode::PublishScan() {
  const hal::Reading<hal::LaserScan> r = *sim_.LatestScan();
  const hal::LaserScan& s = r.value;
  std::vector<float> ranges(hal::LaserScan::kBeams);
  for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
    const double d = s.ranges[static_cast<size_t>(i)];
    // No echo is +inf (REP 117); a NaN (an injected fault) stays NaN.
    ranges[static_cast<size_t>(i)] = d >= s.max_range || std::isinf(d)
                                         ? std::numeric_limits<float>::infinity()
                                         : static_cast<float>(d);
  }
  LaserScanMsg m{};
  m.header.stamp = StampOf(sim_.Now(), r.stamp);
  m.header.frame_id = opts_.scan_frame.data();
  m.angle_min = static_cast<float>(hal::LaserScan::kFirstAngle);
  m.angle_max = static_cast<float>(-hal::LaserScan::kFirstAngle);
  m.angle_increment = static_cast<float>(hal::LaserScan::kStep);
  m.scan_time = static_cast<float>(1.0 / sim_.Config().scan_hz);
  m.range_min = 0.05f;
  m.range_max = static_cast<float>(s.max_range);
  m.ranges._length = m.ranges._maximum = static_cast<uint32_t>(ranges.size());
  m.ranges._buffer = ranges.data();
  dds_write(scan_w_, &m);
}

void SimNode::PublishBattery() {
  const hal::BatteryState b = sim_.LatestBattery()->value;
  BatteryMsg m{};
  m.header.stamp = TimeOf(RosNow());
  m.header.frame_id = opts_.base_frame.data();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  m.voltage = static_cast<float>(b.voltage);
  m.temperature = m.current = m.charge = m.capacity = m.design_capacity = m.percentage = nan;
  m.power_supply_status = b.charging ? 1 : 2;  // CHARGING : DISCHARGING
  m.present = true;
  m.location = const_cast<char*>("");
  m.serial_number = const_cast<char*>("");
  dds_write(battery_w_, &m);
}

void SimNode::PublishEStop(bool pressed) {
  BoolMsg m{};
  m.data = pressed;
  dds_write(estop_w_, &m);
}

int SimNode::Run(double duration, bool quiet, std::ostream* trace) {
  using clock = std::chrono::steady_clock;
  PublishTfStatic();
  bool estop = sim_.EStopPressed();
  PublishEStop(estop);
  const auto start = clock::now();
  uint64_t odo_seq = 0, scan_seq = 0, bat_seq = 0;
  double next_status = 0;
  if (trace != nullptr) *trace << "t,x,y,h,v,curvature\n";
  while (!g_quit && sim_.Now() < duration) {
    const double wall = std::chrono::duration<double>(clock::now() - start).count();
    // Catch up with the wall clock (a loaded machine), then sleep.
    if (sim_.Now() > wall) {
      std::this_thread::sleep_for(std::chrono::duration<double>(sim_.Now() - wall));
      continue;
    }
    TakeCommands(sim_.Now());
    sim_.Step();
    const double t = sim_.Now();
    if (auto o = sim_.LatestOdometry(); o && o->seq != odo_seq) {
      odo_seq = o->seq;
      PublishOdometry();
      if (trace != nullptr) {
        const auto& tr = sim_.Truth();
        *trace << fmt::format("{:.3f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n", t, tr.pose.x,
                              tr.pose.y, tr.pose.h, tr.speed, tr.curvature);
      }
    }
    if (auto s = sim_.LatestScan(); s && s->seq != scan_seq) {
      scan_seq = s->seq;
      PublishScan();
    }
    if (auto b = sim_.LatestBattery(); b && b->seq != bat_seq) {
      bat_seq = b->seq;
      PublishBattery();
      PublishEStop(estop);  // the e-stop's state, with the battery's (1 Hz)
    }
    if (sim_.EStopPressed() != estop) PublishEStop(estop = !estop);
    if (!quiet && t >= next_status) {
      next_status = t + 5;
      const hal::Pose p = sim_.TruePose();
      fmt::print(stderr,
                 "ilmr-sim-node: t={:.1f} s x={:.2f} y={:.2f} h={:.1f}° v={:.2f} ({} cmds)\n", t,
                 p.x, p.y, Rad2Deg(p.h), sim_.Truth().speed, commands_);
    }
  }
  return 0;
}

void SimNode::WriteReport(const std::string& path) const {
  std::ofstream out(path);
  const hal::Pose p = sim_.TruePose();
  out << fmt::format(
      "{{\n  \"sim_time_s\": {:.3f},\n  \"true_pose\": {{\"x\": {:.4f}, \"y\": {:.4f}, "
      "\"h_deg\": {:.3f}}},\n  \"true_distance_m\": {:.4f},\n  \"true_speed\": {:.4f},\n"
      "  \"collisions\": {},\n  \"commands\": {},\n  \"refused\": {},\n  \"cmd_timeouts\": {},\n"
      "  \"max_cmd_speed\": {:.4f}\n}}\n",
      sim_.Now(), p.x, p.y, Rad2Deg(p.h), sim_.TrueDistance(), sim_.Truth().speed,
      sim_.CollisionCount(), commands_, refused_, timeouts_, max_cmd_speed_);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ilmr-sim-node: the ILMR simulator as a ROS 2 node over Cyclone DDS (publishes /odom, "
      "/scan,\n/battery_state, /tf, /tf_static; obeys /cmd_vel). Runs on the wall clock until "
      "SIGINT/SIGTERM or --duration.\nCYCLONEDDS_URI configures the network as for any ROS 2 "
      "node using rmw_cyclonedds."};
  std::string robot(kDefaultRobot), world_name(sim::kDefaultWorld), report, trace_path;
  uint64_t seed = 1;
  double cmd_timeout = 0.5, duration = 3600;
  std::vector<std::string> ros2_opts, fault_specs;
  uint32_t domain = 0;
  bool domain_given = false, quiet = false;
  app.add_option("--robot", robot,
                 "robot model: " + tools::NameList(BundledRobotNames()) + " or a ROBO.INI file");
  app.add_option("--world", world_name,
                 "world: " + tools::NameList(sim::BundledWorldNames()) + " or a .world file");
  app.add_option("--seed", seed, "seed of the simulator's noise (default 1)");
  app.add_option("--domain", domain, "ROS 2 domain id (default: ROS_DOMAIN_ID, else 0)")
      ->each([&](const std::string&) { domain_given = true; });
  app.add_option("--ros2", ros2_opts, "a ROS 2 option KEY=VALUE (docs/ROS2.md); repeatable")
      ->allow_extra_args(false);
  app.add_option("--cmd-timeout", cmd_timeout,
                 "stop when no /cmd_vel arrived for this long (s, default 0.5)")
      ->check(CLI::PositiveNumber);
  app.add_option("--duration", duration, "exit after this many seconds (default 3600)")
      ->check(CLI::PositiveNumber);
  app.add_option("--fault", fault_specs,
                 "inject a fault KIND@T[:VALUE][,until=U] (s since start), as ilmr-run --fault "
                 "takes it: " +
                     sim::FaultNames() + "; repeatable")
      ->allow_extra_args(false);
  app.add_option("--report", report, "write the ground truth as JSON at exit");
  app.add_option("--trace", trace_path, "write the true pose as CSV at the odometry rate");
  app.add_flag("-q,--quiet", quiet, "no status lines");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  Ros2Options opts;
  if (const char* env = std::getenv("ROS_DOMAIN_ID"); env != nullptr && *env != '\0') {
    std::string error;
    if (!SetOption(opts, std::string("domain=") + env, &error)) {
      fmt::print(stderr, "ilmr-sim-node: ROS_DOMAIN_ID: {}\n", error);
      return 2;
    }
  }
  if (domain_given) opts.domain = domain;
  for (const std::string& kv : ros2_opts) {
    std::string error;
    if (!SetOption(opts, kv, &error)) {
      fmt::print(stderr, "ilmr-sim-node: --ros2 {}: {}\n", kv, error);
      return 2;
    }
  }
  std::vector<sim::Fault> faults;
  for (const std::string& spec : fault_specs) {
    auto f = sim::ParseFault(spec);
    if (!f) {
      fmt::print(stderr, "ilmr-sim-node: --fault {}: {} (kinds: {})\n", spec, f.error(),
                 sim::FaultNames());
      return 2;
    }
    faults.push_back(*f);
  }
  SourceManager sm;
  DiagnosticEngine diags;
  auto model = LoadRobotModel(robot, sm, diags);
  auto world = model ? sim::LoadWorldFor(world_name, *model, sm, diags) : std::nullopt;
  for (const auto& d : diags.All()) std::cerr << FormatText(sm, d) << '\n';
  if (!model || !world) return 2;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::unique_ptr<std::ofstream> trace;
  if (!trace_path.empty()) trace = std::make_unique<std::ofstream>(trace_path);
  try {
    sim::SimConfig config{.seed = seed};
    config.scan_hz = 10;
    SimNode node(std::move(*world), *model, config, opts, cmd_timeout, faults);
    if (!quiet)
      fmt::print(stderr, "ilmr-sim-node: {} in {} on ROS 2 domain {}\n", model->name, world_name,
                 opts.domain);
    const int rc = node.Run(duration, quiet, trace.get());
    if (!report.empty()) node.WriteReport(report);
    return rc;
  } catch (const DdsError& e) {
    fmt::print(stderr, "ilmr-sim-node: {}\n", e.what());
    return 2;
  }
}
