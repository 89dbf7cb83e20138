// The hardware abstraction layer: the robot-independent interface the runtime
// talks to, after the seed's intermediate process and shared memory (4.2.1–
// 4.2.2.1, Figures 22–24). A robot (the simulator, a real vehicle) implements
// `RobotBackend`; the runtime holds a `Hal`, the one checking layer in front of
// it. Everything is asynchronous as in the seed: a backend publishes its latest
// readings with a timestamp and sequence number, and the runtime looks at them
// each tick; a reading that is not there yet is simply looked at again next
// tick. `Hal` reports stale or non-finite readings (RunSensorStale,
// RunSensorNonFinite) instead of handing them out, refuses requests that
// could harm the robot (speed, curvature, actuator and body-pose ranges of the
// robot model) with a reason, holds every motion until the safety sources
// have given a valid reading (H-02), and latches the protective stop of its
// watchdogs (drive, steering, odometry jump, stuck or never-valid sensors,
// battery, e-stop). Time is virtual: only `Now()` tells it.
//
// Units: metres, seconds, radians (heading 0 = +x, counter-clockwise
// positive), metres per second, 1/m for curvature (positive turns left).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grammar/diagnostics.h"
#include "grammar/enum_names.h"
#include "grammar/geometry.h"
#include "hal/protective_field.h"
#include "model/robot_model.h"

