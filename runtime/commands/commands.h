// The runtime's elementary commands behind the VM's command interface
// (vm/command.h): RegisterRuntimeCommands fills a factory for every catalog
// command the runtime implements — every command that is neither structural
// syntax (if, while, check, checkend) nor handled by the VM itself (wait,
// break, stop, cont, clear are lowered to opcodes). The commands reach the
// robot only through the RuntimeEnv's HAL; pass that env as VmConfig::env.
//
//   sim::Simulator sim(world, model, {.seed = 7});
//   hal::Hal hal(sim, model);
//   runtime::RuntimeEnv env(hal, model);
//   CommandRegistry reg;
//   runtime::RegisterRuntimeCommands(reg);
//   Vm vm(reg, {.tick_hz = limits::kTickHz, .link_distance = model.link_distance, .env = &env});
//   vm.Load(program);
//   while (!vm.Finished()) { vm.Tick(); env.Tick(); sim.Advance(vm.Dt()); }
#pragma once

#include <span>
#include <vector>

#include "grammar/command_catalog.h"
#include "runtime/commands/runtime_env.h"
#include "vm/command.h"
#include "vm/vm.h"

namespace ilmr::runtime {

void RegisterRuntimeCommands(CommandRegistry& registry);
// The ids of the factory rows RegisterRuntimeCommands registers, one per row
// (a test sees a command registered twice or not at all).
std::vector<CommandId> RuntimeCommandIds();

// The commands the VM runs itself (lowered to opcodes), so no factory.
std::span<const CommandId> VmHandledCommands();

// A VmConfig for a robot model: tick rate, link distance and pose tolerance
// from the model, and `env` as the commands' environment.
VmConfig VmConfigFor(const RobotModel& model, RuntimeEnv* env);

}  // namespace ilmr::runtime
