// The simulator's step: vehicle, collisions, odometry and dead reckoning,
// fixes, scans, camera, battery and requests, each at its own rate on the one
// virtual clock (step count × dt).
#include "simulator/simulator.h"

#include <algorithm>
#include <cmath>
#include <ostream>

#include "grammar/geometry.h"
#include "simulator/scanner.h"

namespace ilmr::sim {

namespace {
// How long the robot takes to acknowledge a request of each kind (s), in
// RequestKind order.
constexpr double kAckDelay[] = {0.2, 3.0, 1.0, 0.1, 1.0};

// How far (m) a robot must be from what it touched before contact ends.
constexpr double kContactRelease = 0.02;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
void Poison(hal::Odometry& v) {
  v.pose.x = kNaN;
}
void Poison(hal::LaserScan& v) {
  v.ranges[180] = kNaN;
}
void Poison(hal::NavFix& v) {
  v.pose.x = kNaN;
}
void Poison(hal::BatteryState& v) {
  v.voltage = kNaN;
}
void Poison(std::vector<hal::TargetSighting>& v) {
  v.push_back({"", kNaN, kNaN, kNaN, kNaN, kNaN});
}
// A value the sensor cannot measure (the OutOfRange fault; hal::OutOfRange).
void Overrange(hal::LaserScan& v, const RobotModel&) {
  v.ranges[180] = -1;
}
void Overrange(hal::BatteryState& v, const RobotModel& model) {
  v.voltage = 3 * model.low_battery;
}
template <typename T>
void Overrange(T&, const RobotModel&) {}
}  // namespace

std::string_view SimEventKindName(SimEvent::Kind k) {
  return NameIn(SimEvent::kKindNames, k);
}

std::optional<std::string> StartObstruction(const World& world, const RobotModel& model) {
  const Rect fp = Footprint(VehicleParams::FromModel(model), world.start);
  for (const Rect& b : world.boxes) {
    if (b.Contains(fp.center))
      return fmt::format("box at ({:.2f}, {:.2f})", b.center.x, b.center.y);
  }
  if (auto body = world.ChargerBody(); body && body->Contains(fp.center)) return "the charger";
  const double reach = std::hypot(fp.half_length, fp.half_width);
  const std::vector<Segment> obstacles = world.Obstacles();
  for (size_t i = 0; i < obstacles.size(); ++i) {
    const Segment& s = obstacles[i];
    if (PointSegmentDistance(fp.center, s) > reach || !RectTouchesSegment(fp, s)) continue;
    return world.ObstacleName(i);
  }
  for (const Target& t : world.targets) {
    if (RectTouchesCircle(fp, t.PositionAt(0), t.radius)) return t.Label();
  }
  return std::nullopt;
}

std::optional<World> LoadWorldFor(std::string_view name_or_file, const RobotModel& model,
                                  SourceManager& sm, DiagnosticEngine& diags) {
  std::optional<World> w = LoadWorld(name_or_file, sm, diags);
  if (!w) return w;
  if (auto what = StartObstruction(*w, model)) {
    const VehicleParams p = VehicleParams::FromModel(model);
    const Rect fp = Footprint(p, w->start);
    diags.Emit(DiagId::WorldStartInCollision, w->start_at, w->start.x, w->start.y,
               fmt::format("{:.1f}", Rad2Deg(w->start.h)), 2 * fp.half_length, 2 * fp.half_width,
               *what);
    return std::nullopt;
  }
  return w;
}

bool LoadWorldFor(std::string_view name_or_file, const RobotModel& model, World& out,
                  std::ostream& err) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto w = LoadWorldFor(name_or_file, model, sm, diags);
  for (const auto& d : diags.All()) err << FormatText(sm, d) << '\n';
  if (!w) return false;
  out = std::move(*w);
  return true;
}

