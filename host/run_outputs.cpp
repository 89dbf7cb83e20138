// The run's outputs as the host's observers (run_outputs.h).
#include "host/run_outputs.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <ostream>

#include "bytecode/reads.h"
#include "grammar/geometry.h"
#include "host/sim_body.h"
#include "simulator/svg.h"

namespace ilmr::host {

namespace {
// A command that failed on one of these met a fault of the robot (a
// sensor, the drive, the steering, a device, the e-stop) or a protective
// stop, not a task's problem: the run ends whatever the task reads
// (ILMR-NOTES "Failures": protective stops are not task failures).
bool RobotFault(const std::optional<DiagId>& id) {
  if (!id) return false;
  switch (*id) {
    case DiagId::RunSensorStale:
    case DiagId::RunSensorNonFinite:
    case DiagId::RunSensorOutOfRange:
    case DiagId::RunSensorStuck:
    case DiagId::RunSensorStuckStanding:
    case DiagId::RunSensorNeverValid:
    case DiagId::RunSensorNoReading:
    case DiagId::RunScanMissing:
    case DiagId::RunSteeringNotFollowing:
    case DiagId::RunDriveNotFollowing:
    case DiagId::RunOdometryJump:
    case DiagId::RunRequestTimeout:
    case DiagId::RunInitTimeout:
    case DiagId::RunProtectiveStop:
    case DiagId::RunFieldHeld:
    case DiagId::RunEStop:
      return true;
    default:
      return false;
  }
}
}  // namespace

EventLog::EventLog(const Program& p, std::ostream* jsonl) : prog_(p), out_(jsonl) {
  // Without --events only what the summary counts is built (issue 15:
  // an always-on trace halved a loop's speed).
  if (out_ == nullptr) {
    SetInterest(EventBit(EventKind::CommandStarted) | EventBit(EventKind::CommandEnded) |
                EventBit(EventKind::CommandNote) | EventBit(EventKind::RuntimeError) |
                EventBit(EventKind::GuardDropped) | EventBit(EventKind::GuardFired));
  }
}

void EventLog::OnEvent(const Event& e) {
  if (out_ != nullptr) *out_ << FormatEventJson(e, prog_.files) << '\n';
  switch (e.kind) {
    case EventKind::CommandStarted:
      ++started;
      break;
    case EventKind::CommandEnded:
      ++ended;
      if (e.outcome == Outcome::Failed) {
        ++failed;
        CommandFailure f;
        f.where = Where(e);
        // In a skill's own file: named, so the line is found.
        if (prog_.main_block < prog_.blocks.size() &&
            e.pos.file != prog_.blocks[prog_.main_block].pos.file &&
            e.pos.file < prog_.files.size())
          f.where =
              std::filesystem::path(prog_.files[e.pos.file]).filename().string() + ":" + f.where;
        f.command = e.subject;
        f.variable = e.var;
        if (!LastNote(e).empty()) {
          f.note = last_note_;
          f.id = last_note_id_;
        }
        f.fault = RobotFault(f.id);
        f.handled = !f.fault && Seen(e.site);
        if (!f.handled && first_failure.empty()) {
          first_failure = f.where + " `" + e.subject + "` failed" + LastNote(e);
          first_failure_id = f.id;
          f.ended_run = true;
        }
        failures.push_back(std::move(f));
      }
      break;
    case EventKind::CommandNote:
      notes.push_back(Where(e) + " " + e.subject + ": " + e.detail);
      last_note_subject_ = e.subject;
      last_note_ = e.detail;
      note_ids.push_back(e.id);
      last_note_id_ = e.id;
      break;
    case EventKind::RuntimeError:
      ++runtime_errors;
      if (first_failure.empty()) {
        first_failure = Where(e) + " runtime error: " + e.detail;
        first_failure_id = e.id;
      }
      break;
    case EventKind::GuardDropped:
      // Once per guard statement (a guard in a loop is dropped per
      // iteration), and only if it never fired in any of them: Figure 27's
      // `if(doors == 5)` is dropped in iterations 1-4 and fires in the fifth.
      if (std::find(unfired.begin(), unfired.end(), Where(e)) == unfired.end() &&
          std::find(fired_.begin(), fired_.end(), Where(e)) == fired_.end())
        unfired.push_back(Where(e));
      break;
    case EventKind::GuardFired:
      if (std::find(fired_.begin(), fired_.end(), Where(e)) == fired_.end()) {
        fired_.push_back(Where(e));
        std::erase(unfired, Where(e));
      }
      break;
    default:
      break;
  }
}

bool EventLog::Seen(uint32_t site) {
  if (site >= prog_.sites.size()) return false;
  // A live program grows: read again what its code reads now.
  if (read_code_ != prog_.code.size() || read_.size() != prog_.variables.size()) {
    read_ = VariablesRead(prog_);
    read_code_ = prog_.code.size();
  }
  const int32_t b = prog_.sites[site].binding;
  return b >= 0 && static_cast<size_t>(b) < read_.size() && read_[static_cast<size_t>(b)];
}

std::string EventLog::Where(const Event& e) {
  return fmt::format("{}:{}", e.pos.line, e.pos.col);
}

std::string EventLog::LastNote(const Event& e) const {
  return last_note_subject_ == e.subject && !last_note_.empty() ? ": " + last_note_ : "";
}

TickTrace::TickTrace(std::ostream& out)
    : writer_(out, {"ref_x", "ref_y", "ref_h", "deviation", "cmd_v", "cmd_c"}) {}

void TickTrace::OnStep(const RobotStack& stack) {
  const Body& body = stack.GetBody();
  const std::optional<BodyState> b = body.State();
  if (!b) return;
  const MotionRecorder::Sample& s = stack.Motion().Latest();
  const hal::DriveCommand& drive = stack.Hal().LastDrive();
  const double nan = std::nan("");
  double extra[6] = {nan, nan, nan, nan, drive.speed, drive.curvature};
  if (s.active) {
    const hal::Pose r = body.NavToWorld({s.ref.x, s.ref.y, s.ref.h});
    extra[0] = r.x;
    extra[1] = r.y;
    extra[2] = r.h * kDegPerRad;
    extra[3] = s.deviation;
  }
  writer_.Row(stack.Elapsed(), b->pose, b->speed, b->curvature, extra);
}

void DrivenPath::OnStep(const RobotStack& stack) {
  const std::optional<BodyState> b = stack.GetBody().State();
  if (!b || stack.Elapsed() + 1e-9 < next_) return;
  points_.push_back({b->pose.x, b->pose.y});
  next_ = stack.Elapsed() + kEvery;
}

void DrivenPath::Close(const RobotStack& stack) {
  if (const std::optional<BodyState> b = stack.GetBody().State())
    points_.push_back({b->pose.x, b->pose.y});
}

std::string WritePlot(const RobotStack& stack, const DrivenPath& driven, const sim::World* world,
                      const std::string& title, const std::string& path) {
  const Body& body = stack.GetBody();
  const auto* sim_body = dynamic_cast<const SimBody*>(&body);
  sim::SvgPlot plot(title);
  if (world != nullptr) plot.SetWorld(*world);
  if (sim_body != nullptr) plot.SetBoxesAtEnd(sim_body->Sim().GetWorld().boxes);
  bool first = true;
  for (const motion::Plan& plan : stack.Motion().Plans()) {
    for (const motion::RefPath& seg : plan.segments) {
      std::vector<sim::Vec2> pts;
      for (const motion::RefPoint& q : seg.points) {
        const hal::Pose p = body.NavToWorld({q.x, q.y, 0});
        pts.push_back({p.x, p.y});
      }
      plot.AddReference(std::move(pts), first ? "reference" : "");
      first = false;
    }
  }
  const std::vector<sim::Vec2>& pts = driven.Points();
  plot.AddTrajectory(pts, body.HasTruth() ? "driven" : "driven (odometry)");
  if (!pts.empty()) {
    plot.AddMarker(pts.front(), "start", "#2ca02c");
    plot.AddMarker(pts.back(), "end", "#1f77b4");
  }
  if (sim_body != nullptr) {
    for (const sim::SimEvent& e : sim_body->Sim().Events()) {
      if (e.IsContact())
        plot.AddMarker({e.pose.x, e.pose.y},
                       e.kind == sim::SimEvent::Kind::Collision ? "collision" : "contact");
    }
  }
  if (auto saved = plot.Save(path); !saved) return saved.error();
  return {};
}

}  // namespace ilmr::host
