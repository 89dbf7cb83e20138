// The checking layer of the HAL: readings are handed out only when they are
// there, recent and finite; writes are refused when they exceed the robot
// model's limits. Every refusal and every sensor fault becomes a HalReport
// with the registry's diagnostic text.
#include "hal/hal.h"

#include <algorithm>
#include <cmath>

#include "model/body.h"

namespace ilmr::hal {

std::string_view RequestKindName(RequestKind k) {
  return NameIn(kRequestKindNames, k);
}

namespace {
// The manipulation tasks (the catalog's choices for manipulate).
constexpr std::string_view kManipulateTasks[] = {"take", "leave", "getball", "giveball"};
}  // namespace

std::string_view LocModeName(LocMode m) {
  return NameIn(kLocModeNames, m);
}

std::optional<LocMode> LocModeFromName(std::string_view name) {
  return ValueNamed<LocMode>(kLocModeNames, name);
}

std::string_view SensorName(SensorId s) {
  return NameIn(kSensorNames, s);
}

namespace {
// The slip check allows the fixes' own noise: this many of their stated
// sigmas on the chord between two of them.
constexpr double kSlipNoiseSigmas = 3.5;

bool Finite(const Pose& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.h);
}
}  // namespace

bool AllFinite(const Odometry& v) {
  return Finite(v.pose) && std::isfinite(v.speed) && std::isfinite(v.curvature) &&
         std::isfinite(v.distance);
}
bool AllFinite(const LaserScan& v) {
  for (double r : v.ranges) {
    if (!std::isfinite(r)) return false;
  }
  for (float i : v.intensity) {
    if (!std::isfinite(i)) return false;
  }
  return Finite(v.origin) && std::isfinite(v.max_range);
}
bool AllFinite(const NavFix& v) {
  return Finite(v.pose);
}
bool AllFinite(const BatteryState& v) {
  return std::isfinite(v.voltage);
}
bool AllFinite(const std::vector<TargetSighting>& v) {
  for (const auto& t : v) {
    if (!std::isfinite(t.x) || !std::isfinite(t.y) || !std::isfinite(t.bearing) ||
        !std::isfinite(t.distance) || !std::isfinite(t.width)) {
      return false;
    }
  }
  return true;
}
bool AllFinite(double v) {
  return std::isfinite(v);
}

std::string OutOfRange(const Odometry& v, const RobotModel&) {
  if (v.distance < 0) return fmt::format("odometer {:.3f} m, below 0", v.distance);
  return {};
}
std::string OutOfRange(const LaserScan& v, const RobotModel&) {
  if (!(v.max_range > 0)) return fmt::format("max_range {} m, not above 0", v.max_range);
  for (size_t i = 0; i < v.ranges.size(); ++i) {
    const double r = v.ranges[i];
    if (r < 0 || r > v.max_range) {
      return fmt::format("beam {} at {:.3f} m, outside 0…{} m", i, r, v.max_range);
    }
    const float k = v.intensity[i];
    if (k < 0 || k > 1) return fmt::format("beam {} intensity {}, outside 0…1", i, k);
  }
  return {};
}
std::string OutOfRange(const NavFix& v, const RobotModel&) {
  if (v.sigma_xy < 0 || v.sigma_h < 0) {
    return fmt::format("fix accuracy {} m, {} rad, below 0", v.sigma_xy, v.sigma_h);
  }
  return {};
}
std::string OutOfRange(const BatteryState& v, const RobotModel& model) {
  if (v.voltage < 0) return fmt::format("battery {:.2f} V, below 0", v.voltage);
  if (model.low_battery > 0 && v.voltage > 2 * model.low_battery) {
    return fmt::format("battery {:.2f} V, above twice low_battery ({} V)", v.voltage,
                       model.low_battery);
  }
  return {};
}
std::string OutOfRange(const std::vector<TargetSighting>& v, const RobotModel&) {
  for (const auto& t : v) {
    if (t.distance < 0 || t.width < 0) {
      return fmt::format("target `{}` at {:.2f} m, {:.2f} m wide: below 0", t.color, t.distance,
                         t.width);
    }
  }
  return {};
}
std::string OutOfRange(double, const RobotModel&) {
  return {};  // a device's reading has no range of its own (actuator ranges bound requests)
}

namespace {
std::string Fill(DiagId id, auto&&... args) {
  return fmt::format(fmt::runtime(Info(id).tmpl), args...);
}
}  // namespace

Hal::Hal(RobotBackend& backend, const RobotModel& model, HalConfig config)
    : backend_(backend),
      model_(model),
      config_(config),
      field_(FieldConfigFrom(model)),
      field_limit_(model.max_speed) {}