Simulator::Simulator(World world, const RobotModel& model, SimConfig config,
                     std::vector<Fault> faults)
    : world_(std::move(world)),
      model_(model),
      params_(VehicleParams::FromModel(model)),
      config_(config),
      base_params_(params_),
      obstacles_(world_.Obstacles()),
      obstacle_index_(obstacles_),
      reflectors_(world_.Reflectors()),
      odo_rng_(Rng::Stream(config.seed, 0)),
      scan_rng_(Rng::Stream(config.seed, 1)),
      fix_rng_(Rng::Stream(config.seed, 2)),
      camera_rng_(Rng::Stream(config.seed, 3)) {
  if (!(config_.dt > 0) || !std::isfinite(config_.dt)) config_.dt = 0.01;
  faults_ = std::move(faults);
  Rng setup = Rng::Stream(config.seed, 4);
  scale_left_ = 1 + setup.Normal(0, config_.odo_scale_sigma);
  scale_right_ = 1 + setup.Normal(0, config_.odo_scale_sigma);
  truth_.pose = world_.start;
  dr_pose_ = world_.start;
  if (!std::isfinite(config_.battery_full)) config_.battery_full = 1.1 * model_.low_battery;
  voltage_ = config_.battery_full;
  CheckCollision(truth_);
  PublishOdometry();
  PublishFix();
  PublishScan();
  PublishTargets();
  Publish(battery_, hal::BatteryState{voltage_, false}, hal::SensorId::Battery);
}

bool Simulator::Due(double hz) const {
  if (!(hz > 0)) return false;
  const auto period =
      std::max<uint64_t>(1, static_cast<uint64_t>(std::llround(1 / (hz * config_.dt))));
  return step_ % period == 0;
}

bool Simulator::Faulted(hal::SensorId s, FaultKind k) const {
  const double t = Now();
  return std::any_of(faults_.begin(), faults_.end(), [&](const Fault& f) {
    return f.sensor == s && f.kind == k && t >= f.from && t < f.until;
  });
}

Fault* Simulator::ActiveFault(FaultKind k) {
  const double t = Now();
  for (Fault& f : faults_) {
    if (f.kind == k && t >= f.from && t < f.until) return &f;
  }
  return nullptr;
}

template <typename T>
void Simulator::Publish(std::optional<hal::Reading<T>>& slot, T value, hal::SensorId s) {
  if (Faulted(s, FaultKind::Freeze)) return;
  if (Faulted(s, FaultKind::NonFinite)) Poison(value);
  if (Faulted(s, FaultKind::OutOfRange)) Overrange(value, model_);
  if (Faulted(s, FaultKind::Repeat) && slot) value = slot->value;
  double stamp = Now();
  for (const Fault& f : faults_) {
    if (f.sensor == s && f.kind == FaultKind::Stale && stamp >= f.from && stamp < f.until)
      stamp = Now() - f.value;
  }
  slot = hal::Reading<T>{std::move(value), stamp, ++seq_};
}

void Simulator::Step() {
  const VehicleState before = truth_;
  // Robot faults act between the command and the vehicle.
  hal::DriveCommand drive = drive_;
  if (ActiveFault(FaultKind::DriveStuck) != nullptr) drive.speed = 0;
  // The e-stop circuit, not the software: pressed, it cuts the drive; once
  // released the drive stays cut until the command is zero, so the button
  // alone never restarts the robot (a short press too).
  bool cut = false;
  for (Fault& f : faults_) {
    if (f.kind != FaultKind::EStop || Now() < f.from) continue;
    if (Now() < f.until) {
      f.applied = true;
    } else if (f.applied && drive_.speed == 0) {
      f.applied = false;
    }
    cut = cut || f.applied;
  }
  if (cut) drive.speed = 0;
  // The model's `brake` actuator (actuator(brake,on), seed 4.5.4) holds the
  // wheels: the vehicle decelerates at its limit and stands while it is on.
  if (BrakeOn()) drive.speed = 0;
  if (Fault* f = ActiveFault(FaultKind::SteeringStuck)) {
    if (!f->applied) f->value = truth_.curvature, f->applied = true;
    drive.curvature = f->value;
  }
  truth_ = StepVehicle(params_, truth_, drive, config_.dt);
  CheckCollision(before);
  ++step_;
  StepOdometry(before);
  StepBattery(std::abs(truth_.distance - before.distance));
  if (Due(config_.odometry_hz)) PublishOdometry();
  if (Due(config_.fix_hz)) PublishFix();
  if (Due(config_.scan_hz)) PublishScan();
  if (Due(config_.camera_hz)) PublishTargets();
  if (Due(config_.battery_hz)) {
    double reading = voltage_;
    if (const Fault* f = ActiveFault(FaultKind::BatteryNoise)) {
      reading += (battery_swing_++ % 2 == 0 ? 1 : -1) * f->value;
    }
    Publish(battery_, hal::BatteryState{reading, charging_}, hal::SensorId::Battery);
  }
  ServeRequests();
}