namespace ilmr::hal {

// A planar pose: the one Pose of grammar/geometry.h.
using Pose = ilmr::Pose;

// One published value: when it was measured (virtual time, s) and a sequence
// number that grows by one with each new value of that sensor (so a reader can
// tell a new reading from the one it already used).
template <typename T>
struct Reading {
  T value{};
  double stamp = 0;
  uint64_t seq = 0;
};

// The dead-reckoned state (seed SensorData x_pos, y_pos, h_pos, speed,
// distance): equation (1) at 10 Hz, corrected by navigation fixes.
struct Odometry {
  Pose pose;
  double speed = 0;      // m/s, negative when reversing
  double curvature = 0;  // 1/m, the vehicle's actual (measured) curvature
  double distance = 0;   // m, odometer: total |ds| since start
};

// A 2D laser scan (Sick LMS 291 as in the seed): kBeams beams from −90° (right)
// to +90° (left) of the heading, kBeams−1 steps of 0.5°. A range equal to
// `max_range` means no echo. `origin` is the scanner's pose in the
// dead-reckoning frame when the scan was taken. `intensity` is each echo's
// reflectivity, 0…1 (ROS sensor_msgs/LaserScan intensities): a
// retro-reflector (the LMS 291's reflector marking, e.g. on a charging
// station) reads at least kReflector, other surfaces less, no echo 0.
struct LaserScan {
  static constexpr int kBeams = 361;
  static constexpr double kFirstAngle = -kPi / 2;
  static constexpr double kStep = kPi / (kBeams - 1);
  static constexpr float kReflector = 0.8f;
  std::array<double, kBeams> ranges{};
  std::array<float, kBeams> intensity{};
  double max_range = 30;
  Pose origin;
  // When the scanner took the scan, by its own clock (a ROS header.stamp;
  // the simulator's virtual time), nullopt when the driver gives none. Not
  // the reading's stamp (when it arrived): a stuck driver that republishes
  // one scan sends it with fresh arrival stamps, but its own stays put.
  std::optional<double> acquired;
  static double BeamAngle(int i) { return kFirstAngle + i * kStep; }
};

// A navigation fix (the navigation subsystem's pose, 2 Hz in the seed).
struct NavFix {
  Pose pose;
  double sigma_xy = 0.01;   // m, its stated accuracy
  double sigma_h = 0.0035;  // rad
};

struct BatteryState {
  double voltage = 0;
  bool charging = false;
};

// A coloured target seen by the camera (seed SensorData targ_x, targ_y,
// targ_a, targ_w): its position in the dead-reckoning frame, bearing relative
// to the heading and apparent width.
struct TargetSighting {
  std::string color;
  double x = 0;
  double y = 0;
  double bearing = 0;  // rad
  double distance = 0;
  double width = 0;  // m
};

// The drive command: the only motion output. The backend applies it through
// its own limits (acceleration, curvature rate, steering lag) and keeps it
// until the next one.
struct DriveCommand {
  double speed = 0;      // m/s
  double curvature = 0;  // 1/m
};

// A request that needs an acknowledgement from the robot.
// clang-format off
#define ILMR_REQUEST_KINDS(X) \
  X(Actuator, "actuator") X(Manipulate, "manipulate") X(MoveMode, "movemode") \
  X(LocMode, "locmode") X(BodyPose, "bodypose")
// clang-format on
enum class RequestKind : uint8_t { ILMR_REQUEST_KINDS(ILMR_ENUMERATOR) };
inline constexpr std::string_view kRequestKindNames[] = {ILMR_REQUEST_KINDS(ILMR_ENUM_NAME)};
std::string_view RequestKindName(RequestKind k);

// The locmode keywords (the catalog's choices for locmode).
// clang-format off
#define ILMR_LOC_MODES(X) X(Automatic, "automatic") X(Scanner, "scanner") X(Gps, "gps") X(Odo, "odo")
// clang-format on
enum class LocMode : uint8_t { ILMR_LOC_MODES(ILMR_ENUMERATOR) };
inline constexpr std::string_view kLocModeNames[] = {ILMR_LOC_MODES(ILMR_ENUM_NAME)};
std::string_view LocModeName(LocMode m);
std::optional<LocMode> LocModeFromName(std::string_view name);

struct Request {
  RequestKind kind = RequestKind::Actuator;
  // Actuator: device name; Manipulate: take|leave|getball|giveball;
  // MoveMode: identifier (wheels, rolking, …); LocMode: automatic|scanner|gps|odo.
  std::string name;
  double value = 0;  // Actuator: reference value; MoveMode: the identifier's value
  // BodyPose: any of the three may be left out.
  std::optional<double> roll_deg, pitch_deg, clearance_m;
};

using RequestId = uint64_t;

struct Ack {
  RequestId id = 0;
  bool ok = false;
  std::string reason;  // why not, when !ok
  double stamp = 0;
  // Why not, as an id: the robot refused it, or it was never acknowledged
  // (RunRequestTimeout, a fault of the device, not the task's to handle).
  DiagId why = DiagId::RunRequestRefused;
};

// Why a robot will not move now (a real robot's own watchdog: stale or
// jumping sensors, another controller on its bus), with the diagnostic.
struct MotionBlock {
  DiagId id{};
  std::string reason;
};

// What a robot implements. All reads are cheap and never block; nullopt means
// "nothing published yet". Writes are latched or queued and never block.
class RobotBackend {
 public:
  virtual ~RobotBackend() = default;
  virtual double Now() const = 0;
  virtual std::optional<Reading<Odometry>> LatestOdometry() const = 0;
  virtual std::optional<Reading<LaserScan>> LatestScan() const = 0;
  virtual std::optional<Reading<NavFix>> LatestFix() const = 0;
  virtual std::optional<Reading<BatteryState>> LatestBattery() const = 0;
  virtual std::optional<Reading<std::vector<TargetSighting>>> LatestTargets() const = 0;
  // Any other device of the robot model by name (gyro, laser, an actuator's
  // current value); nullopt when it has none or none yet.
  virtual std::optional<Reading<double>> LatestDevice(std::string_view name) const = 0;
  virtual void SetDrive(const DriveCommand& cmd) = 0;
  // locate(x, y, h): the dead-reckoning pose (and the frame fixes are given
  // in) becomes `pose` now.
  virtual void SetPose(const Pose& pose) = 0;
  // Requests are already checked by Hal; the backend acknowledges them later.
  virtual void Submit(RequestId id, const Request& request) = 0;
  // The acknowledgement of `id` once it is there (then it is consumed).
  virtual std::optional<Ack> TakeAck(RequestId id) = 0;
  // The robot's own reason to refuse motion now, or nullopt (the simulator
  // has none; ros2 does). While it is set, Hal::Drive refuses every
  // command that does not slow the robot down, so a controlled stop still
  // ramps to zero.
  virtual std::optional<MotionBlock> MotionBlocked() const { return std::nullopt; }
  // Whether the robot's emergency stop is pressed now (BAD-INPUTS H-13). The
  // e-stop circuit stops the drive by itself; the Hal latches a protective
  // stop on it (RunEStop) that outlives the release.
  virtual bool EStopPressed() const { return false; }
  // Whether the robot has a scanner that is a safety source (the Hal holds
  // motion until it has given a valid reading, H-02); ros2's
  // `require_scan=false` robot has none.
  virtual bool HasScanner() const { return true; }
};

// Which reading a check is about (names as the diagnostics print them).
// clang-format off
#define ILMR_SENSOR_IDS(X) \
  X(Odometry, "odometry") X(Scanner, "scanner") X(NavFix, "navigation") \
  X(Battery, "battery") X(Camera, "camera") X(Device, "device")
// clang-format on
enum class SensorId : uint8_t { ILMR_SENSOR_IDS(ILMR_ENUMERATOR) };
inline constexpr std::string_view kSensorNames[] = {ILMR_SENSOR_IDS(ILMR_ENUM_NAME)};
std::string_view SensorName(SensorId s);

enum class ReadStatus : uint8_t {
  Ok,       // a usable reading (maybe the same one as last tick: see is_new)
  Pending,  // nothing published yet: look again next tick
  Stale,    // older than the allowed age: not handed out
  Invalid,  // NaN, infinite or out-of-range values (BAD-INPUTS H-03, H-06): not handed out
};

template <typename T>
struct SensorRead {
  ReadStatus status = ReadStatus::Pending;
  std::optional<Reading<T>> reading;  // set only when status == Ok
  bool is_new = false;                // a sequence number not handed out before
  double age = 0;                     // s, of the latest published reading
  // When Stale or Invalid: the HAL's message and its id (RunSensorStale,
  // RunSensorNonFinite, RunSensorOutOfRange), for the note of whatever fails.
  DiagId fault_id = DiagId::RunSensorStale;
  std::string fault;
  bool ok() const { return status == ReadStatus::Ok; }
  // Stale or invalid: the sensor is at fault (Pending is not a fault yet).
  bool faulty() const { return status == ReadStatus::Stale || status == ReadStatus::Invalid; }
  const T& value() const { return reading->value; }
};

// Allowed ages of readings before they count as stale (s). The defaults give
// several missed periods of the seed's rates (odometry 10 Hz, fix 2 Hz).
struct HalConfig {
  double max_odometry_age = 0.5;
  double max_scan_age = 1.5;
  double max_fix_age = 2.0;
  double max_battery_age = 5.0;
  double max_camera_age = 1.5;
  double max_device_age = 2.0;
  // A request the robot has not acknowledged this long fails
  // (RunRequestTimeout; the slowest simulated acknowledgement takes 3 s).
  double max_ack_wait = 10.0;
  // The drive watchdog (BAD-INPUTS H-11): the odometry's speed may differ
  // from the command by more than drive_tolerance (m/s, plus half the
  // command) for this long beyond the time max_accel needs to get there;
  // its curvature from the command by more than curvature_tolerance (1/m)
  // for this long beyond a full steering swing at curinc. Then, and on an
  // odometry jump (H-09), the Hal latches a protective stop.
  double drive_follow_time = 1.0;
  double drive_tolerance = 0.05;
  double curvature_tolerance = 0.25;
  // Below this fraction of the model's low_battery (and not charging) the
  // battery is critical: a protective stop (BAD-INPUTS H-07).
  double critical_battery = 0.9;
  // The slip watchdog (H-11, wheel slip): over a straight stretch (heading
  // within slip_max_turn rad) along which the navigation fixes moved at
  // least slip_window m, the odometer may differ from the fixes' distance
  // by slip_tolerance m + slip_fraction of it; beyond, a protective stop
  // (RunDriveNotFollowing, "the wheels slip"). Only while fixes come (no outside reference, no
  // check).
  double slip_window = 1.0;
  double slip_tolerance = 0.05;  // m; at least 3.5·√2 of the fixes' stated sigma_xy
  double slip_fraction = 0.03;
  double slip_max_turn = 0.1;
  // The steering watchdog (a steering that does not follow, named before
  // the path deviation or contact it causes): the Hal follows where the
  // steering should be by now — the command approached at curinc, through
  // the first-order steering_lag — and latches a protective stop
  // (RunSteeringNotFollowing) when the measured curvature stays further
  // than steering_tolerance (1/m) from it for steering_follow_time while
  // the robot drives (|speed| above steering_min_speed).
  double steering_tolerance = 0.15;
  double steering_follow_time = 0.5;
  double steering_min_speed = 0.05;
};

// A problem the Hal detected: a stale or non-finite reading, or a refused
// request. `message` is the diagnostic's text, `id` its registry id.
struct HalReport {
  DiagId id{};
  std::string message;
  double stamp = 0;
  SensorId sensor = SensorId::Device;
};

// The verdict on a write: accepted, or refused with the diagnostic saying why.
struct Verdict {
  bool ok = true;
  DiagId id{};
  std::string reason;
  // Accepted but held: the command did not reach the robot, which stands
  // until every safety source has given a valid reading (Hal::Drive, H-02).
  bool held = false;
  explicit operator bool() const { return ok; }
  static Verdict Accept() { return {}; }
  static Verdict Refuse(DiagId id, std::string reason) { return {false, id, std::move(reason)}; }
};

// The checking layer: the one place readings are validated and harmful
// requests refused. Not thread-safe; the runtime calls it from its tick.
// |x| and |y| of a pose that locate() may set, metres: any map frame on
// Earth fits (a UTM northing is below 1e7 m), and a double there still holds
// far below a millimetre. Beyond it the planner, the protective field and the
// seen-space map work on noise: at y = -1.9e289 a double's step is ~1e273 m,
// and a 91 m gotorelxy sampled a Bezier 1e277 m long (fuzz_image, 2026-12-25).
inline constexpr double kMaxPoseCoordinate = 1e8;

class Hal {
 public:
  Hal(RobotBackend& backend, const RobotModel& model, HalConfig config = {});

