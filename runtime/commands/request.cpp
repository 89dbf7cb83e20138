// A HAL request and its acknowledgement as a command (see request.h).
#include "runtime/commands/request.h"

#include <fmt/format.h>

namespace ilmr::runtime {

CommandStatus RequestCommand::Begin(CommandContext& ctx, RuntimeEnv& env) {
  BuiltRequest b = build_(ctx, env);
  if (!b.refused.message.empty()) return Fail(ctx, b.refused);
  value_ = b.request.value;
  hal::Verdict v = env.Hal().Submit(b.request, &id_);
  if (!v) return Fail(ctx, Error(v.id, v.reason));
  return CommandStatus::Running;
}

CommandStatus RequestCommand::Step(CommandContext& ctx, RuntimeEnv& env) {
  auto ack = env.Hal().PollAck(id_);
  if (!ack) return CommandStatus::Running;
  if (!ack->ok) {
    // Never acknowledged: the device's fault, said as such; else the robot refused.
    return Fail(ctx, ack->why == DiagId::RunRequestTimeout
                         ? Error(ack->why, ack->reason)
                         : Refusal(DiagId::RunRequestRefused, ack->reason));
  }
  ctx.SetValue(value_);
  return CommandStatus::Done;
}

}  // namespace ilmr::runtime
