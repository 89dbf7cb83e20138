// A task running on the simulator through the product's stack: source text
// compiled (parse, check, lower) and run on the host's RobotStack over a
// SimBody, one RobotStack::Step per tick on virtual time (what ilmr-run
// runs). Records the true speed per tick and the VM's events so tests can
// assert what happened.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "bytecode/compile.h"
#include "host/robot_stack.h"
#include "host/sim_body.h"
#include "runtime/commands/commands.h"
#include "simulator/simulator.h"
#include "simulator/world.h"
#include "vm/trace.h"
#include "vm/vm.h"

namespace ilmr::test {

inline RobotModel Robot(const std::string& name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto m = LoadRobotModel(name, sm, diags);
  return m ? *m : DefaultRobotModel();
}

inline sim::World World(const std::string& name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto w = sim::LoadWorld(name, sm, diags);
  return w ? *w : sim::World{};
}

struct Rig {
  RobotModel model;
  Program program;
  std::unique_ptr<host::SimBody> body;
  std::unique_ptr<host::RobotStack> stack;
  // Views into the stack (valid until the next Rebuild).
  sim::Simulator* sim = nullptr;
  hal::Hal* hal = nullptr;
  runtime::RuntimeEnv* env = nullptr;
  Vm* vm = nullptr;
  TraceRecorder trace;
  std::vector<double> speeds;     // true speed after each tick
  std::vector<double> commanded;  // the HAL's drive speed after each tick

  explicit Rig(const std::string& source, const std::string& robot = "moro",
               const std::string& world = "open", uint64_t seed = 1,
               std::vector<std::string> skill_dirs = {}) {
    model = Robot(robot);
    SourceManager sm;
    DiagnosticEngine diags;
    CompileOptions opts;
    opts.robot = robot;
    opts.skill_dirs = std::move(skill_dirs);
    auto p = CompileSource(sm.Add("task.ilmr", source), opts, sm, diags);
    for (const auto& d : diags.All()) ADD_FAILURE() << FormatText(sm, d);
    if (p) program = *p;
    Rebuild(std::make_unique<sim::Simulator>(World(world), model, sim::SimConfig{.seed = seed}));
  }
  // A new stack (on `model` as it is now) over `simulator`: another world or
  // seed, or a test's own Simulator subclass.
  void Rebuild(std::unique_ptr<sim::Simulator> simulator) {
    stack.reset();
    body = std::make_unique<host::SimBody>(std::move(simulator));
    stack = std::make_unique<host::RobotStack>(*body, model);
    sim = &body->Sim();
    hal = &stack->Hal();
    env = &stack->Env();
    vm = &stack->Machine();
    vm->SetTrace(&trace);
  }
  CommandRegistry& Registry() { return stack->Registry(); }
  const host::MotionRecorder& Motion() const { return stack->Motion(); }

  void Step() {
    stack->Step();
    speeds.push_back(sim->Truth().speed);
    commanded.push_back(hal->LastDrive().speed);
  }
  // The commanded speed never changes by more than max_accel per controller
  // period and ends at zero; the robot itself stops.
  void ExpectControlledStop() const {
    EXPECT_LT(std::abs(speeds.back()), 1e-3);
    EXPECT_EQ(commanded.back(), 0.0);
    const double step = model.max_accel * runtime::kControlPeriod * 1.001 + 1e-9;
    for (size_t i = 1; i < commanded.size(); ++i) {
      ASSERT_LE(std::abs(commanded[i] - commanded[i - 1]), step) << "tick " << i;
    }
  }
  // Runs until the task ends or `max_time` virtual seconds; whether it ended.
  bool Run(double max_time = 120) {
    if (vm->TickCount() == 0) vm->Load(program);
    while (!vm->Finished() && sim->Now() < max_time) Step();
    return vm->Finished();
  }
  const VarFields& Var(const std::string& name) const {
    auto i = vm->FindVariable(name);
    EXPECT_TRUE(i.has_value()) << "no variable " << name;
    return vm->Variable(i.value_or(0));
  }
  Outcome Ok(const std::string& name) const { return Var(name).Ok(); }
  hal::Pose Truth() const { return sim->TruePose(); }
  std::string Notes() const {
    std::string out;
    for (const Event& e : trace.Events()) {
      if (e.kind == EventKind::CommandNote) out += e.subject + ": " + e.detail + "\n";
    }
    return out;
  }
  int Count(EventKind k) const {
    return static_cast<int>(std::count_if(trace.Events().begin(), trace.Events().end(),
                                          [k](const Event& e) { return e.kind == k; }));
  }
  // The ticks of the events of kind `k`.
  std::vector<uint64_t> Ticks(EventKind k) const {
    std::vector<uint64_t> out;
    for (const Event& e : trace.Events()) {
      if (e.kind == k) out.push_back(e.tick);
    }
    return out;
  }
};

}  // namespace ilmr::test