template <typename T>
SensorRead<T> Hal::Check(SensorId s, Seen& seen, const std::optional<Reading<T>>& r, double max_age,
                         std::string_view name) {
  SensorRead<T> out;
  if (!r) return out;
  out.age = Now() - r->stamp;
  // A fault is reported once, when the sensor turns faulty; each read says why.
  auto faulty = [&](ReadStatus status, DiagId id, std::string message) {
    out.status = status;
    out.fault_id = id;
    out.fault = std::move(message);
    if (!seen.faulty) reports_.push_back({id, out.fault, Now(), s});
    seen.faulty = true;
    return out;
  };
  if (!AllFinite(r->value) || !std::isfinite(r->stamp)) {
    return faulty(ReadStatus::Invalid, DiagId::RunSensorNonFinite,
                  Fill(DiagId::RunSensorNonFinite, name));
  }
  // Out of range is invalid, not "nothing there" (BAD-INPUTS H-06): only a
  // beam at exactly max_range means no echo.
  if (std::string what = OutOfRange(r->value, model_); !what.empty()) {
    return faulty(ReadStatus::Invalid, DiagId::RunSensorOutOfRange,
                  Fill(DiagId::RunSensorOutOfRange, name, what));
  }
  if (out.age > max_age) {
    return faulty(ReadStatus::Stale, DiagId::RunSensorStale,
                  Fill(DiagId::RunSensorStale, name, fmt::format("{:.2f}", out.age)));
  }
  seen.faulty = false;
  seen.valid_once = true;
  out.status = ReadStatus::Ok;
  out.is_new = r->seq != seen.seq;
  seen.seq = r->seq;
  out.reading = r;
  return out;
}

SensorRead<Odometry> Hal::ReadOdometry() {
  SuperviseEStop();
  auto r =
      Check(SensorId::Odometry, seen_[static_cast<int>(SensorId::Odometry)],
            backend_.LatestOdometry(), config_.max_odometry_age, SensorName(SensorId::Odometry));
  if (r.ok() && r.is_new) Supervise(*r.reading);
  return r;
}

// How far beyond max_speed × Δt (m) the odometry may move between two
// readings before it counts as a jump: navigation fixes correct the dead
// reckoning by centimetres.
constexpr double kJumpSlack = 0.2;

void Hal::Supervise(const Reading<Odometry>& r) {
  const Odometry& o = r.value;
  // A locate() moves the pose on purpose: the readings up to the first one
  // taken after it are not compared.
  bool located = false;
  if (located_at_) {
    located = true;
    if (r.stamp > *located_at_ + 1e-9) located_at_.reset();
  }
  if (last_odometry_ && !located && !protective_ && !backend_.MotionBlocked()) {
    const Pose& a = last_odometry_->value.pose;
    const double dt = std::max(r.stamp - last_odometry_->stamp, 0.0);
    const double moved = std::hypot(o.pose.x - a.x, o.pose.y - a.y);
    const double possible = model_.max_speed * dt + kJumpSlack;
    if (moved > possible) {
      LatchProtectiveStop(DiagId::RunOdometryJump,
                          Fill(DiagId::RunOdometryJump, fmt::format("{:.2f}", moved),
                               fmt::format("{:.2f}", dt), fmt::format("{:.2f}", possible)));
    }
  }
  const std::optional<double> previous =
      last_odometry_ ? std::optional<double>(last_odometry_->stamp) : std::nullopt;
  last_odometry_ = r;
  // The drive watchdog: the command is reached within the acceleration
  // (and steering-rate) limits, plus drive_follow_time.
  const double now = r.stamp;
  const double cmd_v = last_drive_.speed;
  const bool speed_off =
      std::abs(o.speed - cmd_v) > config_.drive_tolerance + 0.5 * std::abs(cmd_v);
  if (!speed_off) speed_off_since_.reset();
  if (speed_off && !speed_off_since_) speed_off_since_ = now;
  const double speed_grace =
      config_.drive_follow_time + std::abs(cmd_v) / std::max(model_.max_accel, 1e-3);
  SuperviseSteering(o, now, previous ? std::max(now - *previous, 0.0) : 0.0);
  const bool curv_off = std::abs(o.speed) > 0.05 && std::abs(last_drive_.speed) > 0.05 &&
                        std::abs(o.curvature - last_drive_.curvature) > config_.curvature_tolerance;
  if (!curv_off) curvature_off_since_.reset();
  if (curv_off && !curvature_off_since_) curvature_off_since_ = now;
  const double curv_grace = config_.drive_follow_time +
                            2 * model_.max_curvature / std::max(model_.curinc, 1e-3) +
                            model_.steering_lag;
  SuperviseFixes(r);
  if (protective_) return;
  const auto battery = backend_.LatestBattery();
  const double critical = config_.critical_battery * model_.low_battery;
  if (battery && std::isfinite(battery->value.voltage) && !battery->value.charging &&
      battery->value.voltage < critical) {
    LatchProtectiveStop(
        DiagId::RunProtectiveStop,
        fmt::format("the battery is at {:.2f} V, below the critical {:.2f} V "
                    "({:.0f} % of low_battery)",
                    battery->value.voltage, critical, 100 * config_.critical_battery));
  } else if (speed_off_since_ && now - *speed_off_since_ > speed_grace) {
    LatchProtectiveStop(
        DiagId::RunDriveNotFollowing,
        Fill(DiagId::RunDriveNotFollowing, fmt::format("{:.2f}", cmd_v),
             fmt::format("{:.2f}", o.speed), fmt::format("{:.1f}", now - *speed_off_since_)));
  } else if (steer_off_since_ && now - *steer_off_since_ > config_.steering_follow_time) {
    LatchProtectiveStop(
        DiagId::RunSteeringNotFollowing,
        Fill(DiagId::RunSteeringNotFollowing, fmt::format("{:.2f}", last_drive_.curvature),
             fmt::format("{:.2f}", steer_expected_), fmt::format("{:.2f}", o.curvature),
             fmt::format("{:.1f}", now - *steer_off_since_)));
  } else if (curvature_off_since_ && now - *curvature_off_since_ > curv_grace) {
    // The slower rule, for a steering the model above does not describe.
    LatchProtectiveStop(
        DiagId::RunSteeringNotFollowing,
        Fill(DiagId::RunSteeringNotFollowing, fmt::format("{:.2f}", last_drive_.curvature),
             fmt::format("{:.2f}", last_drive_.curvature), fmt::format("{:.2f}", o.curvature),
             fmt::format("{:.1f}", now - *curvature_off_since_)));
  }
}

