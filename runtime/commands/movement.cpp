// The shared life of a movement command (see movement.h).
#include "runtime/commands/movement.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace ilmr::runtime {
namespace {
// Below this speed (m/s) the robot counts as standing for linking.
constexpr double kCuspSpeed = 0.01;
// Whether the wheel can steer from where the running movement ends onto the
// start of `next` without the heading running off (motion::kLinkHeadingError).
// The robot's curvature is the measured one: it is the wheel's that has to
// change (Follow starts a follower from the last commanded one, which the
// measured one lags, so that the controller steps on from its own command).
bool SteersOnto(const motion::Plan& next, RuntimeEnv& env) {
  const motion::RefPath& first = next.segments.front();
  if (first.empty()) return true;
  const double end = env.Drive().PathEndCurvature();
  const double now = env.LastOdometry() ? env.LastOdometry()->curvature : end;
  // The speed the next movement drives at, not only the braking one's now.
  const double v =
      std::max(std::abs(env.Hal().LastDrive().speed), std::abs(env.Settings().Speed()));
  return motion::LinkHeadingError(v, motion::LinkCurvatureStep(first, end, now),
                                  env.Model().curinc) <= motion::kLinkHeadingError;
}
}  // namespace

motion::PlanLimits PlannedMovement::Limits(const RuntimeEnv& env) const {
  return env.FollowerConfig().plan;
}

double PlannedMovement::RemainingPath() const {
  if (OpenEnded() || !follower_ || halted_) return kOpenEndedRemaining;
  // Before its first controller period the follower knows no progress yet.
  if (!stepped_) return follower_->plan().Length();
  return follower_->RemainingLength();
}

Pose PlannedMovement::FinalPose() const {
  return {goal_.x, goal_.y, goal_.h};
}

CommandStatus PlannedMovement::Fail(CommandContext& ctx, RuntimeEnv& env, const Error& why) {
  env.Drive().BeginStop();
  env.NoteControlEnded();
  env.Settings().MovementEnded();
  return ctx.Fail(why);
}

void PlannedMovement::Follow(motion::Plan plan, double initial_speed, RuntimeEnv& env) {
  motion::FollowerConfig cfg = env.FollowerConfig();
  cfg.open_ended = ExtendsAtEnd();
  goal_ = plan.goal;
  if (!plan.empty() && !plan.segments.back().empty()) {
    env.Drive().SetPathEndCurvature(plan.segments.back().points.back().curvature);
  }
  // A movement that continues a moving robot starts from the curvature last
  // commanded (the measured one lags it).
  follower_.emplace(std::move(plan), cfg, std::abs(initial_speed), env.Hal().LastDrive().curvature);
  follower_->SetSpeed(std::abs(env.Settings().Speed()));
  stepped_ = false;
  replanned_ = true;
  env.Drive().Take(this);
  next_control_ = env.Now();
}

CommandStatus PlannedMovement::Start(CommandContext& ctx) {
  RuntimeEnv* env = EnvOf(ctx);
  if (env == nullptr) {
    ctx.Note(Refusal(DiagId::RunNoRobot, "movement commands"));
    return CommandStatus::Failed;
  }
  auto rest = env->Drive().TakeRest();
  if (ctx.LinkedFrom() != nullptr && link_plan_) {
    motion::Plan plan = rest ? motion::LinkPlans(rest->first, *link_plan_) : *link_plan_;
    plan.goal = link_plan_->goal;
    if (auto d = env->Settings().TakeAdvanceStop()) plan = motion::AdvanceStop(plan, *d);
    start_odometer_ = env->LastOdometry() ? env->LastOdometry()->distance : -1;
    env->NotePlan(plan);
    Follow(std::move(plan), rest ? rest->second : 0, *env);
    return CommandStatus::Running;
  }
  SensorFault fault;
  auto s = env->ReadState(&fault);
  if (!fault.message.empty()) return Fail(ctx, *env, fault);
  if (!s) return CommandStatus::Running;  // no odometry yet: begin on a later tick
  return Begin(ctx, *env, *s);
}

CommandStatus PlannedMovement::Begin(CommandContext& ctx, RuntimeEnv& env,
                                     const motion::VehicleState& s) {
  if (Error held = env.HeldStill(); !held.message.empty()) return Fail(ctx, env, held);
  motion::Pose2 start = s.pose;
  if (env.Settings().UseGoalPos() && env.Settings().LastGoal()) start = *env.Settings().LastGoal();
  Result<motion::Plan> plan = MakePlan(start, ctx, env);
  if (!plan) return Fail(ctx, env, NoteWithId(DiagId::RunNoPath, plan.err()));
  if (auto d = env.Settings().TakeAdvanceStop()) *plan = motion::AdvanceStop(*plan, *d);
  start_odometer_ = env.LastOdometry() ? env.LastOdometry()->distance : 0;
  // Moving on from a halted predecessor keeps the speed it still has.
  int dir = plan->segments.empty() ? 1 : plan->segments.front().direction;
  double v0 = (s.speed * dir > 0) ? std::abs(s.speed) : 0.0;
  env.NotePlan(*plan);
  Follow(std::move(*plan), v0, env);
  return CommandStatus::Running;
}

