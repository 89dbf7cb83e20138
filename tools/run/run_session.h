// One simulated run of a task (what `ilmr-run` does, callable from tests):
// load the task (source, checked and lowered, or a verified .ilmrb image),
// the robot model and the world; build simulator → HAL → runtime env → VM
// with the runtime's commands; tick VM, env and simulator in lock-step on
// virtual time until the task ends, something fails (a collision, a failed
// command, a runtime error) or the time limit is reached; and collect what
// the summary, the report, the per-tick trace, the SVG plot and the event
// log need. Deterministic for a seed: nothing here reads a clock except the
// optional realtime pacer.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "hal/hal.h"

namespace ilmr::tools {

struct RunOptions {
  std::string task;
  std::string robot;  // empty: the task's `// robot:` comment, else moro
  std::string world;  // empty: the task's `// world:` comment, else open
  std::vector<std::string> skill_dirs;
  uint64_t seed = 1;
  double max_time = 600;  // s of virtual time
  bool realtime = false;
  std::string trace_csv, plot_svg, events_jsonl, report_json;
  // Progress lines on stderr: none, one per 10 sim-seconds, or in place (TTY).
  enum class Progress { None, Lines, InPlace } progress = Progress::None;
};

struct RunSummary {
  bool loaded = false;  // false: usage or input error (exit 2), see `error`
  std::string error;
  bool completed = false;
  std::string why;  // why not completed
  std::string robot, world;
  double sim_time = 0;
  double distance = 0;
  hal::Pose final_pose;  // world frame, true pose
  size_t collisions = 0;
  // From the reference path: of the true pose (the simulator's), and of the
  // estimated pose the controller steered by.
  double max_deviation = 0;
  double max_estimated_deviation = 0;
  size_t commands_started = 0, commands_ended = 0, commands_failed = 0;
  std::vector<std::string> notes;  // command notes, `line:col cmd: text`
  std::vector<std::string> unfired_guards;
  // A failed write of --trace, --events or --plot after the run (exit 2).
  std::string output_error;
};

// "cannot write `PATH`: REASON" (errno's text), the one message of a failed
// output file.
std::string CannotWrite(const std::string& path);

// `// world: NAME` in the leading comment lines of a task, or empty
// (tools::LeadingDirective).
std::string WorldComment(std::string_view text);

// Runs it; diagnostics of loading go to `err` as `file:line:col: …` lines.
RunSummary RunTask(const RunOptions& opts, std::ostream& err);

// The summary as printed at the end, and as the --report JSON.
std::string FormatSummary(const RunSummary& s);
std::string FormatReportJson(const RunSummary& s, const RunOptions& opts);

}  // namespace ilmr::tools
