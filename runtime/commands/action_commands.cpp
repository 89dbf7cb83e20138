// The action commands (seed 4.5.4): sensor (battery, scanner ranges, door
// finding on a side, any other device; `forever` keeps it reading), findtarget
// (a door by scanner, a coloured object by camera, within the model's
// max_time_to_search), actuator (values outside the device's range refused),
// manipulate (a request and its acknowledgement) and init (done once the robot
// publishes odometry). Stale or non-finite readings fail the command with the
// HAL's diagnostic.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "runtime/commands/args.h"
#include "runtime/commands/factories.h"
#include "runtime/commands/request.h"
#include "runtime/commands/runtime_env.h"
#include "runtime/commands/scan_features.h"

namespace ilmr::runtime {
namespace {

// Scan edges sit up to a beam's spacing inside the opening: widths are
// accepted this much outside the door object's range (m).
constexpr double kDoorWidthSlack = 0.1;

template <typename T>
std::string FaultNote(const hal::SensorRead<T>& r, std::string_view sensor) {
  if (r.status == hal::ReadStatus::Stale) {
    return Refusal(DiagId::RunSensorStale, sensor, fmt::format("{:.2f}", r.age));
  }
  return Refusal(DiagId::RunSensorNonFinite, sensor);
}

template <typename T>
bool Faulty(const hal::SensorRead<T>& r) {
  return r.status == hal::ReadStatus::Stale || r.status == hal::ReadStatus::NonFinite;
}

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

// The nearest door not reported before on `side` (0: either), within reach.
std::optional<DoorSighting> NextDoor(RuntimeEnv& env, const hal::LaserScan& scan, int side,
                                     bool fresh) {
  const ObjectSpec* door = env.Model().FindObject("door");
  const double lo = ParamOr(door, 0, 0.8) - kDoorWidthSlack,
               hi = ParamOr(door, 1, 1.2) + kDoorWidthSlack;
  if (!env.LastOdometry()) return std::nullopt;
  const hal::Pose& r = env.LastOdometry()->pose;
  std::optional<DoorSighting> best;
  for (const DoorSighting& d : FindDoors(scan, {r.x, r.y, r.h}, lo, hi)) {
    if ((side != 0 && d.side != side) || d.distance > kDoorSearchRange) continue;
    if (fresh && env.DoorReported(d.pose)) continue;
    if (!best || d.distance < best->distance) best = d;
  }
  return best;
}

class Poller : public Command {
 public:
  CommandStatus Start(CommandContext& ctx) override {
    RuntimeEnv* env = EnvOf(ctx);
    if (env == nullptr) {
      ctx.Note("no runtime environment: this command needs a robot");
      return CommandStatus::Failed;
    }
    started_ = env->Now();
    return Poll(ctx, *env);
  }
  CommandStatus Tick(CommandContext& ctx) override {
    RuntimeEnv* env = EnvOf(ctx);
    return env == nullptr ? CommandStatus::Failed : Poll(ctx, *env);
  }
  void Halt(CommandContext&) override {}

 protected:
  virtual CommandStatus Poll(CommandContext& ctx, RuntimeEnv& env) = 0;
  static CommandStatus Fail(CommandContext& ctx, std::string note) {
    ctx.Note(std::move(note));
    return CommandStatus::Failed;
  }
  double started_ = 0;
};

// sensor(sensor[, what][, side][, forever])
class SensorCmd : public Poller {
  CommandStatus Poll(CommandContext& ctx, RuntimeEnv& env) override {
    const std::string name = DeviceArg(ctx, 0, env.Model());
    const bool forever = HasWord(ctx, "forever");
    CommandStatus s = Read(ctx, env, name);
    return (forever && s == CommandStatus::Done) ? CommandStatus::Running : s;
  }

  CommandStatus Read(CommandContext& ctx, RuntimeEnv& env, const std::string& name) {
    if (name == "battery") {
      auto b = env.Hal().ReadBattery();
      if (Faulty(b)) return Fail(ctx, FaultNote(b, name));
      if (!b.ok()) return CommandStatus::Running;
      ctx.SetValue(b.value().voltage);
      return CommandStatus::Done;
    }
    if (name == "scanner") return ReadScanner(ctx, env);
    if (name == "gyro") {
      SensorFault fault;
      auto st = env.ReadState(&fault);
      if (!fault.message.empty()) return Fail(ctx, fault.message);
      if (!st) return CommandStatus::Running;
      ctx.SetValue(motion::Rad2Deg(st->pose.h));
      return CommandStatus::Done;
    }
    auto d = env.Hal().ReadDevice(name);
    if (Faulty(d)) return Fail(ctx, FaultNote(d, name));
    if (!d.ok()) {
      if (env.Now() - started_ > env.Model().max_time_to_search) {
        return Fail(ctx, fmt::format("sensor `{}` gave no reading within {} s", name,
                                     env.Model().max_time_to_search));
      }
      return CommandStatus::Running;
    }
    ctx.SetValue(d.value());
    return CommandStatus::Done;
  }

