// The one table of runtime command factories (see commands.h).
#include <array>
#include <vector>

#include "grammar/limits.h"
#include "runtime/commands/commands.h"
#include "runtime/commands/factories.h"

namespace ilmr::runtime {
namespace {

struct Row {
  CommandId id;
  Factory make;
};

constexpr Row kFactories[] = {
    {CommandId::MoveMode, MakeMoveMode},
    {CommandId::LocMode, MakeLocMode},
    {CommandId::Speed, MakeSpeed},
    {CommandId::BodyPose, MakeBodyPose},
    {CommandId::Locate, MakeLocate},
    {CommandId::AdvanceStop, MakeAdvanceStop},
    {CommandId::ObsAvoid, MakeObsAvoid},
    {CommandId::Record, MakeRecord},
    {CommandId::Use, MakeUse},
    {CommandId::SavePos, MakeSavePos},
    {CommandId::CreatePath, MakeCreatePath},
    {CommandId::Goahead, MakeGoahead},
    {CommandId::Turn, MakeTurn},
    {CommandId::FollowPath, MakeFollowPath},
    {CommandId::FollowWall, MakeFollowWall},
    {CommandId::FollowTarget, MakeFollowTarget},
    {CommandId::GotoXY, MakeGotoXY},
    {CommandId::GotoRelXY, MakeGotoRelXY},
    {CommandId::Approach, MakeApproach},
    {CommandId::Sensor, MakeSensor},
    {CommandId::FindTarget, MakeFindTarget},
    {CommandId::Actuator, MakeActuator},
    {CommandId::Manipulate, MakeManipulate},
    {CommandId::Init, MakeInit},
};

}  // namespace

void RegisterRuntimeCommands(CommandRegistry& registry) {
  for (const Row& r : kFactories) registry.Register(r.id, r.make);
}

std::span<const CommandId> VmHandledCommands() {
  // The catalog's vm_handled column, in catalog order.
  static const std::vector<CommandId> handled = [] {
    std::vector<CommandId> out;
    for (const CommandSpec& c : Catalog()) {
      if (c.vm_handled) out.push_back(c.id);
    }
    return out;
  }();
  return handled;
}

VmConfig VmConfigFor(const RobotModel& model, RuntimeEnv* env) {
  VmConfig c;
  c.tick_hz = limits::kTickHz;
  c.link_distance = model.link_distance;
  c.pose_tolerance = model.pose_tolerance;
  c.env = env;
  return c;
}

}  // namespace ilmr::runtime