void Hal::SuperviseSteering(const Odometry& o, double now, double dt) {
  // Where the steering should be: the command approached at curinc, then
  // the first-order lag (the simulator's vehicle, and a real actuator's
  // first approximation). The command of this interval may have changed
  // anywhere in it: that change is allowed on top of the tolerance.
  const double cmd = std::clamp(last_drive_.curvature, -model_.max_curvature, model_.max_curvature);
  const double goal_before = steer_goal_;
  steer_goal_ += std::clamp(cmd - steer_goal_, -model_.curinc * dt, model_.curinc * dt);
  const double k = model_.steering_lag > 0 ? 1 - std::exp(-dt / model_.steering_lag) : 1;
  steer_expected_ += k * (steer_goal_ - steer_expected_);
  const double allowance = config_.steering_tolerance + std::abs(steer_goal_ - goal_before);
  // Off: farther from the command than the steering should be by now (a
  // steering quicker than the model is no fault), while the robot drives.
  const bool driving = std::abs(o.speed) > config_.steering_min_speed &&
                       std::abs(last_drive_.speed) > config_.steering_min_speed;
  const bool off = driving && std::isfinite(o.curvature) &&
                   std::abs(o.curvature - cmd) > std::abs(steer_expected_ - cmd) + allowance;
  if (!off) steer_off_since_.reset();
  if (off && !steer_off_since_) steer_off_since_ = now;
}

void Hal::SuperviseFixes(const Reading<Odometry>& r) {
  const std::optional<Reading<NavFix>> fix = backend_.LatestFix();
  if (!fix) return;  // no navigation subsystem, or no fix yet
  const double age = Now() - fix->stamp;
  const bool finite = AllFinite(fix->value) && std::isfinite(fix->stamp);
  if (!finite || age > config_.max_fix_age) {
    slip_window_.clear();
    if ((fixes_seen_ || !finite) && !fixes_lost_) {
      fixes_lost_ = true;
      // Not a safety input: a report (ilmr-run's notes), not a stop.
      reports_.push_back(
          {finite ? DiagId::RunSensorStale : DiagId::RunSensorNonFinite,
           fmt::format("navigation fixes lost ({}); the pose is dead reckoning from here and its "
                       "error grows with the distance driven",
                       finite ? fmt::format("the last is {:.2f} s old", age) : "non-finite"),
           Now(), SensorId::NavFix});
    }
    return;
  }
  fixes_seen_ = true;
  fixes_lost_ = false;
  if (!slip_window_.empty() && slip_window_.back().stamp >= fix->stamp) return;  // not new
  // A fix taken before the last locate() is in the old frame: a stretch
  // from it to the next would be the locate's jump, not a slip.
  if (last_locate_ && fix->stamp <= *last_locate_) return;
  // A cusp reverses the odometer's sense: the stretch starts again (and
  // after a locate(), which moves the fixes' frame).
  const int dir = r.value.speed > 0.01 ? 1 : r.value.speed < -0.01 ? -1 : 0;
  if (dir != 0 && slip_direction_ != 0 && dir != slip_direction_) slip_window_.clear();
  if (dir != 0) slip_direction_ = dir;
  // The odometer at the fix's time (they come from different sensors).
  const double odometer = r.value.distance + std::abs(r.value.speed) * (fix->stamp - r.stamp);
  slip_window_.push_back({fix->value.pose, odometer, fix->stamp, fix->value.sigma_xy});
  // Straight: every fix of the stretch within slip_max_turn of the newest.
  const double h = fix->value.pose.h;
  for (size_t i = slip_window_.size() - 1; i-- > 0;) {
    if (std::abs(ilmr::WrapAngle(slip_window_[i].pose.h - h)) > config_.slip_max_turn) {
      slip_window_.erase(slip_window_.begin(), slip_window_.begin() + static_cast<long>(i) + 1);
      break;
    }
  }
  auto chord = [](const FixSample& a, const FixSample& b) {
    return std::hypot(b.pose.x - a.pose.x, b.pose.y - a.pose.y);
  };
  // The shortest recent stretch of at least slip_window.
  while (slip_window_.size() > 2 &&
         chord(slip_window_[1], slip_window_.back()) >= config_.slip_window)
    slip_window_.pop_front();
  const FixSample& a = slip_window_.front();
  const FixSample& b = slip_window_.back();
  const double moved = chord(a, b);
  if (protective_ || moved < config_.slip_window) return;
  const double counted = b.odometer - a.odometer;
  // The chord between two fixes is as uncertain as they say they are: a
  // satellite fix (locmode(gps), 5 cm) is not a slip at every stretch.
  const double noise = kSlipNoiseSigmas * std::sqrt(2.0) * std::max(a.sigma, b.sigma);
  if (std::abs(counted - moved) >
      std::max(config_.slip_tolerance, noise) + config_.slip_fraction * moved) {
    // Feedback that disagrees with the ground (H-11): the drive watchdog's id.
    LatchProtectiveStop(DiagId::RunDriveNotFollowing,
                        fmt::format("the wheels slip: odometry counted {:.2f} m while the "
                                    "navigation fixes moved {:.2f} m (over {:.1f} s)",
                                    counted, moved, b.stamp - a.stamp));
  }
}

