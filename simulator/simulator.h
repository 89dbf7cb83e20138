// The simulator: one implementation of hal::RobotBackend. It owns a world, a
// vehicle and the sensors, and advances them on virtual time in fixed physics
// steps (10 ms): kinematics (vehicle.h), odometry with seeded noise and dead
// reckoning by the seed's equation (1) at 10 Hz, navigation fixes at 2 Hz that
// correct it (unless locmode(odo)), a ray-cast laser scanner, a camera for
// coloured targets, battery drain and charging, acknowledged requests, and
// footprint collisions reported as events. Deterministic for a seed: every
// noise source draws from its own stream (rng.h) and nothing reads a clock.
//
// Typical loop (ilmr-run):
//   sim::Simulator sim(world, model, {.seed = 7});
//   hal::Hal hal(sim, model);
//   while (!done && sim.Now() < max_time) { vm.Tick(); sim.Advance(0.01); }
#pragma once

#include <cstdint>
#include <deque>
#include <iosfwd>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "hal/hal.h"
#include "simulator/rng.h"
#include "simulator/scanner.h"
#include "simulator/vehicle.h"
#include "simulator/world.h"

namespace ilmr::sim {

// locmode(gps): a satellite fix's position noise (m; a differential GPS of
// the seed's era outdoors), with no heading of its own.
inline constexpr double kGpsSigma = 0.05;
// locmode(scanner): the scan matches the map when this many of its beams
// meet something within this range (m).
inline constexpr int kMapMatchEchoes = 60;
inline constexpr double kMapMatchRange = 15.0;

struct SimConfig {
  uint64_t seed = 1;
  double dt = 0.01;         // s, physics step
  double odometry_hz = 10;  // dead reckoning (seed 4.2.1)
  double fix_hz = 2;        // navigation fixes (seed 4.2.1)
  double scan_hz = 5;       // laser scans
  double camera_hz = 5;     // target sightings
  double battery_hz = 1;    // battery readings
  // Noise. Odometry: each wheel's increment gets N(0, odo_sigma·√|d|) and a
  // per-run scale error N(0, odo_scale_sigma).
  double odo_sigma = 0.002;         // m/√m
  double odo_scale_sigma = 0.0005;  // relative
  double fix_sigma_xy = 0.01;       // m (seed 5.1.2: 1 cm)
  double fix_sigma_h = 0.0035;      // rad (0.2°)
  double camera_range = 10;         // m
  double camera_fov = 1.0472;       // rad (60°) in total
  // Battery: full voltage (NaN: low_battery + 10 %), drain per metre driven
  // and per second, charging rate at the charger.
  double battery_full = std::numeric_limits<double>::quiet_NaN();
  double battery_per_m = 0.01;    // V/m
  double battery_per_s = 0.0005;  // V/s
  double battery_charge = 0.05;   // V/s
  double charger_radius = 0.3;    // m, robot front to the charger's face centre when docked
  // The navigation subsystem publishes its first fix this long after start
  // (init(navi) waits for it); dead reckoning runs from the start.
  double fix_startup = 1.0;  // s
  // manipulate(take): a box whose nearest point is within this of the
  // robot's front and within ±manipulate_cone of its heading can be taken.
  double manipulate_reach = 0.8;   // m
  double manipulate_cone = 0.785;  // rad (45°)
  // A colliding robot stops where it touched (speed 0) instead of passing
  // through.
  bool stop_on_collision = true;
};

// A contact is the robot's footprint touching a solid thing of the world (a
// wall, a box, the charger's body, a target or a person): a Collision when
// the robot moved in that step, a Contact when it stood (a person walking
// into the parked robot). Both are listed; only collisions count as such.
// clang-format off
#define ILMR_SIM_EVENT_KINDS(X) \
  X(Collision, "collision") X(LowBattery, "low_battery") X(Charging, "charging") \
  X(Contact, "contact")
// clang-format on
struct SimEvent {
  enum class Kind : uint8_t { ILMR_SIM_EVENT_KINDS(ILMR_ENUMERATOR) };
  static constexpr std::string_view kKindNames[] = {ILMR_SIM_EVENT_KINDS(ILMR_ENUM_NAME)};
  Kind kind = Kind::Collision;
  double t = 0;
  hal::Pose pose;    // true pose of the robot
  std::string what;  // e.g. "wall (0.00, 2.00)-(10.00, 2.00)", "person p1"
  double speed = 0;  // m/s of the robot when a contact began (0: it stood)
  // A Collision or a Contact.
  bool IsContact() const { return kind == Kind::Collision || kind == Kind::Contact; }
};
std::string_view SimEventKindName(SimEvent::Kind k);

// A fault injected from `from` to `until` (virtual seconds) to test the
// HAL's checks and the runtime's response (ilmr-run --fault, faults.h has
// the table of kinds). Sensor faults: the sensor stops publishing (Freeze,
// so its reading grows stale), publishes NaN (NonFinite), or publishes
// readings `value` s old (Stale), repeats its last reading with fresh
// timestamps (Repeat, a stuck driver), publishes a value it cannot measure
// (OutOfRange: a beam at −1 m, a battery at three times low_battery);
// the odometry's pose jumps `value` m along
// x once (Jump). Robot faults (`sensor` unused): the drive stops following
// its speed command (DriveStuck: the wheels stand still), the steering
// stays where it was (SteeringStuck), requests are never acknowledged
// (RequestLost), the battery falls `value` V/s (BatteryDrop), its reading
// swings ±`value` V about the true voltage, alternately (BatteryNoise), the wheels
// slip so odometry counts `value` times the ground's motion (WheelSlip), the
// emergency stop is pressed (EStop: its circuit cuts the drive, braking at
// max_decel, until a zero command after `until=U`; EStopPressed() tells the Hal).
enum class FaultKind : uint8_t {
  Freeze,
  NonFinite,
  Stale,
  Repeat,
  OutOfRange,
  Jump,
  DriveStuck,
  SteeringStuck,
  RequestLost,
  BatteryDrop,
  BatteryNoise,
  WheelSlip,
  EStop,
};
struct Fault {
  hal::SensorId sensor;
  FaultKind kind;
  double from;
  double until;
  double value = 0;
  // Jump: done; SteeringStuck: the curvature it stuck at is `value`; EStop: cut.
  bool applied = false;
};

// What the robot's footprint at the world's start pose touches or stands
// inside ("wall (0.00, 2.00)-(10.00, 2.00)", "box at (3.00, 1.00)", "the
// charger"), or nullopt when the start is clear.
std::optional<std::string> StartObstruction(const World& world, const RobotModel& model);
// LoadWorld (world.h), and a start pose in collision refused with
// WorldStartInCollision at the `start` line (BAD-INPUTS W-05): nullopt.
std::optional<World> LoadWorldFor(std::string_view name_or_file, const RobotModel& model,
                                  SourceManager& sm, DiagnosticEngine& diags);
// The same for the tools (ilmr-run, the live interpreter): the diagnostics
// printed to `err` as `file:line:col: …` lines; whether `out` was loaded.
bool LoadWorldFor(std::string_view name_or_file, const RobotModel& model, World& out,
                  std::ostream& err);

class Simulator : public hal::RobotBackend {
 public:
  // `faults` act from the start: on the readings published at start-up too
  // (so `scanner-frozen@0` is no scan ever; InjectFault's come after them).
  Simulator(World world, const RobotModel& model, SimConfig config = {},
            std::vector<Fault> faults = {});