void Simulator::Advance(double seconds) {
  if (!(seconds > 0) || !std::isfinite(seconds)) return;
  const auto n = static_cast<uint64_t>(std::llround(seconds / config_.dt));
  for (uint64_t i = 0; i < n; ++i) Step();
}

size_t Simulator::CollisionCount() const {
  return static_cast<size_t>(std::count_if(events_.begin(), events_.end(), [](const SimEvent& e) {
    return e.kind == SimEvent::Kind::Collision;
  }));
}

size_t Simulator::ContactCount() const {
  return static_cast<size_t>(std::count_if(events_.begin(), events_.end(),
                                           [](const SimEvent& e) { return e.IsContact(); }));
}

// The wheels' true increments with noise, summed until the next dead
// reckoning update.
void Simulator::StepOdometry(const VehicleState& before) {
  const double dx = truth_.pose.x - before.pose.x, dy = truth_.pose.y - before.pose.y;
  const double hm = before.pose.h + WrapAngle(truth_.pose.h - before.pose.h) / 2;
  const double ds = dx * std::cos(hm) + dy * std::sin(hm);
  const double dh = WrapAngle(truth_.pose.h - before.pose.h);
  double dl = ds - dh * params_.track / 2, dr = ds + dh * params_.track / 2;
  if (const Fault* f = ActiveFault(FaultKind::WheelSlip)) dl *= f->value, dr *= f->value;
  pending_left_ +=
      dl * scale_left_ + odo_rng_.Normal(0, config_.odo_sigma * std::sqrt(std::abs(dl)));
  pending_right_ +=
      dr * scale_right_ + odo_rng_.Normal(0, config_.odo_sigma * std::sqrt(std::abs(dr)));
}

// Dead reckoning by the seed's equation (1) (two wheels instead of four legs):
// ds = mean wheel increment, dh = their difference over the track,
// h += dh, x += cos(h)·ds, y += sin(h)·ds.
void Simulator::PublishOdometry() {
  const double ds = (pending_left_ + pending_right_) / 2;
  const double dh = (pending_right_ - pending_left_) / params_.track;
  pending_left_ = pending_right_ = 0;
  for (Fault& f : faults_) {
    if (f.kind != FaultKind::Jump || f.applied || Now() < f.from || Now() >= f.until) continue;
    dr_pose_.x += f.value;
    f.applied = true;
  }
  dr_pose_.h = WrapAngle(dr_pose_.h + dh);
  dr_pose_.x += std::cos(dr_pose_.h) * ds;
  dr_pose_.y += std::sin(dr_pose_.h) * ds;
  odometer_ += std::abs(ds);
  const double period = config_.odometry_hz > 0 ? 1 / config_.odometry_hz : config_.dt;
  measured_speed_ = step_ == 0 ? 0 : ds / period;
  Publish(odo_, hal::Odometry{dr_pose_, measured_speed_, truth_.curvature, odometer_},
          hal::SensorId::Odometry);
  const double gyro = Rad2Deg(dr_pose_.h);
  devices_["gyro"] = {gyro, Now(), ++seq_};
  // The brake reports its state with the odometry, as a robot's would: a
  // state set once must not go stale while it holds.
  if (const DeviceSpec* brake = model_.FindDevice("brake")) {
    if (auto it = devices_.find(brake->name); it != devices_.end())
      it->second = {it->second.value, Now(), ++seq_};
  }
  devices_["battery"] = {voltage_, Now(), ++seq_};
}

// Whether the scanner sees enough of the world to match the scan to the map
// (locmode(scanner)): kMapMatchEchoes of the last scan's beams met something
// within kMapMatchRange.
bool Simulator::ScanMatches() const {
  if (!scan_) return false;
  int echoes = 0;
  for (const double r : scan_->value.ranges)
    echoes += r < std::min(kMapMatchRange, model_.scanner_range);
  return echoes >= kMapMatchEchoes;
}