CommandStatus PlannedMovement::Tick(CommandContext& ctx) {
  RuntimeEnv* env = EnvOf(ctx);
  if (env == nullptr || halted_ || suspended_) return CommandStatus::Running;
  if (!follower_) {
    SensorFault fault;
    auto s = env->ReadState(&fault);
    if (!fault.message.empty()) return Fail(ctx, *env, fault);
    if (s) return Begin(ctx, *env, *s);
    if (waiting_since_ < 0) waiting_since_ = env->Now();
    if (env->Now() - waiting_since_ >= env->Model().stall_timeout) {
      return Fail(
          ctx, *env,
          Refusal(DiagId::RunMovementStalled, fmt::format("{:.1f}", env->Now() - waiting_since_),
                  "a missing odometry reading"));
    }
    return CommandStatus::Running;
  }
  if (env->Now() + 1e-9 < next_control_) {
    // A protective reaction does not wait for the next controller step: a
    // sensor gone stale stops the robot in this tick (ControlStep fails or
    // holds the movement and begins the controlled stop).
    if (env->SensorFaultNow()) return ControlStep(ctx, *env);
    return CommandStatus::Running;
  }
  next_control_ = env->Now() + kControlPeriod;
  return ControlStep(ctx, *env);
}

void PlannedMovement::UpdateDistance(CommandContext& ctx, RuntimeEnv& env) {
  if (!env.LastOdometry()) return;
  if (start_odometer_ < 0) start_odometer_ = env.LastOdometry()->distance;
  travelled_ = env.LastOdometry()->distance - start_odometer_;
  ctx.SetDist(travelled_);
  ctx.SetValue(travelled_);
}

// Obstacle avoidance (RuntimeEnv::Subsume) may suppress this movement's
// output: while it drives around an obstacle or holds the robot the movement
// waits; when it hands back, the movement re-plans from where the robot
// stands back to the rest of its path.
bool PlannedMovement::Blocked(CommandContext& ctx, RuntimeEnv& env, const motion::VehicleState& s,
                              CommandStatus* status) {
  const RuntimeEnv::Subsumed g = env.Subsume(this, s, *follower_, std::exchange(replanned_, false));
  using Kind = RuntimeEnv::Subsumed::Kind;
  if (g.kind == Kind::Fail) {
    *status = Fail(ctx, env, g.note);
    return true;
  }
  if (!g.note.message.empty()) ctx.Note(g.note);
  if (g.kind == Kind::Held) return true;
  if (g.kind == Kind::Rejoin) {
    Result<motion::Plan> back =
        motion::RejoinPlan(s.pose, follower_->Rest(), SpeedSign(env), Limits(env));
    if (!back) {
      *status = Fail(ctx, env, NoteWithId(DiagId::RunNoPath, back.err()));
      return true;
    }
    env.NotePlan(*back);
    Follow(std::move(*back), s.speed, env);
  }
  return false;
}

CommandStatus PlannedMovement::ControlStep(CommandContext& ctx, RuntimeEnv& env) {
  SensorFault fault;
  auto s = env.ReadState(&fault);
  if (!fault.message.empty()) return Fail(ctx, env, fault);
  if (!s) return CommandStatus::Running;
  if (Error note = SensorFaultNote(env); !note.message.empty()) return Fail(ctx, env, note);
  if (Error held = env.HeldStill(); !held.message.empty()) return Fail(ctx, env, held);
  UpdateDistance(ctx, env);
  if (auto p = Replan(*s, ctx, env)) {
    env.NotePlan(*p);
    // A plan that begins the other way (turn(left|right) backing up) starts
    // from rest: the robot stops first.
    const int dir = p->segments.empty() ? 1 : p->segments.front().direction;
    Follow(std::move(*p), s->speed * dir > 0 ? s->speed : 0.0, env);
  }
  if (CommandStatus st = CommandStatus::Running; Blocked(ctx, env, *s, &st)) {
    if (st == CommandStatus::Running && ArrivedWhereHeld(*s, env)) return Finish(ctx, env, *s);
    return st;
  }
  if (!env.Drive().Owns(this)) env.Drive().Take(this);
  follower_->SetSpeed(std::abs(env.Settings().Speed()));
  const motion::MotionCommand cmd = follower_->Tick(*s);
  stepped_ = true;
  const motion::PathProgress& pr = follower_->progress();
  max_deviation_ = std::max(max_deviation_, pr.deviation);
  const auto& segs = follower_->plan().segments;
  if (follower_->segment() < segs.size()) {
    const motion::RefPath& seg = segs[follower_->segment()];
    env.NoteControl(seg, pr);
  }
  hal::Verdict v = env.Hal().Drive(cmd.speed, cmd.curvature);
  if (!v) return Fail(ctx, env, Error(v.id, v.reason));
  // The follower lost its path (or met non-finite input) and has stopped
  // the robot: the movement ends failed, never stands forever.
  if (follower_->status() == motion::FollowStatus::Failed) {
    return Fail(ctx, env, NoteWithId(DiagId::RunFollowFailed, follower_->failure()));
  }
  if (follower_->status() == motion::FollowStatus::Done) {
    // An open-ended movement (followwall, followtarget) stands and re-plans.
    if (OpenEnded()) return CommandStatus::Running;
    return Finish(ctx, env, *s);
  }
  return CommandStatus::Running;
}