void Hal::LatchProtectiveStop(DiagId id, std::string message) {
  std::string text = Fill(DiagId::RunProtectiveStop, message);
  reports_.push_back({id, text, Now(), SensorId::Odometry});
  protective_ = HalReport{id, std::move(text), Now(), SensorId::Odometry};
}

void Hal::SuperviseEStop() {
  // The e-stop outranks any other cause: whatever was latched, the host
  // halts every task now.
  if (!backend_.EStopPressed() || InEStop()) return;
  LatchProtectiveStop(DiagId::RunEStop, Fill(DiagId::RunEStop, Now()));
}

Verdict Hal::ResetProtectiveStop() {
  if (backend_.EStopPressed()) {
    return Verdict::Refuse(
        DiagId::RunInputRefused,
        Fill(DiagId::RunInputRefused, "the emergency stop is still pressed; release it first"));
  }
  protective_.reset();
  slip_window_.clear();
  speed_off_since_.reset();
  curvature_off_since_.reset();
  steer_off_since_.reset();
  last_odometry_.reset();
  return Verdict::Accept();
}

std::optional<Ack> Hal::PollAck(RequestId id) {
  if (auto ack = backend_.TakeAck(id)) {
    submitted_.erase(id);
    return ack;
  }
  auto it = submitted_.find(id);
  if (it == submitted_.end() || Now() - it->second <= config_.max_ack_wait) return std::nullopt;
  submitted_.erase(it);
  std::string why = Fill(DiagId::RunRequestTimeout, config_.max_ack_wait);
  reports_.push_back({DiagId::RunRequestTimeout,
                      fmt::format("{} [{}]", why, Info(DiagId::RunRequestTimeout).name), Now(),
                      SensorId::Device});
  return Ack{id, false, std::move(why), Now(), DiagId::RunRequestTimeout};
}
SensorRead<LaserScan> Hal::ReadScan() {
  Seen& seen = seen_[static_cast<int>(SensorId::Scanner)];
  auto r = Check(SensorId::Scanner, seen, backend_.LatestScan(), config_.max_scan_age,
                 SensorName(SensorId::Scanner));
  if (!r.ok()) return r;
  if (r.is_new) {
    const bool was_stuck = scan_stuck_;
    scan_stuck_ = ScanStuck(r.value());
    if (scan_stuck_ && !was_stuck) {
      const std::string_view name = SensorName(SensorId::Scanner);
      if (stuck_by_stamp_) {
        reports_.push_back({DiagId::RunSensorStuckStanding,
                            Fill(DiagId::RunSensorStuckStanding, name, stamp_repeats_ + 1,
                                 fmt::format("{:.2f} s", *repeat_acquired_)),
                            Now(), SensorId::Scanner});
      } else {
        const Odometry o = backend_.LatestOdometry()->value;  // ScanStuck needs one (a copy)
        const std::string moved =
            fmt::format("{:.2f} m and turned {:.1f}°", o.distance - repeat_odometer_,
                        Rad2Deg(std::abs(WrapAngle(o.pose.h - repeat_pose_->h))));
        reports_.push_back({DiagId::RunSensorStuck,
                            Fill(DiagId::RunSensorStuck, name, scan_repeats_ + 1, moved), Now(),
                            SensorId::Scanner});
      }
      stuck_message_ = reports_.back().message;
    }
  }
  if (scan_stuck_) {
    r.status = ReadStatus::Invalid;
    r.fault_id = stuck_by_stamp_ ? DiagId::RunSensorStuckStanding : DiagId::RunSensorStuck;
    r.fault = stuck_message_;
    r.reading.reset();
    seen.faulty = true;
  }
  return r;
}

bool Hal::ScanStuck(const LaserScan& scan) {
  const auto odo = backend_.LatestOdometry();
  const bool same = have_repeat_ && scan.ranges == repeated_ranges_;
  // The scanner's own stamp: repeated with the ranges, one scan is sent again.
  const bool same_stamp =
      same && scan.acquired && repeat_acquired_ && *scan.acquired <= *repeat_acquired_;
  stamp_repeats_ = same_stamp ? stamp_repeats_ + 1 : 0;
  repeat_acquired_ = scan.acquired;
  if (!same) {
    have_repeat_ = true;
    repeated_ranges_ = scan.ranges;
    scan_repeats_ = 0;
    repeat_pose_ = odo ? std::optional<Pose>(odo->value.pose) : std::nullopt;
    repeat_odometer_ = odo ? odo->value.distance : 0;
    return false;
  }
  if (!repeat_pose_ && odo) {
    // The repeats began before the first odometry: they count from here.
    repeat_pose_ = odo->value.pose;
    repeat_odometer_ = odo->value.distance;
    scan_repeats_ = -1;  // this scan is the first of them
  }
  ++scan_repeats_;
  // While the robot moves: a scan with (almost) no echo looks the same
  // wherever the robot is (an open field), so it cannot tell.
  const auto echoes = std::count_if(scan.ranges.begin(), scan.ranges.end(),
                                    [&](double r) { return r < scan.max_range; });
  if (scan_repeats_ + 1 >= kStuckScans && echoes >= kStuckMinEchoes && odo && repeat_pose_) {
    const double moved = odo->value.distance - repeat_odometer_;
    const double turned = std::abs(WrapAngle(odo->value.pose.h - repeat_pose_->h));
    if (moved >= kStuckMove || turned >= kStuckTurn) {
      stuck_by_stamp_ = false;
      return true;
    }
  }
  // Moving or standing: new readings of one scan under its own stamp.
  stuck_by_stamp_ = stamp_repeats_ + 1 >= kStuckScans;
  return stuck_by_stamp_;
}
SensorRead<NavFix> Hal::ReadFix() {
  return Check(SensorId::NavFix, seen_[static_cast<int>(SensorId::NavFix)], backend_.LatestFix(),
               config_.max_fix_age, SensorName(SensorId::NavFix));
}
SensorRead<BatteryState> Hal::ReadBattery() {
  return Check(SensorId::Battery, seen_[static_cast<int>(SensorId::Battery)],
               backend_.LatestBattery(), config_.max_battery_age, SensorName(SensorId::Battery));
}
SensorRead<std::vector<TargetSighting>> Hal::ReadTargets() {
  return Check(SensorId::Camera, seen_[static_cast<int>(SensorId::Camera)],
               backend_.LatestTargets(), config_.max_camera_age, SensorName(SensorId::Camera));
}
SensorRead<double> Hal::ReadDevice(std::string_view name) {
  auto it = devices_seen_.find(name);
  if (it == devices_seen_.end()) it = devices_seen_.emplace(std::string(name), Seen{}).first;
  return Check(SensorId::Device, it->second, backend_.LatestDevice(name), config_.max_device_age,
               name);
}

