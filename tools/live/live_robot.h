// The robot the live interpreter drives: the host's RobotStack on the
// simulator (the stack, tick and safety rules ilmr-run runs a file on) with
// a LiveSession feeding its VM, one tick at a time. It is the
// one place the REPL and the planner link act on: input (lines, tasks,
// stop / cont / break, refused while a `priority = highest` block runs),
// status, variables, and the VM's events, kept in a bounded history so a
// planner can subscribe from an earlier tick. No clock here: LiveHost paces
// Tick() to the wall clock.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hal/hal.h"
#include "host/robot_stack.h"
#include "simulator/simulator.h"
#include "tools/live/live_session.h"
#include "vm/trace.h"

namespace ilmr::live {

struct LiveOptions {
  std::string robot;  // empty: the --task file's `// robot:` comment, else moro
  std::string world;  // empty: the --task file's `// world:` comment, else open
  std::vector<std::string> skill_dirs;
  bool stdlib = true;
  uint64_t seed = 1;
  std::string task;                // --task FILE: loaded first (empty: none)
  std::vector<sim::Fault> faults;  // --fault: injected into the simulator
};

// A command that has not ended.
struct CommandInfo {
  uint32_t site = 0;
  std::string name;   // catalog name
  std::string var;    // bound variable, or empty
  std::string state;  // queued, running, suspended
  bool movement = false;
  bool holds_lock = false;
  uint64_t started_tick = 0;
};

struct VariableInfo {
  std::string name;
  double status = 0, ok = 0, x = 0, y = 0, h = 0, value = 0, dist = 0;
};

struct StatusInfo {
  uint64_t tick = 0;
  double time = 0;       // s of robot time since the session started
  hal::Pose pose;        // world frame, the simulator's true pose
  double speed = 0;      // m/s
  double cmd_v = 0;      // m/s, the speed the HAL last commanded the drive
  bool stopped = false;  // `stop` is in force
  bool accepts_input = true;
  std::optional<CommandInfo> movement;  // the one holding the movement lock
  size_t queued = 0;                    // movements waiting for the lock
  std::vector<CommandInfo> commands;    // every command not ended
  std::vector<VariableInfo> variables;
  std::string held;  // lines held for an open if/while/check
  size_t collisions = 0;
  // The latched protective stop (an e-stop, a drive or odometry fault): its
  // cause, and whether the e-stop is pressed now; empty when none.
  std::string protective_stop;
  bool estop_pressed = false;
};

// The answer to an outside control action (stop, cont, break).
struct ControlResult {
  bool done = false;
  std::string why;  // when refused
};

class LiveRobot : public TraceSink {
 public:
  using Listener = std::function<void(const Event&)>;

  // Loads model, skills, world and (if any) the task; nullptr after writing
  // the diagnostics to `err` and the reason to `error`.
  static std::unique_ptr<LiveRobot> Create(const LiveOptions& opts, std::ostream& err,
                                           std::string& error);
  ~LiveRobot() override;

  // One RobotStack::Step (host/robot_stack.h): a contact halts every task
  // (a protective break) once per contact, and so does a protective stop
  // the Hal latches (the e-stop, a drive or odometry fault, BAD-INPUTS
  // H-13): every task is halted, and the stop holds until Reset().
  void Tick();
  // The host's controlled stop (host::BringToRest), paced by `pacer` if given.
  host::RestResult BringToRest(host::Pacer* pacer, double max_wait);
  // The stack, for observers of its steps (the planner link).
  host::RobotStack& Stack();
  double Dt() const;
  double Now() const;
  uint64_t TickCount() const;

  // A line or a whole task; refused while a protective stop is latched.
  LineResult Feed(std::string_view line);
  LineResult Load(std::string_view text);
  ControlResult Stop();
  ControlResult Cont();
  ControlResult Break(const std::string& name);  // empty: everything
  // Lifts a latched protective stop: refused while the e-stop is still
  // pressed. Nothing resumes: the halted tasks stay halted; new input runs.
  ControlResult Reset();

  StatusInfo Status() const;
  std::vector<VariableInfo> Variables() const;
  // True when the robot stands still (|v| below 1 mm/s).
  bool AtRest() const;
  // No command runs or is queued (the REPL's end of scripted input waits for it).
  bool Idle() const;

  LiveSession& Session() { return *session_; }
  const SourceManager& Sources() const { return session_->Sources(); }

  // Events in order; every listener sees every event as it happens.
  int AddListener(Listener l);
  void RemoveListener(int id);
  // The kept events with tick >= `from_tick` (oldest first) and whether older
  // ones with such ticks were already dropped from the bounded history.
  std::vector<Event> EventsFrom(uint64_t from_tick, bool& truncated) const;
  void OnEvent(const Event& e) override;

 private:
  struct Parts;
  LiveRobot() = default;
  ControlResult Refused() const;
  std::optional<LineResult> RefusedWhileLatched() const;

  std::unique_ptr<Parts> parts_;
  LiveSession* session_ = nullptr;
  std::deque<Event> history_;
  uint64_t dropped_through_tick_ = 0;
  bool dropped_any_ = false;
  std::vector<std::pair<int, Listener>> listeners_;
  int next_listener_ = 1;
};

}  // namespace ilmr::live
