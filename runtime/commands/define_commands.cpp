// The define commands (seed 4.5.1): speed, locate (set and read), use,
// advancestop, obsavoid, record / record(close), savepos, createpath, and
// movemode / locmode / bodypose, which go to the robot as HAL requests and
// end with its acknowledgement. Values that arrive through variables are
// checked here against the robot model (RunSpeedAboveMax, RunValueOutOfRange)
// and refused with a note saying why.
#include <fmt/format.h>

#include <cmath>

#include "grammar/ascii.h"
#include "runtime/commands/args.h"
#include "runtime/commands/factories.h"
#include "runtime/commands/request.h"
#include "runtime/commands/robot_command.h"
#include "runtime/commands/runtime_env.h"

namespace ilmr::runtime {
namespace {

// speed(value[, w])
class SpeedCmd : public RobotCommand {
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override {
    const double v = NumberArg(ctx, "value").value_or(env.Model().default_speed);
    const double vmax = env.Model().max_speed;
    if (!std::isfinite(v) || std::abs(v) > vmax)
      return Fail(ctx, Refusal(DiagId::RunSpeedAboveMax, v, vmax));
    if (FlagArg(ctx, "w") && env.Drive().Active()) {
      env.Settings().SetSpeedAfterMovement(v);
    } else {
      env.Settings().SetSpeed(v);
    }
    ctx.SetValue(v);
    return CommandStatus::Done;
  }
};

// locate(x, y, h) | v = locate(x|y|h)
class LocateCmd : public RobotCommand {
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override {
    if (ctx.FormHas("field")) return Step(ctx, env);
    const double x = NumberArg(ctx, "x").value_or(0), y = NumberArg(ctx, "y").value_or(0);
    const double h = NumberArg(ctx, "h").value_or(0);
    if (!std::isfinite(h) || std::abs(h) > 180) {
      return Fail(ctx, Refusal(DiagId::RunValueOutOfRange, "heading (deg)", h, -180, 180));
    }
    const motion::Pose2 p{x, y, motion::Deg2Rad(h)};
    hal::Verdict v = env.Locate(p);
    if (!v) return Fail(ctx, Error(v.id, v.reason));
    ctx.SetPose({p.x, p.y, p.h});
    return CommandStatus::Done;
  }
  // The read form waits for the first odometry.
  CommandStatus Step(CommandContext& ctx, RuntimeEnv& env) override {
    SensorFault fault;
    auto s = env.ReadState(&fault);
    if (!fault.message.empty()) return Fail(ctx, fault);
    if (!s) return CommandStatus::Running;
    const std::string field = WordArg(ctx, "field");
    const double v = field == "x"   ? s->pose.x
                     : field == "y" ? s->pose.y
                                    : motion::Rad2Deg(s->pose.h);
    ctx.SetValue(v);
    ctx.SetPose({s->pose.x, s->pose.y, s->pose.h});
    return CommandStatus::Done;
  }
};

// use(abspos|goalpos)
class UseCmd : public RobotCommand {
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override {
    env.Settings().SetUseGoalPos(WordArg(ctx, "start") == "goalpos");
    return CommandStatus::Done;
  }
};

// advancestop(distance)
class AdvanceStopCmd : public RobotCommand {
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override {
    const double d = NumberArg(ctx, "distance").value_or(0);
    if (!std::isfinite(d) || d < 0) {
      return Fail(ctx, Refusal(DiagId::RunValueOutOfRange, "advancestop distance", d, 0, "∞"));
    }
    env.Settings().SetAdvanceStop(d);
    return CommandStatus::Done;
  }
};

// obsavoid(on|off|stop)
class ObsAvoidCmd : public RobotCommand {
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override {
    const std::string m = WordArg(ctx, "mode");
    env.Settings().SetObsAvoid(m == "on"     ? ObsAvoidMode::On
                               : m == "stop" ? ObsAvoidMode::Stop
                                             : ObsAvoidMode::Off);
    return CommandStatus::Done;
  }
};

// record(path) | record(close): the path closed is kept in the run's paths
// folder (PathStore::Keep), so `followpath(path)` of a later run follows it.
class RecordCmd : public RobotCommand {
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override {
    if (ctx.FormHas("close")) {
      const std::string name = env.Paths().RecordingName();
      auto len = env.Paths().CloseRecording(env.LastOdometry());
      if (!len) return Fail(ctx, Refusal(DiagId::RunRecordNotOpen));
      // Kept for later runs in the paths folder, or said why not.
      if (Error kept = env.Paths().Keep(name); !kept.message.empty()) ctx.Note(kept);
      ctx.SetDist(*len);
      return CommandStatus::Done;
    }
    env.Paths().StartRecording(WordArg(ctx, "path"), env.LastOdometry());
    return CommandStatus::Done;
  }
};

// savepos(name[, device]): the robot's pose, or the point the device's beam
// straight ahead hits (the laser scanner), with the robot's heading.
class SavePosCmd : public RobotCommand {
  CommandStatus Step(CommandContext& ctx, RuntimeEnv& env) override {
    SensorFault fault;
    auto s = env.ReadState(&fault);
    if (!fault.message.empty()) return Fail(ctx, fault);
    if (!s) return CommandStatus::Running;
    motion::Pose2 p = s->pose;
    if (const std::string device = DeviceArg(ctx, "device", env.Model()); !device.empty()) {
      // The point the straight-ahead beam hits, from where the scanner was
      // when it took the scan (its mount ahead of the reference point).
      auto scan = env.Hal().ReadScan();
      if (scan.faulty()) return Fail(ctx, FaultNote(scan));
      if (!scan.ok()) return CommandStatus::Running;
      const hal::LaserScan& sc = scan.value();
      const double r = sc.ranges[hal::LaserScan::kBeams / 2];
      if (!(r < sc.max_range))
        return Fail(ctx, Refusal(DiagId::RunLaserNoEcho, device, sc.max_range));
      p.x = sc.origin.x + r * std::cos(sc.origin.h);
      p.y = sc.origin.y + r * std::sin(sc.origin.h);
    }
    const std::string name = WordArg(ctx, "name");
    // `name` becomes a pose variable: gotoxy(name), turn(name), approach(name).
    ctx.SetVariablePose(name, {p.x, p.y, p.h});
    ctx.SetPose({p.x, p.y, p.h});
    return CommandStatus::Done;
  }
};

// createpath(name, x1, y1, x2, y2, ...)
class CreatePathCmd : public RobotCommand {
  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override {
    const std::vector<const ArgValue*> xs = ctx.ArgsFor("x"), ys = ctx.ArgsFor("y");
    std::vector<motion::Point2> pts;
    for (size_t i = 0; i < xs.size() && i < ys.size(); ++i)
      pts.push_back({xs[i]->number, ys[i]->number});
    for (const auto& p : pts) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y))
        return Fail(ctx, Refusal(DiagId::RunPathPointNotFinite));
    }
    double len = 0;
    for (size_t i = 1; i < pts.size(); ++i)
      len += motion::Distance(pts[i - 1].x, pts[i - 1].y, pts[i].x, pts[i].y);
    env.Paths().SetPath(WordArg(ctx, "name"), std::move(pts));
    ctx.SetDist(len);
    return CommandStatus::Done;
  }
};