Verdict Hal::Refuse(DiagId id, std::string reason) {
  reports_.push_back({id, reason, Now(), SensorId::Device});
  return Verdict::Refuse(id, std::move(reason));
}

namespace {
// Rounding slack on the limits, so a value computed to be exactly the
// limit (a clipped curvature, a scaled speed) is not refused.
constexpr double kLimitSlack = 1e-9;
}  // namespace

Verdict Hal::Drive(double speed, double curvature) {
  if (!std::isfinite(speed) || std::abs(speed) > model_.max_speed + kLimitSlack) {
    return Refuse(DiagId::RunSpeedAboveMax,
                  Fill(DiagId::RunSpeedAboveMax, speed, model_.max_speed));
  }
  if (!std::isfinite(curvature) || std::abs(curvature) > model_.max_curvature + kLimitSlack) {
    return Refuse(DiagId::RunCurvatureAboveMax,
                  Fill(DiagId::RunCurvatureAboveMax, curvature, model_.max_curvature));
  }
  SuperviseEStop();
  const bool slows = speed == 0 || (std::abs(speed) < std::abs(last_drive_.speed) - 1e-9 &&
                                    std::signbit(speed) == std::signbit(last_drive_.speed));
  if (!slows) {
    if (protective_) return Verdict::Refuse(DiagId::RunProtectiveStop, protective_->message);
    if (auto block = backend_.MotionBlocked()) return Refuse(block->id, block->reason);
    if (!sources_ready_ && !SuperviseSources(/*motion_wanted=*/true)) {
      if (protective_) return Verdict::Refuse(DiagId::RunProtectiveStop, protective_->message);
      Verdict held = Verdict::Accept();
      held.held = true;
      return held;
    }
  }
  request_ = {speed, curvature};
  last_drive_ = FieldShaped(0);
  shaping_ = std::abs(last_drive_.speed) + 1e-12 < std::abs(speed);
  backend_.SetDrive(last_drive_);
  return Verdict::Accept();
}

bool Hal::SuperviseSources(bool motion_wanted) {
  if (sources_ready_) return true;
  // The reads mark a valid reading (Check); a stuck scan is not one.
  (void)ReadOdometry();
  if (backend_.HasScanner()) (void)ReadScan();
  const bool odometry = seen_[static_cast<int>(SensorId::Odometry)].valid_once;
  const bool scanner =
      !backend_.HasScanner() || seen_[static_cast<int>(SensorId::Scanner)].valid_once;
  sources_ready_ = odometry && scanner;
  if (!sources_ready_ && motion_wanted) AwaitSources();
  return sources_ready_;
}

namespace {
// What a source gave instead of a valid reading, for RunSensorNeverValid.
template <typename T>
std::string_view WhatInstead(const SensorRead<T>& r) {
  if (r.status == ReadStatus::Pending) return "nothing was published";
  if (r.status == ReadStatus::Stale) return "every reading was too old";
  switch (r.fault_id) {
    case DiagId::RunSensorNonFinite:
      return "its readings were non-finite";
    case DiagId::RunSensorOutOfRange:
      return "its readings were out of range";
    default:
      return "its readings were stuck";
  }
}
}  // namespace

void Hal::AwaitSources() {
  struct Source {
    SensorId id;
    double timeout;
  };
  std::vector<Source> missing;
  if (!seen_[static_cast<int>(SensorId::Odometry)].valid_once)
    missing.push_back({SensorId::Odometry, config_.max_odometry_age});
  if (backend_.HasScanner() && !seen_[static_cast<int>(SensorId::Scanner)].valid_once)
    missing.push_back({SensorId::Scanner, config_.max_scan_age});
  if (missing.empty()) return;
  const double now = Now();
  if (!held_since_) {
    held_since_ = now;
    std::string names;
    double wait = missing.front().timeout;
    for (const Source& m : missing) {
      names += fmt::format("{}`{}`", names.empty() ? "" : " and ", SensorName(m.id));
      wait = std::min(wait, m.timeout);
    }
    reports_.push_back({DiagId::RunAwaitingSensors,
                        Fill(DiagId::RunAwaitingSensors, names, fmt::format("{:.1f}", wait)), now,
                        missing.front().id});
  }
  if (protective_) return;
  for (const Source& m : missing) {
    if (now - *held_since_ <= m.timeout + 1e-9) continue;
    const std::string_view instead =
        m.id == SensorId::Odometry ? WhatInstead(ReadOdometry()) : WhatInstead(ReadScan());
    LatchProtectiveStop(
        DiagId::RunSensorNeverValid,
        Fill(DiagId::RunSensorNeverValid, fmt::format("sensor `{}`", SensorName(m.id)),
             fmt::format("{:.1f}", m.timeout), instead));
    return;
  }
}