CommandStatus PlannedMovement::Finish(CommandContext& ctx, RuntimeEnv& env,
                                      const motion::VehicleState& s) {
  ctx.SetPose({s.pose.x, s.pose.y, s.pose.h});
  env.NoteControlEnded();
  env.Settings().SetLastGoal(goal_);
  env.Drive().Release(this);
  env.Settings().MovementEnded();
  return CommandStatus::Done;
}

void PlannedMovement::Halt(CommandContext& ctx) {
  RuntimeEnv* env = EnvOf(ctx);
  halted_ = true;
  if (env == nullptr) return;
  if (env->Drive().Owns(this) || follower_) env->Drive().BeginStop();
  env->NoteControlEnded();
  if (env->LastOdometry()) {
    const hal::Pose& p = env->LastOdometry()->pose;
    ctx.SetPose({p.x, p.y, p.h});
  }
  env->Settings().MovementEnded();
}

void PlannedMovement::Suspend(CommandContext& ctx) {
  suspended_ = true;
  RuntimeEnv* env = EnvOf(ctx);
  if (env != nullptr && env->Drive().Owns(this)) env->Drive().BeginStop();
}

void PlannedMovement::Resume(CommandContext& ctx) {
  suspended_ = false;
  RuntimeEnv* env = EnvOf(ctx);
  if (env == nullptr || !follower_) return;
  const double v = env->LastOdometry() ? env->LastOdometry()->speed : 0;
  Follow(follower_->Rest(), v, *env);
}

bool PlannedMovement::HandOver(const MovementCommand& /*next*/, CommandContext& ctx) {
  RuntimeEnv* env = EnvOf(ctx);
  if (env == nullptr || !follower_ || !stepped_) return false;
  UpdateDistance(ctx, *env);
  ctx.SetPose({goal_.x, goal_.y, goal_.h});
  env->Drive().OfferRest(follower_->Rest(), env->Hal().LastDrive().speed);
  env->Settings().SetLastGoal(goal_);
  env->Drive().Release(this);
  env->Settings().MovementEnded();
  return true;
}

bool PlannedMovement::CanLinkFrom(const Handover& from, CommandContext& ctx) {
  RuntimeEnv* env = EnvOf(ctx);
  if (env == nullptr) return false;
  // A robot standing, or a change of direction (it stops there anyway): no
  // link, so this movement plans from where the robot is at rest, not from
  // the running one's goal (after Figure 56's reverse turns the two differ by
  // decimetres).
  const double v = env->Hal().LastDrive().speed;
  if (no_link_ || std::abs(v) <= kCuspSpeed) return false;
  const motion::Pose2 start{from.final_pose.x, from.final_pose.y, from.final_pose.h};
  Result<motion::Plan> plan = MakePlan(start, ctx, *env);
  if (!plan || plan->empty()) return false;
  // Decided once, when the running movement has link_distance left: asked
  // again on the way, the robot's curvature settles towards the path's and
  // a link is made later, nearer the junction, with less room to steer
  // (Figure 20's followpath linked onto the reverse turn 0.15 m before its
  // end, 8° off: 50 of 60 seeds completed, against 54 deciding once). A
  // refusal is the safe side when the arguments or the running path change
  // afterwards: the next movement starts from rest.
  if (v * plan->segments.front().direction < 0 || !SteersOnto(*plan, *env)) {
    no_link_ = true;
    return false;
  }
  link_plan_ = std::move(*plan);
  return true;
}

}  // namespace ilmr::runtime