  double Now() const { return backend_.Now(); }
  const RobotModel& Model() const { return model_; }
  const HalConfig& Config() const { return config_; }

  SensorRead<Odometry> ReadOdometry();
  SensorRead<LaserScan> ReadScan();
  SensorRead<NavFix> ReadFix();
  SensorRead<BatteryState> ReadBattery();
  SensorRead<std::vector<TargetSighting>> ReadTargets();
  SensorRead<double> ReadDevice(std::string_view name);

  // Speed within ±max_speed and |curvature| within max_curvature, both
  // finite, and, while the backend blocks motion, zero or slower than the
  // last command in the same direction; a refused command leaves the previous one
  // in force.
  // Before every safety source (odometry, the scanner when the robot has
  // one) has given one valid reading since start-up (BAD-INPUTS H-02; Nav2
  // collision monitor's source timeout), a command that does not slow the
  // robot is accepted but held (Verdict::held): it does not reach the
  // robot, which stands, and the movement waits (RunAwaitingSensors, once);
  // a source still without one its max age (HalConfig) after the first
  // held command is a protective stop (RunSensorNeverValid).
  Verdict Drive(double speed, double curvature);
  // A controlled stop: speed 0, curvature kept (the backend decelerates).
  void Stop();
  // What went to the robot last: the request as the protective field let it.
  const DriveCommand& LastDrive() const { return last_drive_; }