// movemode(mode): the identifier's name and value. When the robot has
// acknowledged, the speed limit it publishes for the new mode (device
// `speed_limit`) caps the speed of the movements that follow.
class MoveModeCmd : public RequestCommand {
 public:
  using RequestCommand::RequestCommand;
  CommandStatus Step(CommandContext& ctx, RuntimeEnv& env) override {
    const CommandStatus s = RequestCommand::Step(ctx, env);
    if (s != CommandStatus::Done) return s;
    auto limit = env.Hal().ReadDevice("speed_limit");
    if (limit.ok() && std::isfinite(limit.value()) && limit.value() >= 0) {
      env.Settings().SetSpeedCap(std::min(limit.value(), env.Model().max_speed),
                                 NameArg(ctx, "mode"));
      if (std::abs(env.Settings().SetSpeedValue()) > env.Settings().SpeedCap()) {
        ctx.Note(Refusal(DiagId::RunSpeedLimited, env.Settings().SetSpeedValue(),
                         env.Settings().SpeedCap()));
      }
    }
    return s;
  }
};
hal::Request MoveModeRequest(CommandContext& ctx, RuntimeEnv&) {
  hal::Request r;
  r.kind = hal::RequestKind::MoveMode;
  r.name = NameArg(ctx, "mode");
  r.value = NumberArg(ctx, "mode").value_or(0);
  return r;
}

hal::Request LocModeRequest(CommandContext& ctx, RuntimeEnv&) {
  hal::Request r;
  r.kind = hal::RequestKind::LocMode;
  r.name = WordArg(ctx, "mode");
  return r;
}

hal::Request BodyPoseRequest(CommandContext& ctx, RuntimeEnv&) {
  hal::Request r;
  r.kind = hal::RequestKind::BodyPose;
  r.roll_deg = NumberArg(ctx, "r");
  r.pitch_deg = NumberArg(ctx, "p");
  r.clearance_m = NumberArg(ctx, "rc");
  return r;
}

// The registration: one row per command, id → factory (factories.h).
// clang-format off
constexpr CommandRow kRows[] = {
    {CommandId::MoveMode, MakeRequest<MoveModeRequest, MoveModeCmd>},
    {CommandId::LocMode, MakeRequest<LocModeRequest>},
    {CommandId::Speed, Make<SpeedCmd>},
    {CommandId::BodyPose, MakeRequest<BodyPoseRequest>},
    {CommandId::Locate, Make<LocateCmd>},
    {CommandId::AdvanceStop, Make<AdvanceStopCmd>},
    {CommandId::ObsAvoid, Make<ObsAvoidCmd>},
    {CommandId::Record, Make<RecordCmd>},
    {CommandId::Use, Make<UseCmd>},
    {CommandId::SavePos, Make<SavePosCmd>},
    {CommandId::CreatePath, Make<CreatePathCmd>},
};
// clang-format on

}  // namespace

std::span<const CommandRow> DefineCommands() {
  return kRows;
}

}  // namespace ilmr::runtime