void Hal::Stop() {
  request_.speed = 0;
  last_drive_.speed = 0;
  backend_.SetDrive(last_drive_);
}

namespace {
// Below this speed (m/s) the field allows, it stops the robot: creeping up
// to the margin would never end. Twice it, the way counts as clear again.
constexpr double kFieldCreep = 0.02;
// An articulated joint's swing (rad) below this is within its tracking:
// not tested.
constexpr double kSwingCheckFrom = 0.01;

// Points of the odometry frame in the frame of the robot at `r`.
struct RobotFrame {
  explicit RobotFrame(const Pose& p) : r(p), ch(std::cos(p.h)), sh(std::sin(p.h)) {}
  FieldPoint operator()(double x, double y) const { return Rotate({x - r.x, y - r.y}); }
  FieldPoint Rotate(FieldPoint v) const { return {ch * v.x + sh * v.y, -sh * v.x + ch * v.y}; }
  Pose r;
  double ch, sh;
};
}  // namespace

DriveCommand Hal::FieldShaped(double dt) const {
  const double want = std::abs(request_.speed);
  const double lim = field_stopped_ ? 0.0 : field_limit_;
  const bool same_way = std::signbit(request_.speed) == std::signbit(last_drive_.speed);
  const double last = same_way ? std::abs(last_drive_.speed) : 0.0;
  double out = want;
  if (lim < want) {
    // The field limits: brake down to it, or rise to it after a stop.
    out = lim <= last ? std::max(lim, last - field_.brake * dt)
                      : std::min(lim, last + field_.accel * dt);
    out = std::min(out, want);
  } else if (shaping_ && last < want) {
    // The field let go: the speed rises within max_accel to the request.
    out = std::min(want, last + field_.accel * dt);
  }
  // Held at a standstill by the field, the steering holds too: turning an
  // articulated body (or a diff-drive in place) sweeps it at no speed. A
  // joint whose swing would meet something holds where it is at once.
  if (joint_hold_) return {std::copysign(out, request_.speed), *joint_hold_};
  if (out == 0 && lim < want) return {std::copysign(0.0, request_.speed), last_drive_.curvature};
  return {std::copysign(out, request_.speed), request_.curvature};
}

