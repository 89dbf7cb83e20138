// The outputs of a run on the host's RobotStack, as observers the host
// owns, the same for the simulator and a ROS 2 robot: the VM's event log
// (the summary's counts and first failure, and --events' JSON lines), the
// per-tick trace (--trace), the driven path, and the SVG plot (--plot) of
// the world, the reference paths and the driven path. Figures are in the
// frame of the body's state (the simulator's world; a robot's odometry).
#pragma once

#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bytecode/program.h"
#include "host/command_failure.h"
#include "host/robot_stack.h"
#include "simulator/geometry.h"
#include "simulator/trace.h"
#include "simulator/world.h"
#include "vm/trace.h"

namespace ilmr::host {

// Counts what the summary needs and writes the JSON lines of --events.
class EventLog : public TraceSink {
 public:
  // `jsonl` may be null: then only what the summary counts is built.
  EventLog(const Program& p, std::ostream* jsonl);
  void OnEvent(const Event& e) override;

  size_t started = 0, ended = 0, failed = 0, runtime_errors = 0;
  // `line:col `cmd` failed: note` of the first failure the task did not
  // handle (a failed command whose outcome it cannot read, a runtime error):
  // the run ends on it.
  std::string first_failure;
  std::optional<DiagId> first_failure_id;       // its registry id, if it has one
  std::vector<CommandFailure> failures;         // every failed command, in order
  std::vector<std::string> notes;               // `line:col cmd: text`
  std::vector<std::optional<DiagId>> note_ids;  // each note's registry id
  std::vector<std::string> unfired;             // `line:col` of guards that never fired

 private:
  static std::string Where(const Event& e);
  std::string LastNote(const Event& e) const;
  // Whether the task reads the variable call site `site` is bound to.
  bool Seen(uint32_t site);
  const Program& prog_;
  std::vector<bool> read_;  // VariablesRead(prog_), for the code it had
  size_t read_code_ = SIZE_MAX;
  std::ostream* out_;
  std::string last_note_subject_, last_note_;
  std::optional<DiagId> last_note_id_;
  std::vector<std::string> fired_;  // guard statements that fired at least once
};

// One CSV row per step: t, the body's pose, speed and curvature, then the
// running movement's reference point and deviation and the HAL's last
// drive command (ref_x, ref_y, ref_h, deviation, cmd_v, cmd_c).
class TickTrace : public StepObserver {
 public:
  explicit TickTrace(std::ostream& out);
  void OnStep(const RobotStack& stack) override;

 private:
  sim::TraceWriter writer_;
};

// The driven path: a point of the body's pose every kEvery s.
class DrivenPath : public StepObserver {
 public:
  static constexpr double kEvery = 0.1;  // s between plotted points
  void OnStep(const RobotStack& stack) override;
  // The pose at the end (after the controlled stop).
  void Close(const RobotStack& stack);
  const std::vector<sim::Vec2>& Points() const { return points_; }

 private:
  std::vector<sim::Vec2> points_;
  double next_ = 0;
};

// The plot of a run: `world` (null on a robot: no map), the boxes where
// they stand at the end, every plan the movements followed, the driven path
// with its start and end, and the simulator's collisions. Empty, or why
// the file could not be written.
std::string WritePlot(const RobotStack& stack, const DrivenPath& driven, const sim::World* world,
                      const std::string& title, const std::string& path);

}  // namespace ilmr::host