// A fix is the true pose in the navigation frame plus noise; it resets dead
// reckoning unless the robot is told to use odometry only. Its source is the
// locmode (seed 4.5.1): `automatic` the navigation subsystem's best, as
// accurate as the seed's MoRo (fix_sigma_xy, fix_sigma_h) everywhere;
// `scanner` matching the scan to the map, as accurate, but only where the
// scanner sees enough of the world (ScanMatches; in the open, none);
// `gps` a satellite fix of kGpsSigma in position with no heading of its own
// (dead reckoning's is kept), anywhere; `odo` none used.
void Simulator::PublishFix() {
  hal::Pose p = WorldToNav(truth_.pose);
  const bool gps = locmode_ == hal::LocMode::Gps;
  const double sigma = gps ? kGpsSigma : config_.fix_sigma_xy;
  p.x += fix_rng_.Normal(0, sigma);
  p.y += fix_rng_.Normal(0, sigma);
  p.h = WrapAngle(p.h + fix_rng_.Normal(0, config_.fix_sigma_h));
  if (gps) p.h = dr_pose_.h;
  // Before fix_startup the navigation subsystem has no fix yet (the noise
  // is drawn all the same, so the fixes after it do not depend on it).
  if (Now() + 1e-9 < config_.fix_startup) return;
  if (locmode_ == hal::LocMode::Scanner && !ScanMatches()) return;
  const bool frozen = Faulted(hal::SensorId::NavFix, FaultKind::Freeze) ||
                      Faulted(hal::SensorId::NavFix, FaultKind::NonFinite);
  if (step_ > 0 && locmode_ != hal::LocMode::Odo && !frozen) dr_pose_ = p;
  Publish(fix_, hal::NavFix{p, sigma, gps ? kPi : config_.fix_sigma_h}, hal::SensorId::NavFix);
}

hal::Pose Simulator::ScannerPose(const hal::Pose& ref) const {
  const double ahead = params_.footprint_offset + params_.length / 2 - 0.05;
  return FromFrame(ref, hal::Pose{ahead, 0, 0});
}

hal::LaserScan Simulator::CastScan(Rng* noise) const {
  std::vector<Circle> circles;
  for (const Target& t : world_.targets) circles.push_back({t.PositionAt(Now()), t.radius});
  hal::LaserScan s = Scan(ScannerPose(truth_.pose), obstacle_index_, circles, model_.scanner_range,
                          model_.scanner_noise, noise, reflectors_);
  s.origin = ScannerPose(dr_pose_);
  s.acquired = Now();
  return s;
}

void Simulator::PublishScan() {
  hal::LaserScan s = CastScan(&scan_rng_);
  devices_["laser"] = {s.ranges[hal::LaserScan::kBeams / 2], Now(), ++seq_};
  Publish(scan_, std::move(s), hal::SensorId::Scanner);
}

void Simulator::PublishTargets() {
  std::vector<hal::TargetSighting> seen;
  const hal::Pose eye = ScannerPose(truth_.pose), eye_nav = ScannerPose(dr_pose_);
  for (const Target& t : world_.targets) {
    const Vec2 p = t.PositionAt(Now());
    const double d = std::hypot(p.x - eye.x, p.y - eye.y);
    const double bearing = WrapAngle(std::atan2(p.y - eye.y, p.x - eye.x) - eye.h);
    if (d > config_.camera_range || std::abs(bearing) > config_.camera_fov / 2) continue;
    const double free = CastRay({eye.x, eye.y}, eye.h + bearing, obstacles_, {}, d);
    if (free < d - t.radius) continue;
    const double dm = d + camera_rng_.Normal(0, 0.01 * d);
    const double bm = bearing + camera_rng_.Normal(0, 0.005);
    const hal::Pose at = FromFrame(eye_nav, hal::Pose{dm * std::cos(bm), dm * std::sin(bm), 0});
    seen.push_back({t.color, at.x, at.y, bm, dm, 2 * t.radius});
  }
  Publish(targets_, std::move(seen), hal::SensorId::Camera);
}

void Simulator::StepBattery(double ds) {
  voltage_ -= config_.battery_per_m * ds + config_.battery_per_s * config_.dt;
  if (const Fault* f = ActiveFault(FaultKind::BatteryDrop)) voltage_ -= f->value * config_.dt;
  voltage_ = std::max(voltage_, 0.0);
  const Vec2 front = FrontPoint();
  const bool docked = world_.charger &&
                      std::hypot(front.x - world_.charger->x, front.y - world_.charger->y) <=
                          config_.charger_radius &&
                      std::abs(truth_.speed) < 0.01;
  if (docked && !charging_)
    events_.push_back({SimEvent::Kind::Charging, Now(), truth_.pose, "charger"});
  charging_ = docked;
  if (docked)
    voltage_ = std::min(config_.battery_full, voltage_ + config_.battery_charge * config_.dt);
  if (voltage_ < model_.low_battery && !low_reported_) {
    events_.push_back({SimEvent::Kind::LowBattery, Now(), truth_.pose,
                       fmt::format("{:.2f} V below {:.2f} V", voltage_, model_.low_battery)});
  }
  low_reported_ = voltage_ < model_.low_battery;
}