  // One physics step of config().dt.
  void Step();
  // Steps until `seconds` more have passed (rounded to whole steps).
  void Advance(double seconds);

  const World& GetWorld() const { return world_; }
  const RobotModel& Model() const { return model_; }
  const VehicleParams& Params() const { return params_; }
  const SimConfig& Config() const { return config_; }
  uint64_t Steps() const { return step_; }

  // Ground truth (not visible to the runtime).
  const VehicleState& Truth() const { return truth_; }
  hal::Pose TruePose() const { return truth_.pose; }
  double TrueDistance() const { return truth_.distance; }
  const hal::Pose& DeadReckoning() const { return dr_pose_; }
  const std::vector<SimEvent>& Events() const { return events_; }
  // Contacts that began while the robot moved, and all contacts (those while
  // it stood too).
  size_t CollisionCount() const;
  size_t ContactCount() const;
  bool InContact() const { return in_contact_; }
  // What manipulate(take|getball) holds: boxes on the load platform (at
  // most kMaxCarriedBoxes, the last taken on top) and a ball.
  static constexpr size_t kMaxCarriedBoxes = 4;
  const std::vector<Rect>& CarriedBoxes() const { return carried_boxes_; }
  const std::optional<Target>& CarriedBall() const { return carried_ball_; }
  // The current movemode (empty: the robot's normal mode) and body clearance.
  const std::string& MoveMode() const { return movemode_; }
  // The robot's front centre (the scanner sits 5 cm behind it), world frame.
  Vec2 FrontPoint() const;
  // The model's `brake` actuator was last set to anything but off.
  bool BrakeOn() const;
  // locmode(scanner): the last scan sees enough of the world to match it.
  bool ScanMatches() const;
  double BatteryVoltage() const { return voltage_; }
  hal::LocMode CurrentLocMode() const { return locmode_; }
  const hal::DriveCommand& Drive() const { return drive_; }

  // The runtime's coordinates (dead-reckoning frame, moved by locate) and the
  // world's: reference paths are in the former, plots in the latter.
  hal::Pose NavToWorld(const hal::Pose& p) const;
  hal::Pose WorldToNav(const hal::Pose& p) const;

