// What the fuzz targets share: the robot models and worlds they run on
// (loaded once), a bounded run of a verified Program through the product's
// stack (the host's RobotStack over the simulator, as ilmr-run runs it), and the
// oracle every run must satisfy. A broken property aborts, which libFuzzer
// reports as a crash with the input that caused it.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bytecode/program.h"
#include "grammar/diagnostics.h"
#include "hal/hal.h"
#include "host/robot_stack.h"
#include "host/sim_body.h"
#include "model/robot_model.h"
#include "runtime/commands/commands.h"
#include "simulator/simulator.h"
#include "simulator/world.h"
#include "vm/vm.h"

namespace ilmr::fuzz {

// A property of the toolchain failed: print it and abort (libFuzzer saves
// the input as crash-*).
[[noreturn]] inline void Violation(const std::string& what) {
  std::fprintf(stderr, "ilmr fuzz: property violated: %s\n", what.c_str());
  std::abort();
}

inline const RobotModel& Model(size_t which) {
  static const RobotModel* models = [] {
    static RobotModel m[3];
    const char* names[] = {"moro", "workpartner", "diffdrive"};
    for (int i = 0; i < 3; ++i) {
      SourceManager sm;
      DiagnosticEngine diags;
      m[i] = *LoadRobotModel(names[i], sm, diags);
    }
    return m;
  }();
  return models[which % 3];
}

inline const sim::World& World(size_t which) {
  static const sim::World* worlds = [] {
    static sim::World w[2];
    const char* names[] = {"office", "open"};
    for (int i = 0; i < 2; ++i) {
      SourceManager sm;
      DiagnosticEngine diags;
      w[i] = *sim::LoadWorld(names[i], sm, diags);
    }
    return w;
  }();
  return worlds[which % 2];
}

// Runs `p` for at most `ticks` VM ticks. The oracle: no drive command the
// HAL passes on is ever non-finite or beyond the model's speed and
// curvature limits, whatever the program.
inline void RunBounded(const Program& p, const RobotModel& model, const sim::World& world,
                       int ticks) {
  host::SimBody body(world, model, sim::SimConfig{.seed = 1});
  host::RobotStack stack(body, model);
  stack.Load(p);
  for (int i = 0; i < ticks && !stack.Machine().Finished(); ++i) {
    stack.Step();
    const hal::DriveCommand& d = stack.Hal().LastDrive();
    if (!std::isfinite(d.speed) || !std::isfinite(d.curvature))
      Violation("a non-finite drive command reached the HAL");
    if (std::abs(d.speed) > model.max_speed * (1 + 1e-9) + 1e-12)
      Violation("drive speed " + std::to_string(d.speed) + " beyond max_speed");
    if (std::abs(d.curvature) > model.max_curvature * (1 + 1e-9) + 1e-12)
      Violation("drive curvature " + std::to_string(d.curvature) + " beyond max_curvature");
  }
}

}  // namespace ilmr::fuzz