void Hal::GuardField() {
  if (!field_.on) return;
  const double now = Now();
  const double dt = field_guarded_at_ < 0 ? 0 : now - field_guarded_at_;
  field_guarded_at_ = now;
  const auto scan = backend_.LatestScan();
  const auto odo = backend_.LatestOdometry();
  const int dir = request_.speed > 0 ? 1 : request_.speed < 0 ? -1 : 0;
  // A scan the field can read: finite, and in the frame the odometry is in.
  const bool usable = scan && odo && AllFinite(scan->value) && AllFinite(odo->value) &&
                      (!last_locate_ || scan->stamp >= *last_locate_);
  if (usable) {
    // Every new scan, moving or not: a robot about to start needs to know
    // what moved while it stood.
    const LaserScan& s = scan->value;
    moving_.Add(s.origin, s.ranges, s.max_range, LaserScan::kFirstAngle, LaserScan::kStep,
                s.acquired.value_or(scan->stamp), field_.noise);
    const double taken = s.acquired.value_or(scan->stamp);
    moved_now_.clear();
    for (const MovingEcho& e : moving_.Echoes())
      if (e.stamp >= taken - 1e-9) moved_now_.push_back(e.at);
    seen_echoes_.Add(s.origin, s.ranges, s.max_range, LaserScan::kFirstAngle, LaserScan::kStep,
                     taken, odo->value.pose, moved_now_);
    seen_echoes_.ForgetUnder(odo->value.pose, field_.front - EchoMemory::kUnderInset,
                             field_.rear - EchoMemory::kUnderInset,
                             field_.half_width - EchoMemory::kUnderInset);
  }
  // An articulated front body also swings about its axle as the joint
  // moves, with no travel: the heading changes by l · Δc for a change Δc of
  // the curvature (the joint angle φ = 2·atan(c·l), dh = Δφ / (1 + cos φ)).
  // Reversing with the steering going from one lock to the other,
  // Workpartner's body swung 14.5° in 0.3 m into a corridor's wall at
  // 0.21 m/s; the path follower also steers at a standstill at every cusp.
  // Where the swing to the requested curvature would bring the footprint
  // within the margin of what the scanner sees or saw beside and behind the
  // body, the robot stops (or stays) and the joint holds where it is.
  double swing = 0;
  bool check_swing = false;
  if (usable && model_.vehicle == VehicleKind::Articulated && std::isfinite(request_.curvature)) {
    const double target =
        std::clamp(request_.curvature, -model_.max_curvature, model_.max_curvature);
    swing = ArticulationHalf(model_) * (target - odo->value.curvature);
    check_swing = std::abs(swing) > kSwingCheckFrom;
  }
  // What the field checks against, in the robot's frame: the scan's
  // echoes; reversing, what the scanner saw where it no longer looks
  // (EchoMemory); standing with the joint asked to move, those of them
  // behind the axle (ahead the scan looks). Not forwards: a robot following
  // a person drives where they walked, and the echoes remembered of them
  // beside its body would hold it.
  bool swing_meets = false;
  if (usable && (dir != 0 || check_swing)) {
    const LaserScan& s = scan->value;
    const RobotFrame to_robot(odo->value.pose);
    field_points_.clear();
    for (int i = 0; i < LaserScan::kBeams; ++i) {
      if (!(s.ranges[i] < s.max_range)) continue;
      const double a = s.origin.h + LaserScan::BeamAngle(i);
      field_points_.push_back(
          to_robot(s.origin.x + s.ranges[i] * std::cos(a), s.origin.y + s.ranges[i] * std::sin(a)));
    }
    if (dir <= 0) {
      remembered_.clear();
      seen_echoes_.Behind(s.origin, &remembered_);
      for (const FieldPoint& p : remembered_) {
        const FieldPoint q = to_robot(p.x, p.y);
        if (dir < 0 || q.x < 0) field_points_.push_back(q);
      }
    }
    swing_meets = check_swing && SwingMeets(field_, field_points_, swing);
  }
  joint_hold_.reset();
  if (swing_meets) joint_hold_ = odo->value.curvature;
  if (usable && dir != 0) {
    const double reach = StopDistance(field_, request_.speed) + 0.02;
    double free = FreeTravel(field_, field_points_, request_.curvature, dir, reach);
    {
      // A turn's far side swings out as the steering goes on turning while
      // the robot stops (reversing, the front; forwards, the side toward a
      // door's jamb: Figure 20 in boxroom_seed, MoRo turning into the lab's
      // 1.0 m door at 0.30 m/s with the steering going from 0.52 to 0.84
      // 1/m, its front corner onto the jamb): the way is also swept at the
      // curvature the steering can reach by then (curinc over the stopping
      // time).
      const double stop_time = field_.reaction + std::abs(request_.speed) / field_.brake;
      const double d = std::abs(model_.curinc) * stop_time;
      for (const double c : {request_.curvature - d, request_.curvature + d}) {
        const double k = std::clamp(c, -model_.max_curvature, model_.max_curvature);
        free = std::min(free, FreeTravel(field_, field_points_, k, dir, reach));
      }
    }
    const double way_free = free;
    // Named as the cause only where the way alone would not stop it.
    const bool swing_stops =
        swing_meets && (free >= reach || AllowedSpeed(field_, free) >= kFieldCreep);
    if (swing_meets) free = 0;
    double lim = free >= reach ? model_.max_speed : AllowedSpeed(field_, free);
    moving_points_.clear();
    const RobotFrame to_robot(odo->value.pose);
    for (const MovingEcho& e : moving_.Echoes()) {
      moving_points_.push_back(
          {to_robot(e.at.x, e.at.y), e.stamp, to_robot.Rotate(e.velocity), e.tracked});
    }
    // Something moving near the way, or on a course to meet the body if
    // it drives on: stop (and let it pass).
    double near = 0;
    double moving_lim =
        MovingAllowedSpeed(field_, moving_points_, request_.curvature, dir, reach, now, &near);
    const double meeting =
        field_.moving > 0
            ? PredictedMeeting(field_, moving_points_, request_.speed, request_.curvature, now,
                               MeetingHorizon(field_, request_.speed))
            : std::numeric_limits<double>::infinity();
    if (std::isfinite(meeting)) moving_lim = 0;
    const bool by_moving = moving_lim < lim;
    lim = std::min(lim, moving_lim);
    if (lim < kFieldCreep) lim = 0;
    field_limit_ = lim;
    if (lim == 0 && !field_stopped_) {
      field_stopped_ = true;
      field_stopped_at_ = now;
      field_clear_since_.reset();
      const std::string speed = fmt::format("{:.2f}", std::abs(last_drive_.speed));
      reports_.push_back(
          swing_stops ? HalReport{DiagId::RunFieldSwing,
                                  Fill(DiagId::RunFieldSwing, std::abs(Rad2Deg(swing)), speed), now,
                                  SensorId::Scanner}
          : by_moving
              ? HalReport{DiagId::RunFieldMoving,
                          Fill(DiagId::RunFieldMoving, fmt::format("{:.2f}", near),
                               std::isfinite(meeting)
                                   ? fmt::format("on a course to meet it in {:.1f} s", meeting)
                                   : fmt::format("it may come at {:.1f} m/s", field_.moving),
                               speed),
                          now, SensorId::Scanner}
              : HalReport{DiagId::RunFieldStop,
                          Fill(DiagId::RunFieldStop, fmt::format("{:.2f}", std::max(0.0, way_free)),
                               dir > 0 ? "front" : "rear", speed),
                          now, SensorId::Scanner});
    } else if (field_stopped_ && lim >= 2 * kFieldCreep) {
      if (!field_clear_since_) field_clear_since_ = now;
      if (now - *field_clear_since_ >= field_.hold - 1e-9) {
        field_stopped_ = false;
        reports_.push_back({DiagId::RunFieldClear,
                            Fill(DiagId::RunFieldClear, fmt::format("{:.1f}", field_.hold)), now,
                            SensorId::Scanner});
      }
    } else if (field_stopped_) {
      field_clear_since_.reset();
    }
  } else if (dir == 0 && swing_meets) {
    // Steering at a standstill (a cusp's pre-steer) into something: the
    // joint holds, as a stop the latch times out.
    if (!field_stopped_) {
      field_stopped_ = true;
      field_stopped_at_ = now;
      reports_.push_back({DiagId::RunFieldSwing,
                          Fill(DiagId::RunFieldSwing, std::abs(Rad2Deg(swing)), "0.00"), now,
                          SensorId::Scanner});
    }
    field_clear_since_.reset();
    field_limit_ = 0;
  } else if (dir == 0) {
    // Nothing asked to move: no stop to hold (a halted movement's ramp ended).
    field_stopped_ = false;
    field_limit_ = model_.max_speed;
  }
  if (field_stopped_ && !protective_ && now - field_stopped_at_ > field_.timeout) {
    LatchProtectiveStop(DiagId::RunFieldHeld,
                        Fill(DiagId::RunFieldHeld, fmt::format("{:.0f}", field_.timeout)));
  }
  const DriveCommand out = FieldShaped(dt);
  shaping_ = std::abs(out.speed) + 1e-12 < std::abs(request_.speed);
  if (out.speed != last_drive_.speed || out.curvature != last_drive_.curvature) {
    last_drive_ = out;
    backend_.SetDrive(last_drive_);
  }
}