  CommandStatus ReadScanner(CommandContext& ctx, RuntimeEnv& env) {
    auto scan = env.Hal().ReadScan();
    if (Faulty(scan)) return Fail(ctx, FaultNote(scan, "scanner"));
    if (!scan.ok()) return CommandStatus::Running;
    const std::string what = WordArg(ctx, 1);
    std::string side = WordArg(ctx, 2);
    if (what == "left" || what == "right") side = what;
    const int s = side == "left" ? 1 : side == "right" ? -1 : 0;
    if (what == "door") {
      // One look per new scan (other commands read the same scans).
      if (scan.reading->seq == last_seq_) return CommandStatus::Running;
      last_seq_ = scan.reading->seq;
      auto door = NextDoor(env, scan.value(), s, true);
      if (!door) return CommandStatus::Running;
      env.ReportDoor(door->pose);
      const motion::Pose2 goal = DoorGoal(env, door->pose);
      ctx.SetPose({goal.x, goal.y, goal.h});
      ctx.SetValue(door->width);
      ctx.SetDist(door->distance);
      return CommandStatus::Done;
    }
    const auto& r = scan.value().ranges;
    if (auto index = NumberArg(ctx, 1)) {
      const int i = static_cast<int>(std::lround(*index));
      if (i < 0 || i >= hal::LaserScan::kBeams) {
        return Fail(ctx, Refusal(DiagId::RunValueOutOfRange, "scanner reading index", *index, 0,
                                 hal::LaserScan::kBeams - 1));
      }
      ctx.SetValue(r[static_cast<size_t>(i)]);
      return CommandStatus::Done;
    }
    ctx.SetValue(*std::min_element(r.begin(), r.end()));
    return CommandStatus::Done;
  }

  uint64_t last_seq_ = UINT64_MAX;
};

// findtarget(sensor, object)
class FindTargetCmd : public Poller {
  CommandStatus Poll(CommandContext& ctx, RuntimeEnv& env) override {
    const std::string object = WordArg(ctx, 1);
    std::optional<motion::Pose2> found;
    if (object == "door") {
      auto scan = env.Hal().ReadScan();
      if (Faulty(scan)) return Fail(ctx, FaultNote(scan, "scanner"));
      if (scan.ok()) {
        if (auto d = NextDoor(env, scan.value(), 0, false)) found = DoorGoal(env, d->pose);
      }
    } else {
      SensorFault fault;
      found = env.SeeObject(object, &fault);
      if (!fault.message.empty()) return Fail(ctx, fault.message);
    }
    if (found) {
      ctx.SetPose({found->x, found->y, found->h});
      ctx.SetValue(1);
      return CommandStatus::Done;
    }
    if (env.Now() - started_ > env.Model().max_time_to_search) {
      return Fail(ctx, fmt::format("`{}` was not found within max_time_to_search ({} s)", object,
                                   env.Model().max_time_to_search));
    }
    return CommandStatus::Running;
  }
};

// init([subsystem, ...]): the robot is ready once it publishes odometry.
class InitCmd : public Poller {
  CommandStatus Poll(CommandContext& ctx, RuntimeEnv& env) override {
    SensorFault fault;
    auto s = env.ReadState(&fault);
    if (!fault.message.empty()) return Fail(ctx, fault.message);
    return s ? CommandStatus::Done : CommandStatus::Running;
  }
};

// actuator(actuator, value): on/off are the model's identifiers.
BuiltRequest ActuatorRequest(CommandContext& ctx, RuntimeEnv& env) {
  BuiltRequest b;
  b.request.kind = hal::RequestKind::Actuator;
  b.request.name = DeviceArg(ctx, 0, env.Model());
  std::optional<double> v = NumberArg(ctx, 1);
  if (!v) {
    const std::string w = WordArg(ctx, 1);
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
  r.name = WordArg(ctx, 0);
  return r;
}

}  // namespace

std::unique_ptr<Command> MakeSensor(const CallSite&) {
  return std::make_unique<SensorCmd>();
}
std::unique_ptr<Command> MakeFindTarget(const CallSite&) {
  return std::make_unique<FindTargetCmd>();
}
std::unique_ptr<Command> MakeActuator(const CallSite&) {
  return std::make_unique<RequestCommand>(RequestCommand::CheckedBuilder(ActuatorRequest));
}
std::unique_ptr<Command> MakeManipulate(const CallSite&) {
  return std::make_unique<RequestCommand>(RequestCommand::Builder(ManipulateRequest));
}
std::unique_ptr<Command> MakeInit(const CallSite&) {
  return std::make_unique<InitCmd>();
}

}  // namespace ilmr::runtime