  void InjectFault(const Fault& f) { faults_.push_back(f); }

  // hal::RobotBackend
  double Now() const override { return static_cast<double>(step_) * config_.dt; }
  std::optional<hal::Reading<hal::Odometry>> LatestOdometry() const override { return odo_; }
  std::optional<hal::Reading<hal::LaserScan>> LatestScan() const override { return scan_; }
  std::optional<hal::Reading<hal::NavFix>> LatestFix() const override { return fix_; }
  std::optional<hal::Reading<hal::BatteryState>> LatestBattery() const override { return battery_; }
  std::optional<hal::Reading<std::vector<hal::TargetSighting>>> LatestTargets() const override {
    return targets_;
  }
  std::optional<hal::Reading<double>> LatestDevice(std::string_view name) const override;
  void SetDrive(const hal::DriveCommand& cmd) override { drive_ = cmd; }
  bool EStopPressed() const override { return Faulted(hal::SensorId::Device, FaultKind::EStop); }
  void SetPose(const hal::Pose& pose) override;
  void Submit(hal::RequestId id, const hal::Request& request) override;
  std::optional<hal::Ack> TakeAck(hal::RequestId id) override;

  // The scanner's pose on the vehicle (relative to the reference point).
  hal::Pose ScannerMount() const { return ScannerPose({}); }
  // A scan from the true pose now, without publishing it (tests, plots).
  hal::LaserScan CastScan(Rng* noise) const;

 private:
  struct Pending {
    hal::RequestId id;
    hal::Request request;
    double due;
  };

  bool Due(double hz) const;
  bool Faulted(hal::SensorId s, FaultKind k) const;
  // The active robot fault of kind `k` (any sensor), or nullptr.
  Fault* ActiveFault(FaultKind k);
  void StepOdometry(const VehicleState& before);
  void PublishOdometry();
  void PublishFix();
  void PublishScan();
  void PublishTargets();
  void StepBattery(double ds);
  void CheckCollision(const VehicleState& before);
  // What the footprint touches: an index into obstacles_, then into
  // world_.targets after them; nullopt when nothing.
  std::optional<size_t> Touching(const Rect& footprint) const;
  // What Touching's index names: "wall (…)-(…)", "box at (…)", "the charger",
  // "person NAME" or "target NAME".
  std::string Describe(size_t touched) const;
  void ServeRequests();
  // The request's effect; an error is the robot's reason for refusing it.
  std::string Apply(const hal::Request& r);
  std::string ApplyManipulate(const std::string& what);
  std::string ApplyMoveMode(const std::string& mode);
  void ApplyClearance(double clearance);
  void RebuildObstacles();
  hal::Pose ScannerPose(const hal::Pose& ref) const;
  template <typename T>
  void Publish(std::optional<hal::Reading<T>>& slot, T value, hal::SensorId s);

  World world_;
  RobotModel model_;
  VehicleParams params_;
  SimConfig config_;
  VehicleParams base_params_;  // the robot model's, before movemode and bodypose
  std::vector<Segment> obstacles_;
  SegmentIndex obstacle_index_;  // obstacles_ for the scanner's rays
  std::vector<Segment> reflectors_;
  std::vector<Rect> carried_boxes_;
  std::optional<Target> carried_ball_;
  uint64_t step_ = 0;
  VehicleState truth_;
  hal::DriveCommand drive_;
  Rng odo_rng_, scan_rng_, fix_rng_, camera_rng_;
  double scale_left_ = 1, scale_right_ = 1;
  double pending_left_ = 0, pending_right_ = 0;
  hal::Pose dr_pose_;
  double odometer_ = 0;
  double measured_speed_ = 0;
  // nav = nav_origin_ ∘ world: the frame locate() defines.
  hal::Pose nav_origin_;
  hal::LocMode locmode_ = hal::LocMode::Automatic;
  double voltage_ = 0;
  uint64_t battery_swing_ = 0;  // the BatteryNoise fault's alternation
  bool low_reported_ = false;
  bool charging_ = false;
  bool in_contact_ = false;
  std::optional<hal::Reading<hal::Odometry>> odo_;
  std::optional<hal::Reading<hal::LaserScan>> scan_;
  std::optional<hal::Reading<hal::NavFix>> fix_;
  std::optional<hal::Reading<hal::BatteryState>> battery_;
  std::optional<hal::Reading<std::vector<hal::TargetSighting>>> targets_;
  std::map<std::string, hal::Reading<double>, std::less<>> devices_;
  std::deque<Pending> pending_;
  std::map<hal::RequestId, hal::Ack> acks_;
  std::vector<Fault> faults_;
  std::vector<SimEvent> events_;
  std::string movemode_;
  uint64_t seq_ = 0;
};

}  // namespace ilmr::sim