// The footprint against every wall, box and charger edge, then every target
// (people too) where it stands now: the first one it touches.
std::optional<size_t> Simulator::Touching(const Rect& fp) const {
  const double reach = std::hypot(fp.half_length, fp.half_width);
  const Vec2 c = fp.center;
  const double cscale = 1 + reach + std::abs(c.x) + std::abs(c.y);
  const std::span<const SegmentIndex::Box> boxes = obstacle_index_.Boxes();
  for (size_t i = 0; i < obstacles_.size(); ++i) {
    const Segment& s = obstacles_[i];
    // A segment whose bounding box, widened by the reach and a margin far
    // above PointSegmentDistance's rounding, leaves out the centre is
    // farther than the reach: the test below would skip it too (this one
    // spares its hypot on every wall every step).
    const SegmentIndex::Box& b = boxes[i];
    const double m = reach + 1e-9 * (cscale + b.scale);
    if (c.x < b.x0 - m || c.x > b.x1 + m || c.y < b.y0 - m || c.y > b.y1 + m) continue;
    if (PointSegmentDistance(c, s) > reach) continue;
    if (RectTouchesSegment(fp, s)) return i;
  }
  for (size_t i = 0; i < world_.targets.size(); ++i) {
    const Target& t = world_.targets[i];
    if (RectTouchesCircle(fp, t.PositionAt(Now()), t.radius)) return obstacles_.size() + i;
  }
  return std::nullopt;
}

std::string Simulator::Describe(size_t touched) const {
  if (touched < obstacles_.size()) return world_.ObstacleName(touched);
  return world_.targets[touched - obstacles_.size()].Label();
}

// Touching something is an event when contact begins: a collision when the
// robot moved in this step, a contact when it stood (something walked into
// it). By default a robot that moved into it stops where it was.
void Simulator::CheckCollision(const VehicleState& before) {
  const Rect fp = Footprint(params_, truth_.pose);
  const std::optional<size_t> hit = Touching(fp);
  if (!hit) {
    // Contact ends only once the robot is clear by kContactRelease, so a
    // robot pushing against a wall is one collision, not one per step.
    Rect grown = fp;
    grown.half_length += kContactRelease;
    grown.half_width += kContactRelease;
    if (in_contact_ && Touching(grown)) return;
    in_contact_ = false;
    return;
  }
  const bool moved =
      &before != &truth_ && (truth_.pose.x != before.pose.x || truth_.pose.y != before.pose.y ||
                             truth_.pose.h != before.pose.h);
  if (!in_contact_) {
    events_.push_back({moved ? SimEvent::Kind::Collision : SimEvent::Kind::Contact, Now(),
                       truth_.pose, Describe(*hit), moved ? std::abs(truth_.speed) : 0.0});
  }
  in_contact_ = true;
  if (config_.stop_on_collision && moved) {
    const double steer = truth_.steer, c = truth_.curvature, cc = truth_.curvature_cmd;
    truth_ = before;
    truth_.speed = 0;
    truth_.steer = steer, truth_.curvature = c, truth_.curvature_cmd = cc;
  }
}

hal::Pose Simulator::NavToWorld(const hal::Pose& p) const {
  return FromFrame(Inverse(nav_origin_), p);
}
hal::Pose Simulator::WorldToNav(const hal::Pose& p) const {
  return FromFrame(nav_origin_, p);
}

void Simulator::SetPose(const hal::Pose& pose) {
  nav_origin_ = FromFrame(pose, Inverse(truth_.pose));
  dr_pose_ = pose;
}

bool Simulator::BrakeOn() const {
  const DeviceSpec* brake = model_.FindDevice("brake");
  if (brake == nullptr) return false;
  auto it = devices_.find(brake->name);
  if (it == devices_.end()) return false;
  return it->second.value != model_.FindIdentifier("off").value_or(brake->min);
}