Verdict Hal::Locate(const Pose& pose) {
  if (!Finite(pose)) {
    return Refuse(DiagId::RunInputRefused,
                  Fill(DiagId::RunInputRefused, "locate() with a non-finite pose"));
  }
  if (std::abs(pose.x) > kMaxPoseCoordinate || std::abs(pose.y) > kMaxPoseCoordinate) {
    return Refuse(DiagId::RunInputRefused,
                  Fill(DiagId::RunInputRefused,
                       fmt::format("locate() with a position beyond ±{:g} m", kMaxPoseCoordinate)));
  }
  backend_.SetPose(pose);
  located_at_ = Now();
  last_locate_ = Now();
  slip_window_.clear();
  moving_.Clear();  // its scans are in the frame before
  seen_echoes_.Clear();
  return Verdict::Accept();
}

Verdict Hal::CheckActuator(const Request& r) const {
  const DeviceSpec* dev = model_.FindDevice(r.name);
  if (dev == nullptr || !dev->IsActuator()) {
    return Verdict::Refuse(
        DiagId::RunInputRefused,
        Fill(DiagId::RunInputRefused, fmt::format("the robot has no actuator `{}`", r.name)));
  }
  if (!std::isfinite(r.value) || r.value < dev->min || r.value > dev->max) {
    return Verdict::Refuse(DiagId::RunValueOutOfRange,
                           Fill(DiagId::RunValueOutOfRange, fmt::format("`{}` value", r.name),
                                r.value, dev->min, dev->max));
  }
  return Verdict::Accept();
}

Verdict Hal::CheckBodyPose(const Request& r) const {
  struct Axis {
    const std::optional<double>& v;
    std::string_view what;
    double lo, hi;
  };
  const Axis axes[] = {
      {r.roll_deg, "roll (deg)", model_.body_roll_min, model_.body_roll_max},
      {r.pitch_deg, "pitch (deg)", model_.body_pitch_min, model_.body_pitch_max},
      {r.clearance_m, "clearance (m)", model_.clearance_min, model_.clearance_max}};
  for (const Axis& a : axes) {
    if (a.v && (!std::isfinite(*a.v) || *a.v < a.lo || *a.v > a.hi)) {
      return Verdict::Refuse(DiagId::RunValueOutOfRange,
                             Fill(DiagId::RunValueOutOfRange, a.what, *a.v, a.lo, a.hi));
    }
  }
  return Verdict::Accept();
}

Verdict Hal::CheckMode(const Request& r) const {
  auto refuse = [&](std::string why) {
    return Verdict::Refuse(DiagId::RunInputRefused, Fill(DiagId::RunInputRefused, why));
  };
  switch (r.kind) {
    case RequestKind::LocMode:
      if (!LocModeFromName(r.name)) return refuse(fmt::format("unknown locmode `{}`", r.name));
      break;
    case RequestKind::Manipulate:
      for (std::string_view t : kManipulateTasks) {
        if (t == r.name) return Verdict::Accept();
      }
      return refuse(fmt::format("unknown manipulation task `{}`", r.name));
    case RequestKind::MoveMode:
      if (r.name.empty() || !model_.FindIdentifier(r.name)) {
        return refuse(fmt::format("the robot model has no movement mode `{}`", r.name));
      }
      break;
    default:
      break;
  }
  return Verdict::Accept();
}

Verdict Hal::Submit(const Request& request, RequestId* id) {
  // A latched protective stop holds the whole robot, its actuators too.
  SuperviseEStop();
  if (protective_) return Verdict::Refuse(DiagId::RunProtectiveStop, protective_->message);
  Verdict v;
  switch (request.kind) {
    case RequestKind::Actuator:
      v = CheckActuator(request);
      break;
    case RequestKind::BodyPose:
      v = CheckBodyPose(request);
      break;
    default:
      v = CheckMode(request);
      break;
  }
  if (!v) {
    reports_.push_back({v.id, v.reason, Now(), SensorId::Device});
    return v;
  }
  const RequestId rid = next_request_++;
  if (id != nullptr) *id = rid;
  submitted_[rid] = Now();
  backend_.Submit(rid, request);
  return v;
}

}  // namespace ilmr::hal
