// A simulated run (see session.h).
#include "simulator/session.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "grammar/geometry.h"

namespace ilmr::sim {

Result<std::unique_ptr<SimSession>> SimSession::Open(std::string_view world,
                                                     const RobotModel& model, SessionOptions opts,
                                                     SourceManager& sm, DiagnosticEngine& diags) {
  std::optional<World> w = LoadWorld(world, sm, diags);
  if (!w) return Error{fmt::format("cannot load world `{}`", world)};
  std::unique_ptr<std::ostream> trace;
  if (!opts.trace_path.empty()) {
    auto f = std::make_unique<std::ofstream>(opts.trace_path, std::ios::binary);
    if (!*f) {
      diags.Emit(DiagId::CliIo, SourceRange{}, opts.trace_path, "cannot open for writing");
      return Error{fmt::format("cannot write trace `{}`", opts.trace_path)};
    }
    trace = std::move(f);
  }
  return std::make_unique<SimSession>(std::move(*w), model, std::move(opts), std::move(trace));
}

SimSession::SimSession(World world, const RobotModel& model, SessionOptions opts,
                       std::unique_ptr<std::ostream> trace)
    : model_(model),
      opts_(std::move(opts)),
      sim_(std::move(world), model_, opts_.sim),
      hal_(sim_, model_, opts_.hal),
      trace_file_(std::move(trace)) {
  if (!(opts_.tick > 0) || !std::isfinite(opts_.tick)) opts_.tick = 1.0 / limits::kTickHz;
  if (trace_file_) trace_.emplace(*trace_file_, opts_.trace_columns);
  if (opts_.realtime) pacer_.emplace(opts_.realtime_speedup);
  Record();
}

void SimSession::Record() {
  if (sim_.Now() + 1e-9 < next_record_) return;
  trajectory_.push_back({sim_.TruePose().x, sim_.TruePose().y});
  next_record_ = sim_.Now() + opts_.trajectory_interval;
}

void SimSession::Tick(std::span<const double> trace_extra) {
  sim_.Advance(opts_.tick);
  Record();
  if (trace_) {
    const VehicleState& t = sim_.Truth();
    trace_->Row(sim_.Now(), sim_.WorldToNav(t.pose), t.speed, t.curvature, trace_extra);
  }
  if (pacer_) pacer_->Pace(sim_.Now());
}

void SimSession::AddReference(std::span<const hal::Pose> path, std::string label) {
  Reference r{{}, std::move(label)};
  for (const hal::Pose& p : path) {
    const hal::Pose w = sim_.NavToWorld(p);
    r.world_points.push_back({w.x, w.y});
  }
  references_.push_back(std::move(r));
}

void SimSession::AddReference(std::span<const Vec2> path, std::string label) {
  std::vector<hal::Pose> poses;
  for (Vec2 p : path) poses.push_back({p.x, p.y, 0});
  AddReference(poses, std::move(label));
}

SvgPlot SimSession::Plot(std::string title) const {
  SvgPlot plot(std::move(title));
  plot.SetWorld(sim_.GetWorld());
  for (const Reference& r : references_) plot.AddReference(r.world_points, r.label);
  plot.AddTrajectory(trajectory_, "driven (true pose)");
  if (!trajectory_.empty()) plot.AddMarker(trajectory_.front(), "start", "#2ca02c");
  plot.AddMarker({sim_.TruePose().x, sim_.TruePose().y}, "end", "#1f77b4");
  for (const SimEvent& e : sim_.Events()) {
    if (e.kind == SimEvent::Kind::Collision) {
      plot.AddMarker({e.pose.x, e.pose.y}, fmt::format("collision {:.1f} s", e.t));
    }
  }
  return plot;
}

Result<size_t> SimSession::SavePlot(const std::string& path, std::string title) const {
  return Plot(std::move(title)).Save(path);
}

SessionSummary SimSession::Summary() const {
  SessionSummary s;
  s.sim_time_s = sim_.Now();
  s.distance_m = sim_.TrueDistance();
  s.final_world = sim_.TruePose();
  s.final_pose = sim_.WorldToNav(sim_.TruePose());
  s.collisions = sim_.CollisionCount();
  s.events = sim_.Events();
  return s;
}

std::string SimSession::StatusLine() const {
  const hal::Pose p = sim_.WorldToNav(sim_.TruePose());
  return fmt::format(
      "t={:.2f} s  x={:.2f} y={:.2f} h={:.1f}°  v={:.2f} m/s  c={:.3f} 1/m  {:.1f} V  {} "
      "collisions",
      sim_.Now(), p.x, p.y, Rad2Deg(p.h), sim_.Truth().speed, sim_.Truth().curvature,
      sim_.BatteryVoltage(), sim_.CollisionCount());
}

}  // namespace ilmr::sim