std::optional<hal::Reading<double>> Simulator::LatestDevice(std::string_view name) const {
  auto it = devices_.find(name);
  if (it == devices_.end()) return std::nullopt;
  if (Faulted(hal::SensorId::Device, FaultKind::NonFinite)) {
    return hal::Reading<double>{kNaN, it->second.stamp, it->second.seq};
  }
  return it->second;
}

void Simulator::Submit(hal::RequestId id, const hal::Request& request) {
  if (ActiveFault(FaultKind::RequestLost) != nullptr) return;  // never acknowledged
  pending_.push_back({id, request, Now() + kAckDelay[static_cast<int>(request.kind)]});
}

std::string Simulator::Apply(const hal::Request& r) {
  switch (r.kind) {
    case hal::RequestKind::Actuator:
      devices_[r.name] = {r.value, Now(), ++seq_};
      break;
    case hal::RequestKind::LocMode:
      locmode_ = hal::LocModeFromName(r.name).value_or(hal::LocMode::Automatic);
      break;
    case hal::RequestKind::MoveMode:
      return ApplyMoveMode(r.name);
    case hal::RequestKind::BodyPose:
      if (r.roll_deg) devices_["roll"] = {*r.roll_deg, Now(), ++seq_};
      if (r.pitch_deg) devices_["pitch"] = {*r.pitch_deg, Now(), ++seq_};
      if (r.clearance_m) ApplyClearance(*r.clearance_m);
      break;
    case hal::RequestKind::Manipulate:
      return ApplyManipulate(r.name);
  }
  return {};
}

Vec2 Simulator::FrontPoint() const {
  const double ahead = params_.footprint_offset + params_.length / 2;
  return {truth_.pose.x + ahead * std::cos(truth_.pose.h),
          truth_.pose.y + ahead * std::sin(truth_.pose.h)};
}

void Simulator::RebuildObstacles() {
  obstacles_ = world_.Obstacles();
  obstacle_index_ = SegmentIndex(obstacles_);
  reflectors_ = world_.Reflectors();
}

namespace {
// The modes of the simulated vehicles (seed 4.5.1 movemode: Workpartner's
// wheels, rolking and parking). A mode's speed limit is a fraction of the
// model's max_speed; `skid`: the articulation is held straight and the body
// turns on its legs (the vehicle steers like a differential drive); `locked`:
// all joints and actuators are locked, the robot does not move.
struct ModeSpec {
  std::string_view name;
  double speed_fraction;
  bool skid;
  bool locked;
};
constexpr ModeSpec kModes[] = {
    {"wheels", 1.0, false, false},
    {"rolking", 0.25, true, false},  // the legs slide along the ground: a quarter of the speed
    {"parking", 0.0, false, true},
};

// How much wider (fraction of robot_width) the footprint of a robot with an
// adjustable body gets at its lowest clearance than at mid clearance: its
// legs splay outwards to lower the body, and draw in to raise it.
constexpr double kLegSplay = 0.4;
}  // namespace

std::string Simulator::ApplyMoveMode(const std::string& mode) {
  const ModeSpec* spec = nullptr;
  for (const ModeSpec& m : kModes) {
    if (m.name == mode) spec = &m;
  }
  if (spec == nullptr) return fmt::format("the simulated vehicle has no movement mode `{}`", mode);
  if (std::abs(truth_.speed) > 0.01) return "the mode cannot change while the robot moves";
  const double width = params_.width;
  params_ = base_params_;
  params_.width = width;
  params_.max_speed = base_params_.max_speed * spec->speed_fraction;
  if (spec->skid) params_.kind = VehicleKind::DiffDrive;
  // The steering variable changes meaning: start it straight.
  truth_.steer = SteerOfCurvature(params_, truth_.curvature);
  movemode_ = mode == "wheels" ? std::string() : mode;
  devices_["speed_limit"] = {params_.max_speed, Now(), ++seq_};
  return {};
}

void Simulator::ApplyClearance(double clearance) {
  devices_["clearance"] = {clearance, Now(), ++seq_};
  const double lo = model_.clearance_min, hi = model_.clearance_max;
  if (!(hi > lo)) return;
  const double mid = (lo + hi) / 2;
  params_.width = base_params_.width * (1 + kLegSplay * (mid - clearance) / (hi - lo));
  devices_["footprint_width"] = {params_.width, Now(), ++seq_};
}

