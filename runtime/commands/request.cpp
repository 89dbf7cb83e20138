// A HAL request and its acknowledgement as a command (see request.h).
#include "runtime/commands/request.h"

#include <fmt/format.h>

namespace ilmr::runtime {

CommandStatus RequestCommand::Start(CommandContext& ctx) {
  RuntimeEnv* env = EnvOf(ctx);
  if (env == nullptr) {
    ctx.Note(Refusal(DiagId::RunNoRobot, "robot commands"));
    return CommandStatus::Failed;
  }
  BuiltRequest b = build_(ctx, *env);
  if (!b.refused.empty()) {
    ctx.Note(std::move(b.refused));
    return CommandStatus::Failed;
  }
  value_ = b.request.value;
  hal::Verdict v = env->Hal().Submit(b.request, &id_);
  if (!v) {
    ctx.Note(RefusalNote(v.id, v.reason));
    return CommandStatus::Failed;
  }
  return CommandStatus::Running;
}

CommandStatus RequestCommand::Tick(CommandContext& ctx) {
  RuntimeEnv* env = EnvOf(ctx);
  if (env == nullptr) return CommandStatus::Failed;
  auto ack = env->Hal().PollAck(id_);
  if (!ack) return CommandStatus::Running;
  if (!ack->ok) {
    ctx.Note(Refusal(DiagId::RunRequestRefused, ack->reason));
    return CommandStatus::Failed;
  }
  ctx.SetValue(value_);
  return CommandStatus::Done;
}

}  // namespace ilmr::runtime