  // The protective field (hal/protective_field.h), once per tick before the
  // robot advances: measures the way ahead of the last request against the
  // latest scan and brings the command within what the robot can stop from
  // (a slow-down, a stop, the resume after the hold). Drive() applies the
  // same limit at once. Its stops and resumes are Reports() of the scanner
  // (RunFieldStop, RunFieldClear); a stop that does not clear within
  // stall_timeout latches the protective stop (RunFieldHeld).
  void GuardField();
  const FieldConfig& Field() const { return field_; }
  // The speed the field allows now (m/s; the model's max_speed when the way
  // is free or the field is off) and whether it holds the robot stopped.
  double FieldLimit() const { return field_limit_; }
  bool FieldStopped() const { return field_stopped_; }
  // The start-up rule of Drive, once a tick from the host (RobotStack):
  // until every safety source has given a valid reading, reads them, and
  // while `motion_wanted` (a movement holds the lock, perhaps without
  // driving: obstacle avoidance holds the robot on a missing scan) notes
  // the wait and, past the timeout, latches the protective stop. True once
  // every source has given one (from then on it does nothing).
  bool SuperviseSources(bool motion_wanted);
  bool SourcesReady() const { return sources_ready_; }
  // Sets the pose estimate (locate(x, y, h)). Refused (RunInputRefused): a
  // non-finite pose, or |x| or |y| beyond kMaxPoseCoordinate.
  Verdict Locate(const Pose& pose);

