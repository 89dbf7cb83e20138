// Reading a command's evaluated arguments (vm/command.h ArgValue) by the
// catalog's parameter names (`NumberArg(ctx, "d")`, resolved against the
// form the call matched; see CommandContext::Arg): numbers, words (keywords,
// names, objects), flags, variables' poses and device names.
#pragma once

#include <cctype>
#include <optional>
#include <string>
#include <string_view>

#include "grammar/ascii.h"
#include "model/robot_model.h"
#include "runtime/pose2.h"
#include "vm/command.h"

namespace ilmr::runtime {

// The number given for `param`, or nullopt when it was not given.
inline std::optional<double> NumberArg(const CommandContext& ctx, std::string_view param) {
  const ArgValue* a = ctx.Arg(param);
  if (a == nullptr || a->kind != ArgValue::Kind::Number) return std::nullopt;
  return a->number;
}

// The word given for `param` (lowercase), or empty.
inline std::string WordArg(const CommandContext& ctx, std::string_view param) {
  const ArgValue* a = ctx.Arg(param);
  if (a == nullptr || a->kind != ArgValue::Kind::Word) return {};
  return AsciiLower(ctx.Word(*a));
}

// The name `param` was written as (lowercase): a word, or the model
// identifier a number was folded from (movemode(wheels)); empty when none.
inline std::string NameArg(const CommandContext& ctx, std::string_view param) {
  const ArgValue* a = ctx.Arg(param);
  return a == nullptr ? std::string() : AsciiLower(ctx.Name(*a));
}

// Whether the flag `param` was given (speed's `w`, gotoxy's `r`, `reverse`).
inline bool FlagArg(const CommandContext& ctx, std::string_view param) {
  return ctx.Arg(param) != nullptr;
}

// The variable given for `param`, or null.
inline const ArgValue* VariableArg(const CommandContext& ctx, std::string_view param) {
  const ArgValue* a = ctx.Arg(param);
  return a != nullptr && a->kind == ArgValue::Kind::Variable ? a : nullptr;
}

// A variable's pose (x, y, h in radians) when a command wrote one into it.
inline std::optional<motion::Pose2> PoseOf(const VarFields& v) {
  if (!v.has_pose) return std::nullopt;
  return motion::Pose2{v.Get(Field::X), v.Get(Field::Y), v.Get(Field::H)};
}

// The model's name of a device argument (by its id) or a word given for it, or empty.
inline std::string DeviceName(const CommandContext& ctx, const ArgValue& a,
                              const RobotModel& model) {
  if (a.kind == ArgValue::Kind::Device) {
    const DeviceSpec* d = model.FindDeviceById(a.device);
    return d != nullptr ? d->name : std::string();
  }
  if (a.kind == ArgValue::Kind::Word) return AsciiLower(ctx.Word(a));
  return {};
}

// The model's name of the device given for `param`, or empty.
inline std::string DeviceArg(const CommandContext& ctx, std::string_view param,
                             const RobotModel& model) {
  const ArgValue* a = ctx.Arg(param);
  return a == nullptr ? std::string() : DeviceName(ctx, *a, model);
}

}  // namespace ilmr::runtime
