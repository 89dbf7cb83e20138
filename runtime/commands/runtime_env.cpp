// What the runtime's commands share while a task runs (runtime_env.h).
#include "runtime/commands/runtime_env.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "model/body.h"
#include "runtime/commands/scan_features.h"
#include "runtime/commands/scan_objects.h"

namespace ilmr::runtime {

Error NoteWithId(DiagId id, Error note) {
  if (note.message.empty() || note.id) return note;
  return RunError(id, note.message);
}

RuntimeEnv* EnvOf(CommandContext& ctx) {
  return dynamic_cast<RuntimeEnv*>(ctx.Env());
}

RuntimeEnv::RuntimeEnv(hal::Hal& hal, const RobotModel& model)
    : hal_(hal),
      model_(model),
      settings_(model_),
      drive_(hal, model_.max_accel),
      paths_(model_.pos_interval),
      doors_(model_.pose_tolerance) {}

motion::FollowerConfig RuntimeEnv::FollowerConfig() const {
  motion::FollowerConfig c = motion::FollowerConfigFrom(model_);
  c.controller.dt = kControlPeriod;
  c.speed.dt = kControlPeriod;
  // Which vehicles get the saturation fix is FollowerConfigFrom's decision
  // alone (docs/MOTION.md, bench/experiments/README.md).
  return c;
}

void RuntimeEnv::Tick() {
  Refresh();
  if (last_odo_) doors_.ForgetAway({last_odo_->pose.x, last_odo_->pose.y, last_odo_->pose.h});
  StepSeen();
  drive_.Step();
  paths_.Step(last_odo_);
  if (last_odo_) {
    const hal::Pose& p = last_odo_->pose;
    trail_.Step({p.x, p.y, p.h}, last_odo_->speed);
  }
}

void RuntimeEnv::Refresh() {
  const auto odo = hal_.ReadOdometry();
  if (!odo.ok()) return;
  last_odo_ = odo.value();
  if (located_ && odo.reading->stamp <= located_->second + 1e-9) {
    last_odo_->pose = {located_->first.x, located_->first.y, located_->first.h};
  }
}

std::optional<motion::VehicleState> RuntimeEnv::ReadState(SensorFault* fault) {
  const auto odo = hal_.ReadOdometry();
  if (odo.status == hal::ReadStatus::Pending) return std::nullopt;
  if (!odo.ok()) {
    const bool stale = odo.status == hal::ReadStatus::Stale;
    const DiagId id = stale ? DiagId::RunSensorStale : DiagId::RunSensorNonFinite;
    if (fault != nullptr) {
      *fault =
          stale ? Refusal(id, "odometry", fmt::format("{:.2f}", odo.age)) : Refusal(id, "odometry");
    }
    drive_.BeginStop();
    return std::nullopt;
  }
  Refresh();
  const hal::Odometry& o = *last_odo_;
  // The reading is up to one odometry period old at the control instant
  // (the two run on their own phases): bring it forward to now.
  double stamp = odo.reading->stamp;
  if (located_ && stamp <= located_->second + 1e-9) stamp = located_->second;
  const double age = std::clamp(hal_.Now() - stamp, 0.0, kMaxPredictedAge);
  return motion::PredictForward({{o.pose.x, o.pose.y, o.pose.h}, o.speed, o.curvature}, age);
}

RuntimeEnv::Subsumed RuntimeEnv::Subsume(const void* owner, const motion::VehicleState& s,
                                         const motion::PathFollower& follower, bool plan_changed) {
  using Kind = Subsumed::Kind;
  if (settings_.ObsAvoid() == ObsAvoidMode::Off) {
    avoid_owner_ = nullptr;
    return {};
  }
  if (owner != avoid_owner_) {
    avoidance_.Reset();
    avoid_owner_ = owner;
    plan_changed = true;
  }
  motion::AvoidanceBehaviour::Config& cfg = avoidance_.Settings();
  cfg.follower = FollowerConfig();
  cfg.robot_width = model_.robot_width;
  cfg.margin = model_.field_margin;
  cfg.max_curvature = model_.max_curvature;
  cfg.stall_timeout = model_.stall_timeout;
  cfg.drive_around = settings_.ObsAvoid() == ObsAvoidMode::On;
  cfg.body = Body();

  // The laser map: every new scan enters it. No usable scan is never "no
  // obstacle" (fail closed).
  const auto scan = hal_.ReadScan();
  motion::ScanState state = motion::ScanState::Ok;
  Error why;
  bool new_map = false;
  switch (scan.status) {
    case hal::ReadStatus::Pending:
      state = motion::ScanState::Missing;
      why = Refusal(DiagId::RunScanMissing);
      break;
    case hal::ReadStatus::Stale:
      state = motion::ScanState::Stale;
      why = FaultNote(scan);
      break;
    case hal::ReadStatus::Invalid:
      state = motion::ScanState::Invalid;
      why = FaultNote(scan);
      break;
    case hal::ReadStatus::Ok:
      last_scan_stamp_ = scan.reading->stamp;
      NoteScan(scan.value(), scan.reading->seq, s.pose);
      if (scan.reading->seq != map_seq_) {
        map_seq_ = scan.reading->seq;
        const hal::LaserScan& ls = scan.value();
        const motion::Pose2 origin{ls.origin.x, ls.origin.y, ls.origin.h};
        const auto echoes = ScanPointsInFrame(ls, {0, 0, 0});
        avoidance_.Map().Update(echoes, origin, std::min(ls.max_range, motion::kMapRange), s.pose,
                                ls.ranges);
        avoidance_.Map().ForgetUnder(s.pose, cfg.body,
                                     model_.robot_width / 2 + motion::kGuardMargin);
        new_map = true;
      }
      break;
  }
  const motion::Plan rest = follower.Rest();
  const auto d = avoidance_.Step(Now(), s, rest, plan_changed, state, new_map,
                                 std::abs(settings_.SetSpeedValue()), why);
  switch (d.out) {
    case motion::AvoidanceBehaviour::Output::Pass:
      return {Kind::Drive, d.note};
    case motion::AvoidanceBehaviour::Output::Drive: {
      drive_.Take(owner);
      const hal::Verdict v = hal_.Drive(d.cmd.speed, d.cmd.curvature);
      if (!v) {
        drive_.BeginStop();
        return {Kind::Fail, Error(v.id, v.reason)};
      }
      return {Kind::Held, d.note};
    }
    case motion::AvoidanceBehaviour::Output::Stop:
      drive_.BeginStop();
      return {Kind::Held, d.note};
    case motion::AvoidanceBehaviour::Output::HandBack:
      return {Kind::Rejoin, d.note};
    case motion::AvoidanceBehaviour::Output::Fail:
      drive_.BeginStop();
      return {Kind::Fail,
              Refusal(DiagId::RunMovementStalled, fmt::format("{:.1f}", avoidance_.HeldFor()),
                      "obstacle avoidance: " + d.note.message)};
  }
  return {};
}

void RuntimeEnv::StepSeen() {
  // Every new scan, whatever runs: the space beside a robot that drove past
  // it is seen when a turn(left|right) comes to look for room there.
  if (!last_odo_) return;
  const auto scan = hal_.ReadScan();
  if (!scan.ok() || scan.reading->seq == seen_seq_) return;
  const hal::Pose& p = last_odo_->pose;
  NoteScan(scan.value(), scan.reading->seq, {p.x, p.y, p.h});
}

void RuntimeEnv::NoteScan(const hal::LaserScan& scan, uint64_t seq, const motion::Pose2& robot) {
  if (seq == seen_seq_) return;
  seen_seq_ = seq;
  // The footprint first: an echo of this scan inside its padding wins.
  seen_.MarkFootprint(robot, Body(), model_.robot_width / 2 + motion::kBodyMargin);
  seen_.Update({scan.origin.x, scan.origin.y, scan.origin.h}, scan.ranges,
               hal::LaserScan::kFirstAngle, hal::LaserScan::kStep,
               std::min(scan.max_range, motion::kMapRange));
}

Error RuntimeEnv::HeldStill() {
  if (settings_.SpeedCap() <= 0) {
    const std::string& mode = settings_.Mode();
    return Refusal(DiagId::RunMovementHeld,
                   mode.empty() ? std::string("its movement mode allows no speed")
                                : fmt::format("movement mode `{}` allows no speed", mode),
                   "change the mode (`movemode(...)`)");
  }
  const DeviceSpec* brake = model_.FindDevice("brake");
  if (brake == nullptr) return {};
  const auto on = hal_.ReadDevice(brake->name);
  // A brake that said its state and then went quiet or non-finite is not
  // known to be off: held (fail closed). One never set reads as off.
  if (on.faulty()) {
    return Refusal(DiagId::RunMovementHeld,
                   fmt::format("the brake's state is not known ({})", ErrorText(FaultNote(on))),
                   fmt::format("check `{}`", brake->name));
  }
  const double off = model_.FindIdentifier("off").value_or(brake->min);
  if (!on.ok() || on.value() == off) return {};
  return Refusal(DiagId::RunMovementHeld,
                 fmt::format("the brake is on (`{}` = {})", brake->name, on.value()),
                 fmt::format("release it (`actuator({},off)`)", brake->name));
}

bool RuntimeEnv::SensorFaultNow() {
  const auto odo = hal_.ReadOdometry();
  if (odo.faulty()) return true;
  if (settings_.ObsAvoid() == ObsAvoidMode::Off || last_scan_stamp_ < 0 ||
      Now() - last_scan_stamp_ <= hal_.Config().max_scan_age)
    return false;
  const auto scan = hal_.ReadScan();
  return scan.faulty();
}

hal::Verdict RuntimeEnv::Locate(const motion::Pose2& p) {
  hal::Verdict v = hal_.Locate({p.x, p.y, p.h});
  if (!v) return v;
  located_.emplace(p, hal_.Now());
  seen_.Clear();  // the old cells are in the old frame
  avoidance_.Map().Clear();
  seen_seq_ = UINT64_MAX;
  if (last_odo_) {
    const hal::Pose& was = last_odo_->pose;
    trail_.Reframe({was.x, was.y, was.h}, p);
    last_odo_->pose = {p.x, p.y, p.h};
  }
  settings_.SetLastGoal(p);
  return v;
}

std::optional<motion::Pose2> RuntimeEnv::SeeObject(std::string_view object, SensorFault* fault) {
  const auto seen = hal_.ReadTargets();
  if (seen.faulty()) {
    if (fault != nullptr) *fault = FaultNote(seen);
    return std::nullopt;
  }
  if (!seen.ok() || !last_odo_) return std::nullopt;
  const ObjectSpec* spec = model_.FindObject(object);
  for (const hal::TargetSighting& t : seen.value()) {
    const bool match = t.color == object ||
                       (spec != nullptr && !spec->params.empty() && spec->params[0] == t.color);
    if (!match) continue;
    const hal::Pose& r = last_odo_->pose;
    return motion::Pose2{t.x, t.y, std::atan2(t.y - r.y, t.x - r.x)};
  }
  return std::nullopt;
}

double RuntimeEnv::FrontOffset() const {
  return hal::FrontOffset(model_);
}

motion::BodyExtent RuntimeEnv::Body() const {
  motion::BodyExtent b;
  b.front = std::clamp(FrontOffset(), 0.0, model_.robot_length);
  b.rear = model_.robot_length - b.front;
  return b;
}

std::optional<motion::Point2> RuntimeEnv::Front() const {
  if (!last_odo_) return std::nullopt;
  const hal::Pose& r = last_odo_->pose;
  const double f = FrontOffset();
  return motion::Point2{r.x + f * std::cos(r.h), r.y + f * std::sin(r.h)};
}

namespace {
template <typename T>
bool ReadFault(const hal::SensorRead<T>& r, SensorFault* fault) {
  if (!r.faulty()) return false;
  if (fault != nullptr) *fault = FaultNote(r);
  return true;
}
}  // namespace

std::optional<RuntimeEnv::ObjectFix> RuntimeEnv::LocateObject(std::string_view sensor,
                                                              std::string_view object,
                                                              SensorFault* fault, Error* why) {
  const ObjectSpec* spec = model_.FindObject(object);
  auto front = Front();
  if (sensor == "camera") {
    const auto seen = hal_.ReadTargets();
    if (ReadFault(seen, fault)) {
      drive_.BeginStop();
      return std::nullopt;
    }
    if (!seen.ok() || !front || !last_odo_) return std::nullopt;
    for (const hal::TargetSighting& t : seen.value()) {
      const bool match = t.color == object ||
                         (spec != nullptr && !spec->params.empty() && spec->params[0] == t.color);
      if (!match) continue;
      const double dx = t.x - front->x, dy = t.y - front->y;
      const double d = std::hypot(dx, dy);
      const double rad = t.width / 2;
      const double k = d > 1e-9 ? std::max(0.0, d - rad) / d : 0;
      const hal::Pose& r = last_odo_->pose;
      const motion::Point2 surf{front->x + k * dx, front->y + k * dy};
      return ObjectFix{{surf.x, surf.y, std::atan2(surf.y - r.y, surf.x - r.x)},
                       t.width,
                       std::max(0.0, d - rad)};
    }
    return std::nullopt;
  }
  // The scanner: the object's size from the model.
  std::optional<ObjectSize> size;
  if (spec != nullptr) size = ObjectSizeOf(*spec);
  if (!size) {
    if (why != nullptr) {
      *why = spec == nullptr ? Refusal(DiagId::RunNoSuchObject, object)
                             : Refusal(DiagId::RunObjectNeedsCamera, object, object);
    }
    return std::nullopt;
  }
  const auto scan = hal_.ReadScan();
  if (ReadFault(scan, fault)) {
    drive_.BeginStop();
    return std::nullopt;
  }
  if (!scan.ok() || !front || !last_odo_) return std::nullopt;
  for (const ScanObject& o : FindScanObjects(scan.value(), model_.scanner_noise)) {
    if (!MatchesObject(o, object, *size)) continue;
    // A charger is docked at on its wide face (its docking face; the world
    // format's WIDTH), even where a narrower side faces the robot more.
    const bool dock = IsCharger(object);
    const motion::Point2 face = dock ? o.wide_surface : o.surface;
    return ObjectFix{{face.x, face.y, dock ? o.wide_facing : o.facing},
                     o.width,
                     motion::Distance(front->x, front->y, face.x, face.y)};
  }
  return std::nullopt;
}

}  // namespace ilmr::runtime