std::string Simulator::ApplyManipulate(const std::string& what) {
  const Vec2 front = FrontPoint();
  const double h = truth_.pose.h;
  const Vec2 ahead{std::cos(h), std::sin(h)};
  auto in_reach = [&](Vec2 nearest) {
    const Vec2 d = nearest - front;
    const double dist = Norm(d);
    if (dist > config_.manipulate_reach) return false;
    return dist < 1e-6 ||
           std::abs(std::atan2(Cross(ahead, d), Dot(ahead, d))) <= config_.manipulate_cone;
  };
  auto free_at = [&](const Rect& r) {
    for (const Segment& s : obstacles_) {
      if (RectTouchesSegment(r, s)) return false;
    }
    for (const Target& t : world_.targets) {
      if (RectTouchesCircle(r, t.PositionAt(Now()), t.radius)) return false;
    }
    return true;
  };
  if (what == "take") {
    if (carried_boxes_.size() >= kMaxCarriedBoxes) {
      return fmt::format("the load platform is full ({} boxes)", kMaxCarriedBoxes);
    }
    size_t best = world_.boxes.size();
    double best_d = 1e9;
    for (size_t i = 0; i < world_.boxes.size(); ++i) {
      double d = 1e9;
      Vec2 nearest = world_.boxes[i].center;
      for (const Segment& e : world_.boxes[i].Edges()) {
        const Vec2 ed = e.b - e.a;
        const double len2 = Dot(ed, ed);
        const double u = len2 > 0 ? std::clamp(Dot(front - e.a, ed) / len2, 0.0, 1.0) : 0;
        const Vec2 q = e.a + u * ed;
        if (Norm(q - front) < d) d = Norm(q - front), nearest = q;
      }
      if (in_reach(nearest) && d < best_d) best = i, best_d = d;
    }
    if (best == world_.boxes.size()) {
      return fmt::format("no box within reach ({:.1f} m in front of the robot)",
                         config_.manipulate_reach);
    }
    carried_boxes_.push_back(world_.boxes[best]);
    world_.boxes.erase(world_.boxes.begin() + static_cast<std::ptrdiff_t>(best));
    RebuildObstacles();
    devices_["carrying"] = {static_cast<double>(carried_boxes_.size()), Now(), ++seq_};
    return {};
  }
  if (what == "leave") {
    if (carried_boxes_.empty()) return "the robot carries no box";
    Rect put = carried_boxes_.back();
    put.h = h;
    put.center = front + (put.half_length + 0.05) * ahead;
    if (!free_at(put)) return "no room in front of the robot to put the box down";
    world_.boxes.push_back(put);
    carried_boxes_.pop_back();
    RebuildObstacles();
    devices_["carrying"] = {static_cast<double>(carried_boxes_.size()), Now(), ++seq_};
    return {};
  }
  if (what == "getball") {
    if (carried_ball_) return "the robot already holds a ball";
    for (size_t i = 0; i < world_.targets.size(); ++i) {
      const Target& t = world_.targets[i];
      if (!t.path.empty() && t.speed > 0) continue;  // a moving target is no ball to pick up
      const Vec2 d = t.position - front;
      const double n = Norm(d);
      const Vec2 surface = n > t.radius ? t.position - (t.radius / n) * d : front;
      if (!in_reach(surface)) continue;
      carried_ball_ = t;
      world_.targets.erase(world_.targets.begin() + static_cast<std::ptrdiff_t>(i));
      return {};
    }
    return fmt::format("no ball within reach ({:.1f} m in front of the robot)",
                       config_.manipulate_reach);
  }
  if (what == "giveball") {
    if (!carried_ball_) return "the robot holds no ball";
    Target t = *carried_ball_;
    t.position = front + (t.radius + 0.05) * ahead;
    world_.targets.push_back(t);
    carried_ball_.reset();
    return {};
  }
  return fmt::format("the manipulator has no task `{}`", what);
}

void Simulator::ServeRequests() {
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->due > Now() + 1e-9) {
      ++it;
      continue;
    }
    std::string why = Apply(it->request);
    acks_[it->id] = {it->id, why.empty(), std::move(why), Now()};
    it = pending_.erase(it);
  }
}

std::optional<hal::Ack> Simulator::TakeAck(hal::RequestId id) {
  auto it = acks_.find(id);
  if (it == acks_.end()) return std::nullopt;
  hal::Ack a = it->second;
  acks_.erase(it);
  return a;
}

}  // namespace ilmr::sim
