// The ROS 2 HAL backend (see ros2_backend.h): one bus thread takes what
// arrives and republishes cmd_vel; the runtime's thread reads the latest
// values under the mutex.
#include "ros2/ros2_backend.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "grammar/geometry.h"
#include "ros2/convert.h"

namespace ilmr::ros2 {

namespace {

std::string Fill(DiagId id, auto&&... args) {
  return fmt::format(fmt::runtime(Info(id).tmpl), args...);
}

// Takes every sample of `reader`, calling f(msg, info) for each valid one.
template <typename Msg, typename F>
void TakeAll(dds_entity_t reader, F&& f) {
  constexpr int kMax = 16;
  while (true) {
    void* samples[kMax] = {};
    dds_sample_info_t infos[kMax];
    const int n = dds_take(reader, samples, infos, kMax, kMax);
    if (n <= 0) return;
    for (int i = 0; i < n; ++i) {
      if (infos[i].valid_data) f(*static_cast<const Msg*>(samples[i]), infos[i]);
    }
    dds_return_loan(reader, samples, n);
    if (n < kMax) return;
  }
}

// How long after start a scan may come without its mount on /tf_static
// (transient local: it arrives with discovery) before that is a warning.
constexpr double kMountGrace = 2.0;  // s
// How much longer than the monotonic clock's interval two odometry stamps
// may be apart for the jump check (a burst delivers readings together).
constexpr double kStampSlack = 0.5;  // s

std::string_view Frame(const char* f) {
  std::string_view s = f == nullptr ? "" : f;
  while (!s.empty() && s.front() == '/') s.remove_prefix(1);
  return s;
}

}  // namespace

Ros2Backend::Ros2Backend(const RobotModel& model, Ros2Options options)
    : model_(model),
      opts_(std::move(options)),
      timeout_(opts_.sensor_timeout_s > 0 ? opts_.sensor_timeout_s : model.sensor_timeout),
      start_(std::chrono::steady_clock::now()),
      participant_(MakeParticipant(opts_.domain)) {
  const dds_entity_t p = participant_.get();
  odom_reader_ = MakeReader(p, MakeTopic(p, &nav_msgs_msg_dds__Odometry__desc, opts_.odom_topic),
                            opts_.odom_qos);
  scan_reader_ = MakeReader(
      p, MakeTopic(p, &sensor_msgs_msg_dds__LaserScan__desc, opts_.scan_topic), opts_.scan_qos);
  battery_reader_ =
      MakeReader(p, MakeTopic(p, &sensor_msgs_msg_dds__BatteryState__desc, opts_.battery_topic),
                 opts_.battery_qos);
  tf_static_reader_ =
      MakeReader(p, MakeTopic(p, &tf2_msgs_msg_dds__TFMessage__desc, opts_.tf_static_topic),
                 opts_.tf_static_qos);
  estop_reader_ = MakeReader(p, MakeTopic(p, &std_msgs_msg_dds__Bool__desc, opts_.estop_topic),
                             opts_.estop_qos);
  const dds_topic_descriptor_t* cmd_type = opts_.cmd_vel_stamped
                                               ? &geometry_msgs_msg_dds__TwistStamped__desc
                                               : &geometry_msgs_msg_dds__Twist__desc;
  const dds_entity_t cmd_topic = MakeTopic(p, cmd_type, opts_.cmd_vel_topic);
  cmd_writer_ = MakeWriter(p, cmd_topic, opts_.cmd_vel_qos);
  // Anyone else's commands on the same topic (ours are ignored).
  TopicQos any = opts_.cmd_vel_qos;
  any.reliable = false;
  cmd_reader_ = MakeReader(p, cmd_topic, any, /*ignore_local=*/true);

  waitset_ = Check(dds_create_waitset(p), "creating a waitset");
  for (dds_entity_t r : {odom_reader_, scan_reader_, battery_reader_, tf_static_reader_,
                         estop_reader_, cmd_reader_}) {
    Check(dds_set_status_mask(r, DDS_DATA_AVAILABLE_STATUS), "setting a status mask");
    Check(dds_waitset_attach(waitset_, r, r), "attaching a reader");
  }
  thread_ = std::thread([this] { Loop(); });
}

Ros2Backend::~Ros2Backend() {
  StopNow();
  quit_ = true;
  dds_waitset_set_trigger(waitset_, true);
  if (thread_.joinable()) thread_.join();
}

double Ros2Backend::Now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Ros2Backend::Loop() {
  const double period = 1.0 / opts_.cmd_rate_hz;
  while (!quit_) {
    // Wake for data, or when the next republication is due.
    double wait = period / 2;
    {
      std::lock_guard lock(mu_);
      if (last_sent_ >= 0) wait = std::clamp(last_sent_ + period - Now(), 0.001, period / 2);
    }
    dds_waitset_wait(waitset_, nullptr, 0, static_cast<dds_duration_t>(wait * 1e9));
    if (quit_) break;
    TakeOdometry();
    TakeScans();
    TakeBattery();
    TakeEStop();
    TakeTfStatic();
    TakeForeignCommands();
    PublishCommand(false);
  }
}

void Ros2Backend::Warn(std::string text) {
  if (std::find(warnings_.begin(), warnings_.end(), text) == warnings_.end())
    warnings_.push_back(std::move(text));
}

void Ros2Backend::TakeOdometry() {
  TakeAll<OdometryMsg>(odom_reader_, [&](const OdometryMsg& m, const dds_sample_info_t&) {
    const double now = Now();
    const PlanarOdometry o = PlanarOf(m);
    std::lock_guard lock(mu_);
    ++stats_.odometry;
    if (Frame(m.header.frame_id) != opts_.odom_frame)
      Warn(fmt::format("odometry frame_id is `{}`, expected `{}`", Frame(m.header.frame_id),
                       opts_.odom_frame));
    if (Frame(m.child_frame_id) != opts_.base_frame)
      Warn(fmt::format("odometry child_frame_id is `{}`, expected `{}`", Frame(m.child_frame_id),
                       opts_.base_frame));
    const double stamp = SecondsOf(m.header.stamp);
    const bool finite = std::isfinite(o.pose.x) && std::isfinite(o.pose.y) &&
                        std::isfinite(o.pose.h) && std::isfinite(o.twist.v) &&
                        std::isfinite(o.twist.omega);
    if (finite && raw_pose_) {
      // Time between the two readings: as received (the monotonic clock),
      // or by their stamps when a burst delivered them together. Stamps are
      // the wall clock, so their difference may add at most kStampSlack: a
      // wall-clock jump (NTP) cannot loosen the check (BAD-INPUTS T-10).
      double dt = now - last_odom_;
      if (stamp > raw_stamp_ && raw_stamp_ > 0)
        dt = std::max(dt, std::min(stamp - raw_stamp_, dt + kStampSlack));
      const double d = std::hypot(o.pose.x - raw_pose_->x, o.pose.y - raw_pose_->y);
      const double dh = std::abs(WrapAngle(o.pose.h - raw_pose_->h));
      const double reach = opts_.jump_factor * model_.max_speed * dt + opts_.jump_margin_m;
      const double turn = opts_.jump_factor * model_.max_speed * model_.max_curvature * dt + 0.1;
      if (d > reach || dh > turn) {
        ++stats_.jumps;
        jump_until_ = now + timeout_;
        jump_note_ = Fill(DiagId::RosOdometryJump, fmt::format("{:.2f}", d),
                          fmt::format("{:.2f}", dt), fmt::format("{:.2f}", reach));
        if (d <= reach)
          jump_note_ = Fill(DiagId::RosOdometryJump,
                            fmt::format("{:.2f} m and turned {:.1f}°", d, Rad2Deg(dh)),
                            fmt::format("{:.2f}", dt), fmt::format("{:.2f}", reach));
      } else {
        odometer_ += d;
      }
    }
    if (finite) {
      raw_pose_ = o.pose;
      raw_stamp_ = stamp;
      if (pending_locate_) {
        frame_ = FromFrame(*pending_locate_, Inverse(o.pose));
        pending_locate_.reset();
      }
      if (std::abs(o.twist.v) > 0.01) curvature_ = o.twist.omega / o.twist.v;
    }
    last_odom_ = now;
    hal::Odometry v;
    v.pose = finite ? FromFrame(frame_, o.pose) : o.pose;
    v.speed = o.twist.v;
    v.curvature = finite ? curvature_ : o.twist.omega;
    v.distance = odometer_;
    odo_ = hal::Reading<hal::Odometry>{v, now, ++seq_};
  });
}

void Ros2Backend::TakeTfStatic() {
  TakeAll<TfMsg>(tf_static_reader_, [&](const TfMsg& m, const dds_sample_info_t&) {
    std::lock_guard lock(mu_);
    for (uint32_t i = 0; i < m.transforms._length; ++i) {
      const auto& t = m.transforms._buffer[i];
      if (Frame(t.header.frame_id) != opts_.base_frame) continue;
      mounts_[std::string(Frame(t.child_frame_id))] = hal::Pose{
          t.transform.translation.x, t.transform.translation.y, YawOf(t.transform.rotation)};
    }
  });
}

void Ros2Backend::TakeScans() {
  TakeAll<LaserScanMsg>(scan_reader_, [&](const LaserScanMsg& m, const dds_sample_info_t&) {
    const double now = Now();
    std::lock_guard lock(mu_);
    ++stats_.scans;
    const std::string_view frame = Frame(m.header.frame_id);
    hal::Pose mount{opts_.scan_mount_x, opts_.scan_mount_y, opts_.scan_mount_yaw};
    stats_.mount_from_tf = false;
    if (frame == opts_.base_frame) {
      mount = {};
    } else if (auto it = mounts_.find(std::string(frame)); it != mounts_.end()) {
      mount = it->second;
      stats_.mount_from_tf = true;
    } else if (now > kMountGrace) {
      Warn(
          fmt::format("no {} transform {} -> {} seen; the scanner's mount is taken from the "
                      "scan_mount_* options",
                      opts_.tf_static_topic, opts_.base_frame, frame));
    }
    const hal::Pose base = odo_ ? odo_->value.pose : hal::Pose{};
    std::optional<hal::LaserScan> s = HalScanOf(m, FromFrame(base, mount));
    if (!s) {
      ++stats_.unusable_scans;
      Warn(fmt::format("a LaserScan with {} beams, angle_increment {}, range_max {} was ignored",
                       m.ranges._length, m.angle_increment, m.range_max));
      return;
    }
    const bool nan = NanBeams(m) > 0;
    stats_.nan_scans += nan ? 1 : 0;
    last_scan_nan_ = nan;
    if (!nan) last_usable_scan_ = now;
    laser_ = hal::Reading<double>{s->ranges[hal::LaserScan::kBeams / 2], now, ++seq_};
    scan_ = hal::Reading<hal::LaserScan>{*s, now, ++seq_};
  });
}

void Ros2Backend::TakeBattery() {
  TakeAll<BatteryMsg>(battery_reader_, [&](const BatteryMsg& m, const dds_sample_info_t&) {
    const double now = Now();
    std::lock_guard lock(mu_);
    ++stats_.batteries;
    // power_supply_status 1 is POWER_SUPPLY_STATUS_CHARGING.
    battery_ =
        hal::Reading<hal::BatteryState>{{m.voltage, m.power_supply_status == 1}, now, ++seq_};
  });
}

void Ros2Backend::TakeEStop() {
  TakeAll<BoolMsg>(estop_reader_, [&](const BoolMsg& m, const dds_sample_info_t&) {
    std::lock_guard lock(mu_);
    ++stats_.estops;
    estop_pressed_ = m.data;
    if (m.data) last_press_ = Now();
  });
}

// A press is seen for kPressHold after its message even if a release came
// right behind it (a bouncing contact, a driver that sends the press once):
// the Hal looks every tick, well within it, and latches.
constexpr double kPressHold = 0.2;  // s

bool Ros2Backend::EStopPressed() const {
  std::lock_guard lock(mu_);
  return estop_pressed_ || (last_press_ >= 0 && Now() - last_press_ < kPressHold);
}

void Ros2Backend::TakeForeignCommands() {
  auto seen = [&] {
    std::lock_guard lock(mu_);
    ++stats_.foreign_cmd;
    foreign_until_ = Now() + std::max(1.0, timeout_);
  };
  if (opts_.cmd_vel_stamped) {
    TakeAll<TwistStampedMsg>(cmd_reader_,
                             [&](const TwistStampedMsg&, const dds_sample_info_t&) { seen(); });
  } else {
    TakeAll<TwistMsg>(cmd_reader_, [&](const TwistMsg&, const dds_sample_info_t&) { seen(); });
  }
}

void Ros2Backend::Write(const hal::DriveCommand& cmd) {
  const BodyTwist t = TwistOfDrive(cmd);
  if (opts_.cmd_vel_stamped) {
    TwistStampedMsg m{};
    m.header.stamp = TimeOf(RosNow());
    m.header.frame_id = opts_.base_frame.data();
    m.twist.linear.x = t.v;
    m.twist.angular.z = t.omega;
    dds_write(cmd_writer_, &m);
  } else {
    TwistMsg m{};
    m.linear.x = t.v;
    m.angular.z = t.omega;
    dds_write(cmd_writer_, &m);
  }
  last_sent_ = Now();
  ++stats_.cmd_sent;
}

void Ros2Backend::PublishCommand(bool force) {
  std::lock_guard lock(mu_);
  const double now = Now();
  hal::DriveCommand cmd = cmd_;
  // A command the runtime stopped refreshing, or odometry long gone: zero.
  if (stopped_ || cmd_time_ < 0 || now - cmd_time_ > opts_.cmd_hold_s || last_odom_ < 0 ||
      now - last_odom_ > 2 * timeout_) {
    cmd.speed = 0;
  }
  const bool due = force || last_sent_ < 0 || now - last_sent_ >= 1.0 / opts_.cmd_rate_hz - 1e-3;
  if (!due) return;
  if (cmd.speed != 0) {
    Write(cmd);
    zeros_to_send_ = 3;  // when it drops to zero, say so a few times
  } else if (zeros_to_send_ > 0 || force) {
    Write(cmd);
    zeros_to_send_ = std::max(0, zeros_to_send_ - 1);
  }
}

void Ros2Backend::SetDrive(const hal::DriveCommand& cmd) {
  bool changed = false;
  {
    std::lock_guard lock(mu_);
    if (stopped_) return;
    changed = std::abs(cmd.speed - cmd_.speed) > 1e-4 ||
              std::abs(cmd.curvature - cmd_.curvature) > 1e-4 || cmd_time_ < 0;
    cmd_ = cmd;
    cmd_time_ = Now();
  }
  if (changed) PublishCommand(true);
}

void Ros2Backend::StopNow() {
  {
    std::lock_guard lock(mu_);
    stopped_ = true;
    cmd_.speed = 0;
    for (int i = 0; i < 3; ++i) Write(cmd_);
    zeros_to_send_ = 0;
  }
  dds_wait_for_acks(cmd_writer_, DDS_MSECS(500));
}

void Ros2Backend::SetPose(const hal::Pose& pose) {
  std::lock_guard lock(mu_);
  if (!raw_pose_) {
    pending_locate_ = pose;
    return;
  }
  frame_ = FromFrame(pose, Inverse(*raw_pose_));
  if (odo_) odo_->value.pose = pose;
}

void Ros2Backend::Submit(hal::RequestId id, const hal::Request& request) {
  std::lock_guard lock(mu_);
  acks_[id] = {id, false,
               fmt::format("{} `{}` has no ROS 2 standard interface; the ROS 2 bus supports "
                           "driving, odometry, scans and the battery only",
                           hal::RequestKindName(request.kind), request.name),
               Now()};
}

std::optional<hal::Ack> Ros2Backend::TakeAck(hal::RequestId id) {
  std::lock_guard lock(mu_);
  auto it = acks_.find(id);
  if (it == acks_.end()) return std::nullopt;
  hal::Ack a = it->second;
  acks_.erase(it);
  return a;
}

std::optional<hal::Reading<hal::Odometry>> Ros2Backend::LatestOdometry() const {
  std::lock_guard lock(mu_);
  return odo_;
}
std::optional<hal::Reading<hal::LaserScan>> Ros2Backend::LatestScan() const {
  std::lock_guard lock(mu_);
  return scan_;
}
std::optional<hal::Reading<hal::BatteryState>> Ros2Backend::LatestBattery() const {
  std::lock_guard lock(mu_);
  return battery_;
}
std::optional<hal::Reading<double>> Ros2Backend::LatestDevice(std::string_view name) const {
  std::lock_guard lock(mu_);
  if (name == "laser") return laser_;
  return std::nullopt;
}

std::optional<hal::MotionBlock> Ros2Backend::BlockedLocked(double now) const {
  const std::string t = fmt::format("{:.2f}", timeout_);
  if (last_odom_ < 0)
    return hal::MotionBlock{
        DiagId::RosNoRobot,
        Fill(DiagId::RosNoRobot, "odometry", DdsTopicName(opts_.odom_topic), t, opts_.domain)};
  if (now - last_odom_ > timeout_)
    return hal::MotionBlock{DiagId::RunSensorStale, Fill(DiagId::RunSensorStale, "odometry",
                                                         fmt::format("{:.2f}", now - last_odom_))};
  if (opts_.require_scan) {
    if (last_scan_nan_ && (last_usable_scan_ < 0 || now - last_usable_scan_ > timeout_))
      return hal::MotionBlock{DiagId::RunSensorNonFinite,
                              Fill(DiagId::RunSensorNonFinite, "scanner")};
    if (last_usable_scan_ < 0)
      return hal::MotionBlock{
          DiagId::RosNoRobot,
          Fill(DiagId::RosNoRobot, "scan", DdsTopicName(opts_.scan_topic), t, opts_.domain)};
    if (now - last_usable_scan_ > timeout_)
      return hal::MotionBlock{
          DiagId::RunSensorStale,
          Fill(DiagId::RunSensorStale, "scanner", fmt::format("{:.2f}", now - last_usable_scan_))};
  }
  if (now < jump_until_) return hal::MotionBlock{DiagId::RosOdometryJump, jump_note_};
  if (now < foreign_until_)
    return hal::MotionBlock{DiagId::RosForeignCommand,
                            Fill(DiagId::RosForeignCommand, DdsTopicName(opts_.cmd_vel_topic))};
  return std::nullopt;
}

std::optional<hal::MotionBlock> Ros2Backend::MotionBlocked() const {
  std::lock_guard lock(mu_);
  return BlockedLocked(Now());
}

bool Ros2Backend::WaitForRobot(double timeout_s, std::string* missing) {
  const double until = Now() + timeout_s;
  while (true) {
    {
      std::lock_guard lock(mu_);
      const bool odo = last_odom_ >= 0;
      const bool scan = !opts_.require_scan || stats_.scans > 0;
      if (odo && scan) return true;
      if (Now() >= until) {
        *missing = !odo ? "odometry on " + DdsTopicName(opts_.odom_topic)
                        : "scan on " + DdsTopicName(opts_.scan_topic);
        return false;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

BusStats Ros2Backend::Stats() const {
  std::lock_guard lock(mu_);
  return stats_;
}

std::vector<std::string> Ros2Backend::Warnings() const {
  std::lock_guard lock(mu_);
  return warnings_;
}

}  // namespace ilmr::ros2
