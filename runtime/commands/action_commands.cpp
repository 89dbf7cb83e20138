// The action commands (seed 4.5.4): sensor (battery, scanner ranges, door
// finding on a side, any other device; `forever` keeps it reading), findtarget
// (a door by scanner, a box or charger by its shape in the scan, a coloured
// object by camera, turning the robot to search, within the model's
// max_time_to_search), actuator (values outside the device's range refused),
// manipulate (a request and its acknowledgement: the robot takes or leaves a
// box) and init (done once the named sensors and services publish). Stale or non-finite readings
// fail the command with the HAL's diagnostic.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "grammar/ascii.h"
#include "runtime/commands/args.h"
#include "runtime/commands/factories.h"
#include "runtime/commands/request.h"
#include "runtime/commands/robot_command.h"
#include "runtime/commands/runtime_env.h"
#include "runtime/commands/scan_features.h"

namespace ilmr::runtime {
namespace {

// Scan edges sit up to a beam's spacing inside the opening: widths are
// accepted this much outside the door object's range (m).
constexpr double kDoorWidthSlack = 0.1;

double ParamOr(const ObjectSpec* o, size_t i, double fallback) {
  if (o == nullptr || i >= o->params.size()) return fallback;
  double v = fallback;
  const std::string& s = o->params[i];
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

// Where a found door is written: its centre moved this fraction of the
// robot's length through the opening, so that `gotoxy(door)` ends with the
// whole robot in the door rather than its reference point on the wall line.
constexpr double kDoorGoalDepth = 0.5;

motion::Pose2 DoorGoal(const RuntimeEnv& env, const motion::Pose2& centre) {
  const double d = kDoorGoalDepth * env.Model().robot_length;
  return {centre.x + d * std::cos(centre.h), centre.y + d * std::sin(centre.h), centre.h};
}

// The nearest door on `side` (0: either) within reach, skipping those that
// `statement` reported and the robot has not been away from since
// (RuntimeEnv::DoorReported; null: none skipped). So a search run again by
// the same statement while the robot is still beside the door it found
// (4.5.5's and Figure 27's loops) looks for the next door, and after the
// robot has been away and comes back (Figure 20's second MyDoor, its
// forever search on the way back) it finds that door again.
std::optional<DoorSighting> NextDoor(RuntimeEnv& env, const hal::LaserScan& scan, int side,
                                     const SourcePos* statement) {
  const ObjectSpec* door = env.Model().FindObject("door");
  const double lo = ParamOr(door, 0, 0.8) - kDoorWidthSlack,
               hi = ParamOr(door, 1, 1.2) + kDoorWidthSlack;
  if (!env.LastOdometry()) return std::nullopt;
  const hal::Pose& r = env.LastOdometry()->pose;
  std::optional<DoorSighting> best;
  for (const DoorSighting& d : FindDoors(scan, {r.x, r.y, r.h}, lo, hi)) {
    if ((side != 0 && d.side != side) || d.distance > kDoorSearchRange) continue;
    if (statement != nullptr && env.Doors().Reported(*statement, d.pose)) continue;
    if (!best || d.distance < best->distance) best = d;
  }
  return best;
}

// sensor(sensor[, what][, side][, forever]): the scanner's nearest echo
// (on `left` or `right` only when named), one beam by index, or a door.
class SensorCmd : public RobotCommand {
 public:
  // A one-shot value (the battery, a range, a device) reads again while a
  // pending guard watches it (Command::Rereads); a door search does not: a
  // second look would find another door.
  bool Rereads(CommandContext& ctx) const override {
    return !FlagArg(ctx, "forever") && WordArg(ctx, "what") != "door";
  }

 private:
  CommandStatus Step(CommandContext& ctx, RuntimeEnv& env) override {
    const std::string name = DeviceArg(ctx, "sensor", env.Model());
    const bool forever = FlagArg(ctx, "forever");
    CommandStatus s = Read(ctx, env, name);
    if (forever && s == CommandStatus::Done) {
      // Seed 4.5.4: the variable turns true with each reading (each door
      // found) and keeps the latest; clear(v) resets it for the next one.
      ctx.Write(Field::Status, 1);
      return CommandStatus::Running;
    }
    return s;
  }

  CommandStatus Read(CommandContext& ctx, RuntimeEnv& env, const std::string& name) {
    if (name == "battery") {
      auto b = env.Hal().ReadBattery();
      if (b.faulty()) return Fail(ctx, FaultNote(b));
      if (!b.ok()) return CommandStatus::Running;
      ctx.SetValue(b.value().voltage);
      return CommandStatus::Done;
    }
    if (name == "scanner") return ReadScanner(ctx, env);
    if (name == "gyro") {
      SensorFault fault;
      auto st = env.ReadState(&fault);
      if (!fault.message.empty()) return Fail(ctx, fault);
      if (!st) return CommandStatus::Running;
      ctx.SetValue(motion::Rad2Deg(st->pose.h));
      return CommandStatus::Done;
    }
    auto d = env.Hal().ReadDevice(name);
    if (d.faulty()) return Fail(ctx, FaultNote(d));
    if (!d.ok()) {
      if (env.Now() - started_ > env.Model().max_time_to_search) {
        return Fail(ctx, Refusal(DiagId::RunSensorNoReading, name, env.Model().max_time_to_search));
      }
      return CommandStatus::Running;
    }
    ctx.SetValue(d.value());
    return CommandStatus::Done;
  }

  CommandStatus ReadScanner(CommandContext& ctx, RuntimeEnv& env) {
    auto scan = env.Hal().ReadScan();
    if (scan.faulty()) return Fail(ctx, FaultNote(scan));
    if (!scan.ok()) return CommandStatus::Running;
    const std::string what = WordArg(ctx, "what");
    std::string side = WordArg(ctx, "side");
    if (what == "left" || what == "right") side = what;
    const int s = side == "left" ? 1 : side == "right" ? -1 : 0;
    if (what == "door") {
      // One look per new scan (other commands read the same scans).
      if (scan.reading->seq == last_seq_) return CommandStatus::Running;
      last_seq_ = scan.reading->seq;
      auto door = NextDoor(env, scan.value(), s, &ctx.Site().pos);
      if (!door) return CommandStatus::Running;
      env.Doors().Report(ctx.Site().pos, door->pose);
      const motion::Pose2 goal = DoorGoal(env, door->pose);
      ctx.SetPose({goal.x, goal.y, goal.h});
      // The door itself is its opening: `Door == MyDoor` compares the
      // centres, whichever side each was seen from (Figure 20).
      ctx.SetPlace(door->pose.x, door->pose.y);
      ctx.SetValue(door->width);
      ctx.SetDist(door->distance);
      return CommandStatus::Done;
    }
    const auto& r = scan.value().ranges;
    if (auto index = NumberArg(ctx, "what")) {
      const int i = static_cast<int>(std::lround(*index));
      if (i < 0 || i >= hal::LaserScan::kBeams) {
        return Fail(ctx, Refusal(DiagId::RunValueOutOfRange, "scanner reading index", *index, 0,
                                 hal::LaserScan::kBeams - 1));
      }
      ctx.SetValue(r[static_cast<size_t>(i)]);
      return CommandStatus::Done;
    }
    // The nearest echo: of the whole scan, or of the side named (seed
    // 4.5.4, "the scanner readings on the left"): left the beams from just
    // left of straight ahead to +90°, right those to −90°.
    constexpr size_t kAhead = hal::LaserScan::kBeams / 2;
    const auto first = s > 0 ? r.begin() + kAhead + 1 : r.begin();
    const auto last = s < 0 ? r.begin() + kAhead : r.end();
    ctx.SetValue(*std::min_element(first, last));
    return CommandStatus::Done;
  }

  uint64_t last_seq_ = UINT64_MAX;
};

// findtarget(sensor, object): a door by the scanner's gaps; an object of
// [OBJECTS] with sizes by its shape in the scan (box, charger); an object
// with a colour by the camera (user, ball). It writes the point of the
// object's surface facing the robot (x, y; h across that face into the
// object, or the camera's bearing), its width
// (value) and the distance from the robot's front to it (dist). When the
// object is not in view and no movement drives, it searches: the robot
// turns on its tightest circle (at kSearchSpeed) until the object comes
// into view, it has turned a full circle (failed), or the way ahead is
// blocked (failed); within max_time_to_search, or the time the full circle
// takes when that is longer (MoRo's 0.75 m radius at kSearchSpeed: 24 s
// against its 10 s; a shorter search looks over less than half the circle).
constexpr double kSearchSpeed = 0.2;       // m/s
constexpr double kSearchStartAfter = 0.5;  // s of looking before turning
constexpr double kSearchClearance = 0.4;   // m free ahead of the front while turning
constexpr double kSearchFullTurn = 2 * kPi;
constexpr double kSearchSweep = 0.3;    // m of the turn ahead checked against the space seen
constexpr double kSearchMargin = 0.05;  // m more than the body all round

// How long findtarget looks: max_time_to_search, or the search circle's
// time (and the look before it) when that is longer.
double SearchTime(const RobotModel& m) {
  const double v = std::min(kSearchSpeed, m.max_speed);
  const double circle = m.max_curvature > 0 && v > 0 ? kSearchFullTurn / m.max_curvature / v : 0;
  return std::max(m.max_time_to_search, kSearchStartAfter + circle + 1.0);
}

class FindTargetCmd : public RobotCommand {
 public:
  void Halt(CommandContext& ctx) override {
    if (RuntimeEnv* env = EnvOf(ctx)) StopSearch(*env);
  }

 private:
  CommandStatus Step(CommandContext& ctx, RuntimeEnv& env) override {
    const std::string sensor = DeviceArg(ctx, "sensor", env.Model());
    const std::string object = WordArg(ctx, "object");
    std::optional<motion::Pose2> found;
    if (stopping_) return Settle(ctx, env);
    if (object == "door") {
      auto scan = env.Hal().ReadScan();
      if (scan.faulty()) return Fail(ctx, env, FaultNote(scan));
      if (scan.ok()) {
        if (auto d = NextDoor(env, scan.value(), 0, nullptr)) {
          found = DoorGoal(env, d->pose);
          ctx.SetPlace(d->pose.x, d->pose.y);
          ctx.SetValue(d->width);
          ctx.SetDist(d->distance);
        }
      }
    } else {
      SensorFault fault;
      Error why;
      auto fix = env.LocateObject(sensor, object, &fault, &why);
      if (!fault.message.empty()) return Fail(ctx, env, fault);
      if (!why.message.empty()) return Fail(ctx, env, why);
      if (fix) {
        found = fix->surface;
        ctx.SetValue(fix->width);
        ctx.SetDist(fix->distance);
      }
    }
    if (stopping_) return Settle(ctx, env);
    if (found) {
      ctx.SetPose({found->x, found->y, found->h});
      if (!searching_) return CommandStatus::Done;
      // Found while turning: done once the robot stands (a controlled stop).
      StopSearch(env);
      stopping_ = true;
      return Settle(ctx, env);
    }
    const double limit = SearchTime(env.Model());
    if (env.Now() - started_ > limit) {
      return Fail(ctx, env,
                  Refusal(DiagId::RunTargetNotFound, object,
                          limit > env.Model().max_time_to_search
                              ? fmt::format("within the {:.0f} s a full search circle takes", limit)
                              : fmt::format("within max_time_to_search ({} s)",
                                            env.Model().max_time_to_search)));
    }
    return Search(ctx, env, object);
  }

  // Fails; while the search turns, only once the robot stands.
  CommandStatus Fail(CommandContext& ctx, RuntimeEnv& env, Error note) {
    if (searching_ && env.Drive().Owns(this)) {
      StopSearch(env);
      stopping_ = true;
      pending_failure_ = std::move(note);
      return Settle(ctx, env);
    }
    StopSearch(env);
    return RobotCommand::Fail(ctx, std::move(note));
  }

  void StopSearch(RuntimeEnv& env) {
    if (searching_ && env.Drive().Owns(this)) env.Drive().BeginStop();
    searching_ = false;
  }

  // After a search turn found the object: done when the robot stands.
  CommandStatus Settle(CommandContext& ctx, RuntimeEnv& env) {
    const auto& odo = env.LastOdometry();
    const bool still = odo && std::abs(odo->speed) < 0.01 && !env.Drive().Stopping();
    if (!still) return CommandStatus::Running;
    if (!pending_failure_.message.empty()) return RobotCommand::Fail(ctx, pending_failure_);
    return CommandStatus::Done;
  }

  // One step of the search turn (see the class comment).
  CommandStatus Search(CommandContext& ctx, RuntimeEnv& env, const std::string& object) {
    if (searching_ && !env.Drive().Owns(this)) searching_ = false;  // a movement took over
    const auto& odo = env.LastOdometry();
    if (!odo) return CommandStatus::Running;
    if (!searching_) {
      if (env.Now() - started_ < kSearchStartAfter || env.Drive().Active() ||
          env.Drive().Stopping() || turned_ >= kSearchFullTurn) {
        return CommandStatus::Running;
      }
      env.Drive().Take(this);
      searching_ = true;
      last_h_ = odo->pose.h;
    }
    turned_ += std::abs(motion::WrapAngle(odo->pose.h - last_h_));
    last_h_ = odo->pose.h;
    if (turned_ >= kSearchFullTurn) {
      return Fail(ctx, env,
                  Refusal(DiagId::RunTargetNotFound, object, "after a full turn on the spot"));
    }
    auto scan = env.Hal().ReadScan();
    if (scan.faulty()) return Fail(ctx, env, FaultNote(scan));
    if (scan.ok()) {
      const auto& r = scan.value().ranges;
      for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
        const double a = hal::LaserScan::BeamAngle(i);
        if (std::abs(a) > 0.8 || r[static_cast<size_t>(i)] >= scan.value().max_range) continue;
        const double ahead = r[static_cast<size_t>(i)] * std::cos(a),
                     side = r[static_cast<size_t>(i)] * std::sin(a);
        if (ahead < kSearchClearance && std::abs(side) < env.Model().robot_width / 2 + 0.1) {
          return Fail(ctx, env,
                      Refusal(DiagId::RunTargetNoRoom, object,
                              fmt::format("an obstacle {:.2f} m ahead", ahead)));
        }
      }
    }
    // The body swept along the next kSearchSweep of the turn, kSearchMargin
    // more all round, through no cell the scanner has seen occupied: its
    // side swings over what the scanner ahead no longer sees (beside
    // Figure 20's box door the search turn touched the jamb at 0.16 m/s).
    // Space not seen yet does not stop it (beside a robot that has just
    // started); the protective field guards the way ahead.
    {
      const hal::Pose& p = odo->pose;
      const motion::BodyExtent b = env.Body();
      motion::Plan arc;
      motion::AppendSegment(
          arc, motion::ArcPath({p.x, p.y, p.h}, env.Model().max_curvature, kSearchSweep, 1));
      if (motion::PlanSeen(arc, env.Seen(), {b.front + kSearchMargin, b.rear + kSearchMargin},
                           env.Model().robot_width / 2 + motion::kBodyMargin + kSearchMargin) ==
          motion::SeenMap::Cell::Occupied) {
        return Fail(ctx, env,
                    Refusal(DiagId::RunTargetNoRoom, object,
                            "the turn would sweep the body over an obstacle beside it"));
      }
    }
    // Up to the search speed within max_accel (per tick of the caller).
    const double target = std::min(kSearchSpeed, env.Model().max_speed);
    const double now = env.Now();
    const double dt = last_drive_ < 0 ? 0 : now - last_drive_;
    last_drive_ = now;
    const double v = std::min(target, env.Hal().LastDrive().speed + env.Model().max_accel * dt);
    if (!env.Hal().Drive(std::max(0.0, v), env.Model().max_curvature)) env.Hal().Stop();
    return CommandStatus::Running;
  }

  bool searching_ = false;
  bool stopping_ = false;
  Error pending_failure_;
  double last_drive_ = -1;
  double turned_ = 0;
  double last_h_ = 0;
};

// init([subsystem, ...]): a task variable named is reset (as clear(v)); each
// named sensor or service is ready — odometry
// always; `navi` (and gps) a navigation fix, `scanner` a scan, `camera` a
// camera reading, `battery` a battery reading, any other device a reading
// of it. Without arguments: odometry, a fix, a scan and the battery. The
// task does not go on until it is done (notes: init stops the cursor);
// failed with a note after max_time_to_search.
class InitCmd : public RobotCommand {
  // A task variable among the arguments is reset once, at the start (seed
  // 4.5.4: "a sensor, service or a variable"); the rest are waited for.
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override {
    for (const ArgValue* a : ctx.ArgsFor("subsystem"))
      if (a->kind == ArgValue::Kind::Variable) ctx.ClearVariable(a->index);
    return Step(ctx, env);
  }