  // Checks the request against the robot model; on success it goes to the
  // backend and `id` is where its acknowledgement will come.
  Verdict Submit(const Request& request, RequestId* id);
  // nullopt while the robot has not acknowledged yet; a refusal (ok false)
  // once it has waited longer than max_ack_wait (RunRequestTimeout).
  std::optional<Ack> PollAck(RequestId id);

  // The protective stop (ISO 3691-4 4.2; BAD-INPUTS H-07, H-09, H-11):
  // latched when the drive does not follow its command, the odometry jumps
  // or the battery is critical. The
  // stop begins at once: from then on Drive refuses every command that does
  // not slow the robot down (RunProtectiveStop), so the running movement
  // fails at its next control period and the runtime ramps the robot to a
  // standstill within max_accel (a halt is never a jump to zero). Only an
  // explicit ResetProtectiveStop lifts it — nothing restarts by itself. A
  // backend that blocks motion on its own (ros2's jump check) is left to
  // say why. The emergency stop (H-13) latches one too (cause RunEStop),
  // seen at the next odometry read or drive command, so within one tick;
  // the host then halts every task. Releasing the e-stop lifts nothing: a
  // reset is refused while it is still pressed, and after a reset nothing
  // resumes (the halted tasks stay halted).
  bool InProtectiveStop() const { return protective_.has_value(); }
  bool InEStop() const { return protective_ && protective_->id == DiagId::RunEStop; }
  const std::optional<HalReport>& ProtectiveStopCause() const { return protective_; }
  Verdict ResetProtectiveStop();

  // Everything detected so far, oldest first. A sensor is reported once when
  // it turns stale or non-finite, and again only after it recovered.
  const std::vector<HalReport>& Reports() const { return reports_; }
  // Whether the last read of `s` was stale or non-finite.
  bool Faulty(SensorId s) const { return seen_[static_cast<int>(s)].faulty; }

 private:
  // What the checks remember of one sensor between reads.
  struct Seen {
    uint64_t seq = 0;
    bool faulty = false;
    bool valid_once = false;  // a valid reading was handed out since start-up
  };
  template <typename T>
  SensorRead<T> Check(SensorId s, Seen& seen, const std::optional<Reading<T>>& r, double max_age,
                      std::string_view name);
  Verdict Refuse(DiagId id, std::string reason);
  Verdict CheckActuator(const Request& r) const;
  Verdict CheckBodyPose(const Request& r) const;
  Verdict CheckMode(const Request& r) const;
  // The drive watchdog and the odometry jump check, on each new odometry.
  void Supervise(const Reading<Odometry>& r);
  // The slip watchdog, on each new fix (with the odometry read with it);
  // fixes that stop coming are reported once ("navigation fixes lost").
  void SuperviseFixes(const Reading<Odometry>& r);
  // The stuck-at check (BAD-INPUTS H-05), on each new scan: whether the
  // scanner has repeated one scan kStuckScans times while the odometry says
  // the robot moved; reported once, until a different scan comes.
  bool ScanStuck(const LaserScan& scan);
  void LatchProtectiveStop(DiagId id, std::string message);
  // SuperviseSources' wait, from a held motion command or the host.
  void AwaitSources();
  // The steering watchdog, on each new odometry (`dt` since the last).
  void SuperviseSteering(const Odometry& o, double now, double dt);
  // Latches the protective stop when the e-stop is pressed.
  void SuperviseEStop();

