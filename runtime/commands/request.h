// RequestCommand: a command that is one HAL request with an acknowledgement
// (movemode, locmode, bodypose, actuator, manipulate). Start builds the
// request and submits it through the HAL's checking layer — a refused one
// fails the command with the HAL's reason and diagnostic id — and every tick
// looks for the acknowledgement: ok ends it done, not ok failed with the
// robot's reason. Halt just stops waiting.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <type_traits>

#include "runtime/commands/robot_command.h"
#include "runtime/commands/runtime_env.h"

namespace ilmr::runtime {

// Builds the request from the arguments, or fails with a note (an empty
// name with kind Actuator and `refused` set).
struct BuiltRequest {
  hal::Request request;
  Error refused;  // a non-empty message: the note to fail with
};

class RequestCommand : public RobotCommand {
 public:
  using Builder = std::function<hal::Request(CommandContext&, RuntimeEnv&)>;
  using CheckedBuilder = std::function<BuiltRequest(CommandContext&, RuntimeEnv&)>;
  explicit RequestCommand(Builder b)
      : build_([b](CommandContext& c, RuntimeEnv& e) {
          return BuiltRequest{b(c, e), {}};
        }) {}
  explicit RequestCommand(CheckedBuilder b) : build_(std::move(b)) {}

  CommandStatus Begin(CommandContext& ctx, RuntimeEnv& env) override;
  CommandStatus Step(CommandContext& ctx, RuntimeEnv& env) override;

 private:
  CheckedBuilder build_;
  hal::RequestId id_ = 0;
  double value_ = 0;
};

// A factory (factories.h) of a T (RequestCommand or a subclass) that builds
// its request with kBuild: `MakeRequest<LocModeRequest>`.
template <auto kBuild, class T = RequestCommand>
std::unique_ptr<Command> MakeRequest(const CallSite&) {
  using Built = std::invoke_result_t<decltype(kBuild), CommandContext&, RuntimeEnv&>;
  if constexpr (std::is_same_v<Built, BuiltRequest>) {
    return std::make_unique<T>(RequestCommand::CheckedBuilder(kBuild));
  } else {
    return std::make_unique<T>(RequestCommand::Builder(kBuild));
  }
}

}  // namespace ilmr::runtime