  CommandStatus Step(CommandContext& ctx, RuntimeEnv& env) override {
    SensorFault fault;
    auto s = env.ReadState(&fault);
    if (!fault.message.empty()) return Fail(ctx, fault);
    std::vector<std::string> wanted;
    bool any = false;
    for (const ArgValue* a : ctx.ArgsFor("subsystem")) {
      any = true;
      if (a->kind == ArgValue::Kind::Variable) continue;
      std::string name = DeviceName(ctx, *a, env.Model());
      if (!name.empty()) wanted.push_back(std::move(name));
    }
    // Without arguments, everything; with only variables, just odometry.
    if (wanted.empty() && !any) wanted = {"navi", "scanner", "battery"};
    bool ready = s.has_value();
    std::string waiting = ready ? "" : "odometry";
    for (const std::string& w : wanted) {
      if (!ready) break;
      if (w == "navi" || w == "gps" || w == "navigation") {
        auto f = env.Hal().ReadFix();
        if (f.faulty()) return Fail(ctx, FaultNote(f));
        if (!f.ok()) ready = false, waiting = "a navigation fix";
      } else if (w == "scanner") {
        auto sc = env.Hal().ReadScan();
        if (sc.faulty()) return Fail(ctx, FaultNote(sc));
        if (!sc.ok()) ready = false, waiting = "a scan";
      } else if (w == "battery") {
        auto b = env.Hal().ReadBattery();
        if (b.faulty()) return Fail(ctx, FaultNote(b));
        if (!b.ok()) ready = false, waiting = "a battery reading";
      } else if (w == "camera") {
        auto c = env.Hal().ReadTargets();
        if (c.faulty()) return Fail(ctx, FaultNote(c));
        if (!c.ok()) ready = false, waiting = "a camera reading";
      } else if (w != "odometry" && w != "gyro") {
        auto d = env.Hal().ReadDevice(w);
        if (d.faulty()) return Fail(ctx, FaultNote(d));
        if (!d.ok()) ready = false, waiting = fmt::format("a reading of `{}`", w);
      }
    }
    if (ready) {
      ctx.SetValue(env.Now() - started_);
      return CommandStatus::Done;
    }
    if (env.Now() - started_ > env.Model().max_time_to_search) {
      return Fail(ctx, Refusal(DiagId::RunInitTimeout, waiting, env.Model().max_time_to_search));
    }
    return CommandStatus::Running;
  }
};

// actuator(actuator, value): on/off are the model's identifiers.
BuiltRequest ActuatorRequest(CommandContext& ctx, RuntimeEnv& env) {
  BuiltRequest b;
  b.request.kind = hal::RequestKind::Actuator;
  b.request.name = DeviceArg(ctx, "actuator", env.Model());
  std::optional<double> v = NumberArg(ctx, "value");
  if (!v) {
    const std::string w = WordArg(ctx, "value");
    v = env.Model().FindIdentifier(w);
    if (!v) v = w == "on" ? 1.0 : 0.0;
  }
  b.request.value = *v;
  const DeviceSpec* dev = env.Model().FindDevice(b.request.name);
  if (dev != nullptr && (!std::isfinite(*v) || *v < dev->min || *v > dev->max)) {
    b.refused = Refusal(DiagId::RunValueOutOfRange, fmt::format("`{}` value", dev->name), *v,
                        dev->min, dev->max);
  }
  return b;
}

hal::Request ManipulateRequest(CommandContext& ctx, RuntimeEnv&) {
  hal::Request r;
  r.kind = hal::RequestKind::Manipulate;
  r.name = WordArg(ctx, "task");
  return r;
}

// The registration: one row per command, id → factory (factories.h).
// clang-format off
constexpr CommandRow kRows[] = {
    {CommandId::Sensor, Make<SensorCmd>},
    {CommandId::FindTarget, Make<FindTargetCmd>},
    {CommandId::Actuator, MakeRequest<ActuatorRequest>},
    {CommandId::Manipulate, MakeRequest<ManipulateRequest>},
    {CommandId::Init, Make<InitCmd>},
};
// clang-format on

}  // namespace

std::span<const CommandRow> ActionCommands() {
  return kRows;
}

}  // namespace ilmr::runtime