  RobotBackend& backend_;
  RobotModel model_;
  HalConfig config_;
  DriveCommand last_drive_;
  std::vector<HalReport> reports_;
  std::array<Seen, 6> seen_{};
  // Devices are remembered by name.
  std::map<std::string, Seen, std::less<>> devices_seen_;
  RequestId next_request_ = 1;
  std::map<RequestId, double> submitted_;  // request → when it was submitted
  std::optional<HalReport> protective_;
  // The supervisor's memory: the last new odometry, whether a locate() moved
  // the pose since, and since when the drive has not followed.
  std::optional<Reading<Odometry>> last_odometry_;
  std::optional<double> located_at_;   // locate(): until a reading after it
  std::optional<double> last_locate_;  // when the fixes' frame last moved
  std::optional<double> speed_off_since_, curvature_off_since_;
  // The slip watchdog's straight stretch: fixes with the odometer at them.
  struct FixSample {
    Pose pose;
    double odometer = 0, stamp = 0;
    double sigma = 0;  // the fix's stated accuracy (m)
  };
  std::deque<FixSample> slip_window_;
  int slip_direction_ = 0;  // the sign of the speed along the stretch
  bool fixes_seen_ = false, fixes_lost_ = false;
  // The stuck-at check's memory: the last new scan's ranges, how many new
  // scans in a row repeated them, the odometry at the first of them.
  std::array<double, LaserScan::kBeams> repeated_ranges_{};
  int scan_repeats_ = 0;
  std::optional<Pose> repeat_pose_;
  double repeat_odometer_ = 0;
  bool scan_stuck_ = false;
  std::string stuck_message_;
  // The protective field: its configuration, the request the task made
  // (last_drive_ is what the field let through), the limit now, and its
  // stop: since when it holds, since when the way is clear again.
  FieldConfig field_;
  DriveCommand request_;
  double field_limit_ = 0;
  bool field_stopped_ = false;
  // The curvature an articulated joint is held at: its swing to the one
  // asked for would meet something (GuardField).
  std::optional<double> joint_hold_;
  double field_stopped_at_ = 0;
  std::optional<double> field_clear_since_;
  double field_guarded_at_ = -1;
  bool shaping_ = false;                   // the field holds the command below the request
  std::vector<FieldPoint> field_points_;   // scratch
  EchoMemory seen_echoes_;                 // what the scanner saw where it no longer looks
  std::vector<FieldPoint> remembered_;     // scratch: those behind the newest scan
  std::vector<FieldPoint> moved_now_;      // scratch: what the newest scan saw move
  MovingEchoes moving_;                    // what the scanner saw move
  std::vector<MovingEcho> moving_points_;  // scratch: them in the robot's frame
  // Applies the limit to the request: the command for the robot.
  DriveCommand FieldShaped(double dt) const;
  bool have_repeat_ = false;
  // The last scan's own stamp, and how many new scans in a row repeated
  // both its ranges and that stamp.
  std::optional<double> repeat_acquired_;
  int stamp_repeats_ = 0;
  bool stuck_by_stamp_ = false;  // judged by the stamp (standing too), not by motion
  // H-02: whether every safety source has given a valid reading; when the
  // first motion command was held waiting for them.
  bool sources_ready_ = false;
  std::optional<double> held_since_;
  // The steering watchdog: where the steering should be (the command at
  // curinc, then the lag), and since when the measurement is off it.
  double steer_goal_ = 0, steer_expected_ = 0;
  std::optional<double> steer_off_since_;
};

// A scanner that repeats the same scan this many times in a row while the
// robot moves at least kStuckMove m or kStuckTurn rad is stuck (a real
// scanner's noise makes consecutive scans differ); only scans with at least
// kStuckMinEchoes echoes are compared. Standing or not, one that repeats
// the same ranges this many times with its own stamp (LaserScan::acquired)
// not advancing while new readings come is stuck too (RunSensorStuckStanding).
inline constexpr int kStuckScans = 5;
inline constexpr int kStuckMinEchoes = 10;
inline constexpr double kStuckMove = 0.05;
inline constexpr double kStuckTurn = 0.035;

// Whether every number in a reading is finite (the NaN check of Hal).
bool AllFinite(const Odometry& v);
bool AllFinite(const LaserScan& v);
bool AllFinite(const NavFix& v);
bool AllFinite(const BatteryState& v);
bool AllFinite(const std::vector<TargetSighting>& v);
bool AllFinite(double v);
// What of a finite reading is outside what the sensor can measure, or empty
// when it is all in range: a negative or beyond-max_range beam (max_range
// itself is "no echo", free), an intensity outside 0…1, a negative odometer
// or fix accuracy, a negative or implausible battery voltage (above twice the
// model's low_battery), a negative target distance or width.
std::string OutOfRange(const Odometry& v, const RobotModel& model);
std::string OutOfRange(const LaserScan& v, const RobotModel& model);
std::string OutOfRange(const NavFix& v, const RobotModel& model);
std::string OutOfRange(const BatteryState& v, const RobotModel& model);
std::string OutOfRange(const std::vector<TargetSighting>& v, const RobotModel& model);
std::string OutOfRange(double v, const RobotModel& model);

}  // namespace ilmr::hal
