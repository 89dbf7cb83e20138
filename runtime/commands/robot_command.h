// RobotCommand: what the define, action and request commands share. Every
// call resolves the runtime environment (without one — a VM with no robot —
// Start fails with RunNoRobot); Begin runs once when the command starts
// (by default the first Step), Step every tick after; started_ is the time
// it started. A subclass says only what it does.
#pragma once

#include <string>
#include <utility>

#include "runtime/commands/runtime_env.h"

namespace ilmr::runtime {

class RobotCommand : public Command {
 public:
  CommandStatus Start(CommandContext& ctx) override {
    RuntimeEnv* env = EnvOf(ctx);
    if (env == nullptr) return Fail(ctx, Refusal(DiagId::RunNoRobot, "robot commands"));
    started_ = env->Now();
    return Begin(ctx, *env);
  }
  CommandStatus Tick(CommandContext& ctx) override {
    RuntimeEnv* env = EnvOf(ctx);
    return env == nullptr ? CommandStatus::Failed : Step(ctx, *env);
  }
  void Halt(CommandContext&) override {}

 protected:
  virtual CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) { return Step(ctx, env); }
  // Commands that wait for something (a reading, an acknowledgement) go on here.
  virtual CommandStatus Step(CommandContext&, RuntimeEnv&) { return CommandStatus::Done; }
  static CommandStatus Fail(CommandContext& ctx, const Error& why) { return ctx.Fail(why); }
  double started_ = 0;
};

}  // namespace ilmr::runtime
