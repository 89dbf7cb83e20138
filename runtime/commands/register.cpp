// The runtime command factories into the registry: the tables of the four
// command files (factories.h), and the VM config for a robot model.
#include <vector>

#include "grammar/limits.h"
#include "runtime/commands/commands.h"
#include "runtime/commands/factories.h"

namespace ilmr::runtime {

namespace {

// The tables of the command files (factories.h).
constexpr std::span<const CommandRow> (*kTables[])() = {MovementCommands, FollowWallCommands,
                                                        DefineCommands, ActionCommands};

}  // namespace

std::vector<CommandId> RuntimeCommandIds() {
  std::vector<CommandId> ids;
  for (auto table : kTables) {
    for (const CommandRow& r : table()) ids.push_back(r.id);
  }
  return ids;
}

void RegisterRuntimeCommands(CommandRegistry& registry) {
  for (auto table : kTables) {
    for (const CommandRow& r : table()) registry.Register(r.id, r.make);
  }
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
