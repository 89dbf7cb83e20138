// A command that ended failed, as a run's summary lists it (the host's
// EventLog finds them; tools/run's RunSummary and report show them).
#pragma once

#include <optional>
#include <string>

#include "grammar/diagnostics.h"

namespace ilmr::host {

// ILMR-NOTES "Failures": handled when the task reads the variable the
// command is bound to (a condition, a wait, a field, an argument), so the
// task goes on and decides; else the failure ends the run.
struct CommandFailure {
  std::string where;  // `line:col`; `file:line:col` in a skill's own file
  std::string command;
  std::string variable;      // the variable it is bound to, if any
  std::string note;          // the command's last note (why), if any
  std::optional<DiagId> id;  // the note's registry id
  bool handled = false;
  // It met a fault of the robot or a protective stop: never the task's to
  // handle (RobotFault in run_outputs.cpp).
  bool fault = false;
  bool ended_run = false;  // the first failure not handled: the run ended on it
};

}  // namespace ilmr::host
