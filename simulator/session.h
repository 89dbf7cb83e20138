// A simulated run in one object, for `ilmr-run` and the experiments: the
// world and robot, the Simulator, the Hal the runtime talks to, the per-tick
// trace, the driven trajectory and reference paths for the plot, the optional
// realtime pacer, and the summary numbers of the run.
//
//   auto s = sim::SimSession::Open("office", model, opts, sm, diags);
//   if (!s) { print s.error(); return 2; }
//   runtime.Attach((*s)->Hal());
//   while (!done && (*s)->Now() < max_time) { vm.Tick(); (*s)->Tick({ref_x, ref_y}); }
//   (*s)->SavePlot("out.svg", "task.ilmr");
#pragma once

#include <memory>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "grammar/limits.h"
#include "grammar/result.h"
#include "hal/hal.h"
#include "simulator/pacer.h"
#include "simulator/simulator.h"
#include "simulator/svg.h"
#include "simulator/trace.h"

namespace ilmr::sim {

struct SessionOptions {
  SimConfig sim;
  hal::HalConfig hal;
  double tick = 1.0 / limits::kTickHz;  // s of virtual time per Tick() (the command loop)
  bool realtime = false;
  double realtime_speedup = 1;
  std::string trace_path;                  // empty: no trace file
  std::vector<std::string> trace_columns;  // the caller's extra columns, e.g. ref_x, ref_y
  double trajectory_interval = 0.05;       // s between points of the plotted trajectory
};

struct SessionSummary {
  double sim_time_s = 0;
  double distance_m = 0;  // true distance driven
  hal::Pose final_pose;   // true pose in the task's (navigation) frame
  hal::Pose final_world;  // true pose in the world
  size_t collisions = 0;
  std::vector<SimEvent> events;
};

class SimSession {
 public:
  // Loads the world (bundled name or file) and opens the trace file. Errors
  // (unknown world, unwritable trace) are in `diags` and the Result.
  static Result<std::unique_ptr<SimSession>> Open(std::string_view world, const RobotModel& model,
                                                  SessionOptions opts, SourceManager& sm,
                                                  DiagnosticEngine& diags);
  // With a world already loaded; `trace` (may be null) receives the trace.
  SimSession(World world, const RobotModel& model, SessionOptions opts,
             std::unique_ptr<std::ostream> trace = nullptr);

  hal::Hal& Hal() { return hal_; }
  Simulator& Sim() { return sim_; }
  const Simulator& Sim() const { return sim_; }
  double Now() const { return sim_.Now(); }

  // Advances one tick; records the trajectory and one trace row (with the
  // caller's columns); paces to the wall clock when realtime.
  void Tick(std::span<const double> trace_extra = {});
  // A reference path in the task's (navigation) coordinates, for the plot.
  void AddReference(std::span<const hal::Pose> path, std::string label);
  void AddReference(std::span<const Vec2> path, std::string label);
  // The world, the references and the driven trajectory, with the start, the
  // end and every collision marked.
  SvgPlot Plot(std::string title) const;
  Result<size_t> SavePlot(const std::string& path, std::string title) const;

  // The true trajectory in world coordinates, one point per trajectory_interval.
  const std::vector<Vec2>& Trajectory() const { return trajectory_; }
  SessionSummary Summary() const;
  // One line for a progress display: virtual time, true pose (task frame),
  // speed, curvature, battery and collisions so far, e.g.
  // "t=12.30 s  x=1.20 y=-0.40 h=90.0°  v=0.30 m/s  c=0.600 1/m  26.1 V  0 collisions".
  std::string StatusLine() const;

 private:
  struct Reference {
    std::vector<Vec2> world_points;
    std::string label;
  };
  void Record();

  RobotModel model_;
  SessionOptions opts_;
  Simulator sim_;
  hal::Hal hal_;
  std::unique_ptr<std::ostream> trace_file_;
  std::optional<TraceWriter> trace_;
  std::optional<RealtimePacer> pacer_;
  std::vector<Vec2> trajectory_;
  std::vector<Reference> references_;
  double next_record_ = 0;
};

}  // namespace ilmr::sim
