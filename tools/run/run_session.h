// One run of a task (what `ilmr-run` does, callable from tests): load the
// task (source, checked and lowered, or a verified .ilmrb image), the robot
// model and the world; run it on the host's RobotStack (host/robot_stack.h)
// over the simulator on virtual time, or over a ROS 2 robot on the wall
// clock, until the task ends (completed or stalled), something fails (a
// failed command, a runtime error), the stack halts it (a contact, the
// e-stop, a protective stop) or the time limit is reached; then bring the
// robot to the host's controlled stop and collect, at rest, what the
// summary, the report, the per-tick trace, the SVG plot and the event log
// need. Deterministic for a seed on the simulator: nothing here reads a
// clock except the optional realtime pacer.
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hal/hal.h"
#include "host/command_failure.h"
#include "host/pacer.h"
#include "model/robot_model.h"
#include "simulator/simulator.h"

namespace ilmr::tools {

struct RunOptions {
  std::string task;
  std::string robot;  // empty: the task's `// robot:` comment, else moro
  std::string world;  // empty: the task's `// world:` comment, else open
  std::vector<std::string> skill_dirs;
  // --paths DIR: where `record(name)` keeps a path and `followpath(name)`
  // finds one kept by an earlier run (path_files.h); empty: `paths/` in the
  // first skill folder, else this run only (PathsFolder).
  std::string paths_dir;
  uint64_t seed = 1;
  double max_time = 600;  // s of virtual time
  bool realtime = false;
  // --rt: ask for SCHED_FIFO and locked memory (RequestRealtime) for a
  // real-time loop (--realtime, --live/--listen, --robot-bus ros2).
  bool rt = false;
  std::string trace_csv, plot_svg, events_jsonl, report_json;
  // Progress lines on stderr: none, one per 10 sim-seconds, or in place (TTY).
  enum class Progress { None, Lines, InPlace } progress = Progress::None;
  // The robot: the in-process simulator ("sim") or a ROS 2 robot over DDS
  // ("ros2", wall-clock time; docs/ROS2.md) with its KEY=VALUE options.
  std::string robot_bus = "sim";
  std::vector<std::string> ros2_options;
  // Faults the simulator injects (--fault KIND@T[:VALUE][,until=U], simulator/faults.h).
  std::vector<sim::Fault> faults;
  // --journal FILE: the run journal and crash record (journal.h, H-14).
  std::string journal;
  // A replay's inputs (replay.h): each file or folder as written into the
  // replay's private folder, and the path it had when it was recorded. The
  // events, notes, diagnostics, report and plot name the recorded path.
  std::vector<std::pair<std::string, std::string>> shown_paths;
};

// The folder recorded paths are kept in: --paths, else `paths/` in the
// first --skills folder, else empty (kept for this run only).
std::string PathsFolder(const RunOptions& opts);

// `text` with every path of opts.shown_paths as it was recorded.
std::string ShownPaths(const RunOptions& opts, std::string text);

struct RunSummary {
  bool loaded = false;  // false: usage or input error (exit 2), see `error`
  std::string error;
  bool completed = false;
  // The task's cursor waited for what nothing could do (Vm::Stalled).
  bool stalled = false;
  std::string why;               // why not completed
  std::optional<DiagId> why_id;  // its registry id, if it has one
  std::string robot, world;
  // The robot model's file (ModelWhere's, a bundled model's under
  // model/models/), and why it is degraded (empty when it is not): the
  // summary and the report flag a degraded model (BAD-INPUTS M-01…M-07).
  std::string model_file;
  bool model_degraded = false;
  std::vector<ModelReason> model_reasons;
  double model_max_speed = 0;
  double sim_time = 0;
  double distance = 0;
  hal::Pose final_pose;    // world frame, true pose, at rest (the run ends after a controlled stop)
  double final_speed = 0;  // m/s when the summary was taken (0 at rest)
  // Contacts of the robot's footprint with anything solid (walls, boxes, the
  // charger, targets, people), in order: collisions are those that began
  // while the robot moved; a contact while it stood (a person walking into
  // the parked robot) is listed and is no collision.
  size_t collisions = 0;
  std::vector<sim::SimEvent> contacts;
  // From the reference path: of the true pose (the simulator's), and of the
  // estimated pose the controller steered by.
  double max_deviation = 0;
  double max_estimated_deviation = 0;
  size_t commands_started = 0, commands_ended = 0, commands_failed = 0;
  // Every failed command, handled by the task (it reads the command's
  // variable: the run went on) or not (the run ended on it).
  std::vector<host::CommandFailure> failures;
  std::vector<std::string> notes;               // command notes, `line:col cmd: text`
  std::vector<std::optional<DiagId>> note_ids;  // each note's registry id, in order
  std::vector<std::string> unfired_guards;
  // What the simulator saw: its events (collisions, low battery, charging),
  // the boxes standing in the world at the end (centres, world frame) and
  // how many the robot carries.
  std::vector<sim::SimEvent> sim_events;
  std::vector<sim::Vec2> boxes;
  size_t boxes_carried = 0;
  // false on a real robot (--robot-bus ros2): distance and final pose are
  // the odometry's, and collisions are not known (absent from the report).
  bool has_truth = true;
  std::string robot_bus = "sim";
  // A failed write of --trace, --events or --plot after the run (exit 2).
  std::string output_error;
  // A real-time loop (--realtime, --robot-bus ros2): how late its ticks
  // started against their absolute deadlines; and what --rt obtained.
  std::optional<host::LatenessSummary> tick_lateness;
  std::string rt;
  // The Hal latched a protective stop (a drive or odometry fault): why and
  // when. The run then failed; nothing restarted the robot.
  std::string protective_stop;
  double protective_stop_t = 0;
};

// --rt: asks for SCHED_FIFO (priority 50) and locks memory (mlockall); says
// in one line what was granted and what was refused and why (e.g. "SCHED_FIFO
// not permitted (Operation not permitted): the normal scheduler").
std::string RequestRealtime();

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
