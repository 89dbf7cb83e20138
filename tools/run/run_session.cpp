// A simulated run of one task (see run_session.h): loading, the lock-step
// loop, and the outputs (trace, plot, events, report).
#include "tools/run/run_session.h"

#include <fmt/format.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <ostream>
#include <thread>

#include "bytecode/compile.h"
#include "bytecode/lower.h"
#include "bytecode/verify.h"
#include "frontend/lexer_directive.h"
#include "grammar/geometry.h"
#include "hal/robot_model.h"
#include "hal/ros2/ros2_backend.h"
#include "runtime/commands/commands.h"
#include "simulator/pacer.h"
#include "simulator/simulator.h"
#include "simulator/svg.h"
#include "simulator/trace.h"
#include "simulator/world.h"
#include "tools/ilmrc_driver.h"
#include "tools/run/journal.h"
#include "vm/trace.h"
#include "vm/vm.h"

namespace ilmr::tools {
namespace {

constexpr double kProgressEvery = 10.0;   // sim-seconds between progress lines (not a TTY)
constexpr double kProgressInPlace = 0.5;  // sim-seconds between in-place updates (TTY)
constexpr double kTrajectoryEvery = 0.1;  // s between plotted trajectory points
// The run ends with the robot at rest: below this speed (m/s), after the
// controlled stop, it stands; the stop is given at most kMaxSettle s.
constexpr double kAtRest = 1e-3;
constexpr double kMaxSettle = 30.0;

}  // namespace

std::string CannotWrite(const std::string& path) {
  return fmt::format("cannot write `{}`: {}", path,
                     errno != 0 ? std::strerror(errno) : "write failed");
}

namespace {

// Why a tick threw (BAD-INPUTS T-11): the loop catches whatever leaves a
// tick, brings the robot to its controlled stop first, and only then
// formats this, so a run that ran out of memory still stops the robot.
std::string AbortCause(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::bad_alloc&) {
    return "out of memory";
  } catch (const std::exception& x) {
    return fmt::format("internal error: {}", x.what());
  } catch (...) {
    return "internal error";
  }
}

// A run that ended in a protective stop: its cause with the stop's id
// (RunEStop for the emergency stop, else RunProtectiveStop).
std::string ProtectiveStopWhy(const hal::Hal& hal) {
  const DiagId id = hal.InEStop() ? DiagId::RunEStop : DiagId::RunProtectiveStop;
  return fmt::format("{} [{}]", hal.ProtectiveStopCause()->message, Info(id).name);
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// Counts what the summary needs and writes the JSON lines of --events.
class EventSink : public TraceSink {
 public:
  EventSink(const Program& p, std::ostream* jsonl) : prog_(p), out_(jsonl) {
    // Without --events only what the summary counts is built (issue 15:
    // an always-on trace halved a loop's speed).
    if (out_ == nullptr) {
      SetInterest(EventBit(EventKind::CommandStarted) | EventBit(EventKind::CommandEnded) |
                  EventBit(EventKind::CommandNote) | EventBit(EventKind::RuntimeError) |
                  EventBit(EventKind::GuardDropped) | EventBit(EventKind::GuardFired));
    }
  }
  void OnEvent(const Event& e) override {
    if (out_ != nullptr) *out_ << FormatEventJson(e, prog_.files) << '\n';
    switch (e.kind) {
      case EventKind::CommandStarted:
        ++started;
        break;
      case EventKind::CommandEnded:
        ++ended;
        if (e.outcome == Outcome::Failed) {
          ++failed;
          if (first_failure.empty())
            first_failure = Where(e) + " `" + e.subject + "` failed" + LastNote(e);
        }
        break;
      case EventKind::CommandNote:
        notes.push_back(Where(e) + " " + e.subject + ": " + e.detail);
        last_note_subject_ = e.subject;
        last_note_ = e.detail;
        break;
      case EventKind::RuntimeError:
        ++runtime_errors;
        if (first_failure.empty()) first_failure = Where(e) + " runtime error: " + e.detail;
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
  size_t started = 0, ended = 0, failed = 0, runtime_errors = 0;
  std::string first_failure;
  std::vector<std::string> notes, unfired;

 private:
  static std::string Where(const Event& e) { return fmt::format("{}:{}", e.pos.line, e.pos.col); }
  std::string LastNote(const Event& e) const {
    return last_note_subject_ == e.subject && !last_note_.empty() ? ": " + last_note_ : "";
  }
  const Program& prog_;
  std::ostream* out_;
  std::string last_note_subject_, last_note_;
  std::vector<std::string> fired_;  // guard statements that fired at least once
};

struct Loaded {
  Program program;
  RobotModel model;
  sim::World world;
  // The task's sources, for diagnostics about it after loading (WorldNoCharger).
  SourceManager sources;
  RunJournal* journal = nullptr;  // --journal: told where the run is, about once a second
};

// The task as a Program with its robot model; false after printing why.
bool LoadTask(const RunOptions& opts, Loaded& out, std::string& world_name, std::ostream& err,
              std::string& error) {
  SourceManager& sm = out.sources;
  DiagnosticEngine diags;
  auto print = [&] {
    for (const auto& d : diags.All()) err << FormatText(sm, d) << '\n';
  };
  if (EndsWith(opts.task, ".ilmrb")) {
    const FileId image = sm.Add(opts.task, "");
    auto p = ReadImageFile(opts.task);
    if (!p) {
      error = p.error();
      diags.Emit(DiagId::ImageInvalid, {image, 0, 0}, p.error());
      print();
      return false;
    }
    out.program = std::move(*p);
    auto m =
        LoadRobotModel(opts.robot.empty() ? std::string(kDefaultRobot) : opts.robot, sm, diags);
    if (m && out.program.model_fingerprint != 0 &&
        out.program.model_fingerprint != m->Fingerprint()) {
      diags.Emit(DiagId::ImageModelMismatch, {image, 0, 0}, out.program.model_fingerprint,
                 m->Fingerprint());
    }
    print();
    if (!m) return error = "unknown robot", false;
    out.model = *m;
    return true;
  }
  DriverOptions dopts;
  dopts.robot = opts.robot;
  dopts.skill_dirs = opts.skill_dirs;
  auto task = CompileTaskFile(opts.task, dopts, Stage::Program, sm, diags);
  print();
  using F = CompiledTask::Failure;
  if (task->failure == F::Io || task->failure == F::Robot)
    return error = "cannot load the task or its robot", false;
  if (task->failure == F::Errors)
    return error = fmt::format("{} error(s) in the task", diags.ErrorCount()), false;
  if (!task->ok()) return error = task->error, false;
  out.model = task->setup->model;
  out.program = std::move(*task->program);
  if (world_name.empty()) world_name = WorldComment(sm.File(task->source.file).Text());
  return true;
}

sim::Vec2 ToWorld(const sim::Simulator& sim, double x, double y) {
  const hal::Pose p = sim.NavToWorld({x, y, 0});
  return {p.x, p.y};
}

// SIGINT and SIGTERM while a run goes (on the simulator and on a robot): the
// run ends with a controlled stop and writes its outputs (and its journal's
// end); a second signal on a robot cuts the stop ramp short.
std::atomic<int> g_bus_signal{0}, g_bus_signals{0};
extern "C" void OnBusSignal(int sig) {
  g_bus_signal = sig;
  ++g_bus_signals;
}

std::string Interrupted(int sig) {
  return fmt::format("interrupted by {}; the robot was stopped",
                     sig == SIGINT ? "SIGINT" : "SIGTERM");
}

// Everything that runs: simulator, HAL, runtime, VM, and what is recorded.
class Session {
 public:
  ~Session() {
    // The VM may end what still runs when destroyed: nothing to trace then.
    if (vm_) vm_->SetTrace(nullptr);
  }
  Session(const RunOptions& o, Loaded& l)
      : opts_(o),
        loaded_(l),
        sim_(l.world, l.model, {.seed = o.seed}),
        hal_(sim_, l.model),
        env_(hal_, l.model) {
    env_.SetTruthProbe([this]() -> std::optional<motion::Pose2> {
      const hal::Pose p = sim_.WorldToNav(sim_.TruePose());
      return motion::Pose2{p.x, p.y, p.h};
    });
    runtime::RegisterRuntimeCommands(registry_);
    vm_ = std::make_unique<Vm>(registry_, runtime::VmConfigFor(l.model, &env_));
    for (const sim::Fault& f : o.faults) sim_.InjectFault(f);
  }

  RunSummary Run(std::ostream& err);

 private:
  // Opens --events and --trace before anything runs; an error names the file.
  std::string OpenOutputs();
  // Flushes and closes them; the first failed write, or empty.
  std::string CloseOutputs();
  void TraceRow();
  void Progress(std::ostream& err, bool final);
  std::string Active() const;
  std::string WritePlot();
  void Step();
  void SettleAtRest(std::ostream& err, sim::RealtimePacer* pacer);

  const RunOptions& opts_;
  Loaded& loaded_;
  sim::Simulator sim_;
  hal::Hal hal_;
  runtime::RuntimeEnv env_;
  CommandRegistry registry_;
  std::unique_ptr<Vm> vm_;
  std::unique_ptr<std::ofstream> events_file_, trace_file_;
  std::unique_ptr<EventSink> sink_;
  std::unique_ptr<sim::TraceWriter> trace_;
  std::vector<sim::Vec2> driven_;
  double next_traj_ = 0, next_progress_ = 0;
  bool settled_ = false;
};

std::string Session::OpenOutputs() {
  sink_ = std::make_unique<EventSink>(loaded_.program, nullptr);
  if (!opts_.events_jsonl.empty()) {
    errno = 0;
    events_file_ = std::make_unique<std::ofstream>(opts_.events_jsonl);
    if (!*events_file_) return CannotWrite(opts_.events_jsonl);
    sink_ = std::make_unique<EventSink>(loaded_.program, events_file_.get());
  }
  vm_->SetTrace(sink_.get());
  if (!opts_.trace_csv.empty()) {
    errno = 0;
    trace_file_ = std::make_unique<std::ofstream>(opts_.trace_csv);
    if (!*trace_file_) return CannotWrite(opts_.trace_csv);
    trace_ = std::make_unique<sim::TraceWriter>(
        *trace_file_,
        std::vector<std::string>{"ref_x", "ref_y", "ref_h", "deviation", "cmd_v", "cmd_c"});
  }
  return {};
}

void Session::TraceRow() {
  if (!trace_) return;
  const auto& truth = sim_.Truth();
  const auto& s = env_.Sample();
  const double nan = std::nan("");
  double extra[6] = {nan, nan, nan, nan, hal_.LastDrive().speed, hal_.LastDrive().curvature};
  if (s.active) {
    const hal::Pose r = sim_.NavToWorld({s.ref.x, s.ref.y, s.ref.h});
    extra[0] = r.x;
    extra[1] = r.y;
    extra[2] = r.h * kDegPerRad;
    extra[3] = s.deviation;
  }
  trace_->Row(sim_.Now(), truth.pose, truth.speed, truth.curvature, extra);
}

std::string Session::Active() const {
  return fmt::format("{} active, {} queued", vm_->ActiveCommands(), vm_->QueuedMovements());
}

void Session::Progress(std::ostream& err, bool final) {
  using P = RunOptions::Progress;
  if (opts_.progress == P::None) return;
  const double every = opts_.progress == P::InPlace ? kProgressInPlace : kProgressEvery;
  if (!final && sim_.Now() + 1e-9 < next_progress_) return;
  next_progress_ = sim_.Now() + every;
  const hal::Pose p = sim_.TruePose();
  std::string line =
      fmt::format("t={:7.1f}s  x={:7.2f} y={:7.2f} h={:7.1f}°  v={:5.2f}  {}", sim_.Now(), p.x, p.y,
                  p.h * kDegPerRad, sim_.Truth().speed, Active());
  if (opts_.progress == P::InPlace) {
    err << '\r' << line << "\x1b[K" << (final ? "\n" : "") << std::flush;
  } else if (!final) {
    err << line << '\n';
  }
}

std::string Session::WritePlot() {
  if (opts_.plot_svg.empty()) return {};
  sim::SvgPlot plot(
      fmt::format("{} — {} in {}", opts_.task, loaded_.model.name, loaded_.world.name));
  plot.SetWorld(loaded_.world);
  plot.SetBoxesAtEnd(sim_.GetWorld().boxes);
  bool first = true;
  for (const motion::Plan& plan : env_.Plans()) {
    for (const motion::RefPath& seg : plan.segments) {
      std::vector<sim::Vec2> pts;
      for (const motion::RefPoint& q : seg.points) pts.push_back(ToWorld(sim_, q.x, q.y));
      plot.AddReference(std::move(pts), first ? "reference" : "");
      first = false;
    }
  }
  plot.AddTrajectory(driven_, "driven");
  if (!driven_.empty()) {
    plot.AddMarker(driven_.front(), "start", "#2ca02c");
    plot.AddMarker(driven_.back(), "end", "#1f77b4");
  }
  for (const sim::SimEvent& e : sim_.Events()) {
    if (e.kind == sim::SimEvent::Kind::Collision) plot.AddMarker({e.pose.x, e.pose.y}, "collision");
  }
  if (auto saved = plot.Save(opts_.plot_svg); !saved) return saved.error();
  return {};
}

std::string Session::CloseOutputs() {
  std::string error;
  for (auto [file, path] : {std::pair{trace_file_.get(), &opts_.trace_csv},
                            std::pair{events_file_.get(), &opts_.events_jsonl}}) {
    if (file == nullptr) continue;
    errno = 0;
    file->close();
    if (!*file && error.empty()) error = CannotWrite(*path);
  }
  return error;
}

// One tick of everything but the VM: the runtime, the simulated robot, and
// what is recorded.
void Session::Step() {
  env_.Tick();
  sim_.Advance(vm_->Dt());
  TraceRow();
  if (sim_.Now() + 1e-9 >= next_traj_) {
    driven_.push_back({sim_.TruePose().x, sim_.TruePose().y});
    next_traj_ = sim_.Now() + kTrajectoryEvery;
  }
}

// However the run ended (the task completed, stalled or failed, a collision,
// --max-time), the robot is brought to a controlled stop: the environment's
// ramp within max_accel, no jump to zero. The summary is taken at rest.
// With --realtime the settling ticks are paced like the others (issue 17:
// the stop takes its real time, and its ticks' lateness is counted).
void Session::SettleAtRest(std::ostream& err, sim::RealtimePacer* pacer) {
  const double until = sim_.Now() + kMaxSettle;
  env_.BeginStop();
  while (sim_.Now() < until) {
    if (std::fabs(sim_.Truth().speed) < kAtRest && !env_.Stopping()) break;
    Step();
    Progress(err, false);
    if (pacer != nullptr) pacer->Pace(sim_.Now());
  }
  settled_ = std::fabs(sim_.Truth().speed) < kAtRest;
}

RunSummary Session::Run(std::ostream& err) {
  if (std::string e = OpenOutputs(); !e.empty()) {
    RunSummary failed;
    failed.error = e;
    return failed;
  }
  // LoadTask's program passed the verifier (the compile pipeline, ReadImageFile).
  vm_->Load(loaded_.program, Vm::ProgramTrust::Verified);
  std::optional<sim::RealtimePacer> pacer;
  if (opts_.realtime) pacer.emplace(1.0, vm_->Dt());
  RunSummary s;
  s.loaded = true;
  std::exception_ptr aborted;  // what left a tick, if anything did
  double aborted_at = 0;
  g_bus_signal = 0;
  g_bus_signals = 0;
  auto old_int = std::signal(SIGINT, OnBusSignal);
  auto old_term = std::signal(SIGTERM, OnBusSignal);
  try {
    while (!vm_->Finished() && sim_.Now() < opts_.max_time && g_bus_signal == 0) {
      // The e-stop (H-13) halts every task before the tick runs, so no
      // command meets the latch first and fails on it (the Hal latches it in
      // this tick's odometry read).
      if ((sim_.EStopPressed() || hal_.InEStop()) && !vm_->Finished()) vm_->OutsideBreak("");
      vm_->Tick();
      Step();
      Progress(err, false);
      if (loaded_.journal != nullptr) loaded_.journal->Beat(sim_.Now());
      if (pacer) pacer->Pace(sim_.Now());
      if (sim_.CollisionCount() > 0 || !sink_->first_failure.empty()) break;
      // A protective stop ends the run: the robot stays stopped. The running
      // movement is given a control period to fail with the Hal's note.
      if (hal_.InProtectiveStop() &&
          sim_.Now() > hal_.ProtectiveStopCause()->stamp + runtime::kControlPeriod + vm_->Dt())
        break;
    }
  } catch (...) {
    aborted = std::current_exception();
    aborted_at = sim_.Now();
  }
  const int sig = g_bus_signal;
  SettleAtRest(err, pacer ? &*pacer : nullptr);
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  if (pacer) s.tick_lateness = pacer->Lateness().Summary();
  Progress(err, true);
  driven_.push_back({sim_.TruePose().x, sim_.TruePose().y});
  s.sim_time = sim_.Now();
  s.distance = sim_.TrueDistance();
  s.final_pose = sim_.TruePose();
  s.final_speed = sim_.Truth().speed;
  s.collisions = sim_.CollisionCount();
  s.max_deviation = env_.MaxTrueDeviation();
  s.max_estimated_deviation = env_.MaxDeviation();
  s.commands_started = sink_->started;
  s.commands_ended = sink_->ended;
  s.commands_failed = sink_->failed;
  s.notes = sink_->notes;
  // What the Hal saw that no command failed on: fixes lost (the robot goes
  // on on dead reckoning).
  for (const hal::HalReport& r : hal_.Reports()) {
    if (r.sensor == hal::SensorId::NavFix)
      s.notes.push_back(
          fmt::format("t={:.2f} s navi: {} [{}]", r.stamp, r.message, Info(r.id).name));
  }
  if (!settled_)
    s.notes.push_back(
        fmt::format("the robot did not come to rest within {} s of the end", kMaxSettle));
  s.unfired_guards = sink_->unfired;
  if (const auto& p = hal_.ProtectiveStopCause()) {
    s.protective_stop = p->message;
    s.protective_stop_t = p->stamp;
  }
  s.sim_events = sim_.Events();
  for (const sim::Rect& b : sim_.GetWorld().boxes) s.boxes.push_back(b.center);
  s.boxes_carried = sim_.CarriedBoxes().size();
  if (aborted) {
    s.why = RunMessage(DiagId::RunAborted, aborted_at, AbortCause(aborted));
  } else if (sig != 0) {
    s.why = Interrupted(sig);
  } else if (s.collisions > 0) {
    s.why = "collision";
    for (const auto& e : sim_.Events()) {
      if (e.kind == sim::SimEvent::Kind::Collision) {
        s.why = fmt::format("collision at t={:.2f} s with {}", e.t, e.what);
        break;
      }
    }
  } else if (!sink_->first_failure.empty()) {
    s.why = sink_->first_failure;
  } else if (hal_.InProtectiveStop()) {
    s.why = ProtectiveStopWhy(hal_);
  } else if (vm_->Stalled()) {
    s.stalled = true;
    s.why = fmt::format("stalled at {}:{}: {}", vm_->StallPos().line, vm_->StallPos().col,
                        vm_->StallDetail());
  } else if (!vm_->Finished()) {
    s.why = fmt::format("--max-time {} s reached", opts_.max_time);
  } else {
    s.completed = true;
  }
  s.output_error = CloseOutputs();
  if (std::string e = WritePlot(); s.output_error.empty()) s.output_error = e;
  return s;
}

// ---- a ROS 2 robot (--robot-bus ros2) --------------------------------------
// The same runtime and VM on a Ros2Backend, ticked on the wall clock. There
// is no ground truth: the trace, plot and summary show the odometry.

class BusSession {
 public:
  BusSession(const RunOptions& o, Loaded& l, ros2::Ros2Backend& bus)
      : opts_(o), loaded_(l), bus_(bus), hal_(bus, l.model, Config(bus)), env_(hal_, l.model) {
    runtime::RegisterRuntimeCommands(registry_);
    vm_ = std::make_unique<Vm>(registry_, runtime::VmConfigFor(l.model, &env_));
  }
  ~BusSession() {
    if (vm_) vm_->SetTrace(nullptr);
  }
  RunSummary Run(std::ostream& err);

 private:
  static hal::HalConfig Config(const ros2::Ros2Backend& bus) {
    hal::HalConfig c;
    c.max_odometry_age = bus.SensorTimeout();
    c.max_scan_age = bus.SensorTimeout();
    return c;
  }
  void RampToStop(std::vector<std::string>& notes);

  const RunOptions& opts_;
  Loaded& loaded_;
  ros2::Ros2Backend& bus_;
  hal::Hal hal_;
  runtime::RuntimeEnv env_;
  CommandRegistry registry_;
  std::unique_ptr<Vm> vm_;
};

// The controlled stop after the VM stopped ticking (RampToStop in
// run_session.h); a second signal cuts it short. A failed ramp is a note.
void BusSession::RampToStop(std::vector<std::string>& notes) {
  const double dt = runtime::kControlPeriod;
  const std::string failed = tools::RampToStop(
      hal_, loaded_.model.max_accel,
      [dt] { std::this_thread::sleep_for(std::chrono::duration<double>(dt)); },
      [] { return g_bus_signals >= 2; }, [this] { bus_.StopNow(); });
  if (!failed.empty())
    notes.push_back(
        fmt::format("the stop ramp failed ({}); the robot was stopped at once instead", failed));
}

RunSummary BusSession::Run(std::ostream& err) {
  std::unique_ptr<std::ofstream> events_file, trace_file;
  if (!opts_.events_jsonl.empty())
    events_file = std::make_unique<std::ofstream>(opts_.events_jsonl);
  EventSink sink(loaded_.program, events_file.get());
  vm_->SetTrace(&sink);
  std::unique_ptr<sim::TraceWriter> trace;
  if (!opts_.trace_csv.empty()) {
    trace_file = std::make_unique<std::ofstream>(opts_.trace_csv);
    trace = std::make_unique<sim::TraceWriter>(
        *trace_file,
        std::vector<std::string>{"ref_x", "ref_y", "ref_h", "deviation", "cmd_v", "cmd_c"});
  }
  // LoadTask's program passed the verifier (the compile pipeline, ReadImageFile).
  vm_->Load(loaded_.program, Vm::ProgramTrust::Verified);
  g_bus_signal = 0;
  g_bus_signals = 0;
  auto old_int = std::signal(SIGINT, OnBusSignal);
  auto old_term = std::signal(SIGTERM, OnBusSignal);
  RunSummary s;
  s.loaded = true;
  s.has_truth = false;
  s.robot_bus = "ros2";
  std::vector<sim::Vec2> driven;
  const double t0 = bus_.Now();
  double next = t0, next_progress = t0, next_traj = t0;
  sim::LatenessRecorder lateness(vm_->Dt());
  std::exception_ptr aborted;  // what left a tick, if anything did
  double aborted_at = 0;
  try {
    while (!vm_->Finished() && bus_.Now() - t0 < opts_.max_time && g_bus_signal == 0) {
      if ((bus_.EStopPressed() || hal_.InEStop()) && !vm_->Finished())
        vm_->OutsideBreak("");  // H-13, before the tick (as in Session::Run)
      vm_->Tick();
      env_.Tick();
      const double now = bus_.Now();
      if (loaded_.journal != nullptr) loaded_.journal->Beat(now - t0);
      const auto odo = bus_.LatestOdometry();
      if (odo && now >= next_traj) {
        driven.push_back({odo->value.pose.x, odo->value.pose.y});
        next_traj = now + kTrajectoryEvery;
      }
      if (trace && odo) {
        const auto& sm = env_.Sample();
        const double nan = std::nan("");
        double extra[6] = {nan, nan, nan, nan, hal_.LastDrive().speed, hal_.LastDrive().curvature};
        if (sm.active) {
          extra[0] = sm.ref.x;
          extra[1] = sm.ref.y;
          extra[2] = sm.ref.h * kDegPerRad;
          extra[3] = sm.deviation;
        }
        trace->Row(now - t0, odo->value.pose, odo->value.speed, odo->value.curvature, extra);
      }
      if (opts_.progress != RunOptions::Progress::None && now >= next_progress) {
        next_progress = now + (opts_.progress == RunOptions::Progress::InPlace ? kProgressInPlace
                                                                               : kProgressEvery);
        const hal::Pose p = odo ? odo->value.pose : hal::Pose{};
        const ros2::BusStats st = bus_.Stats();
        std::string line = fmt::format(
            "t={:7.1f}s  odometry x={:7.2f} y={:7.2f} h={:7.1f}°  cmd v={:5.2f}  {} active  "
            "[odom {} scan {} cmd {}]",
            now - t0, p.x, p.y, p.h * kDegPerRad, hal_.LastDrive().speed, vm_->ActiveCommands(),
            st.odometry, st.scans, st.cmd_sent);
        if (opts_.progress == RunOptions::Progress::InPlace) {
          err << '\r' << line << "\x1b[K" << std::flush;
        } else {
          err << line << '\n';
        }
      }
      if (!sink.first_failure.empty()) break;
      next += vm_->Dt();
      const double behind = bus_.Now() - next;
      if (behind < 0) std::this_thread::sleep_for(std::chrono::duration<double>(-behind));
      // How late this tick starts against its deadline (an overrun when later
      // than one period: reported in the summary, not absorbed).
      lateness.Add(bus_.Now() - next);
      if (behind > 0.5) next = bus_.Now();  // a stall: do not rush to catch up (counted above)
    }
  } catch (...) {
    aborted = std::current_exception();
    aborted_at = bus_.Now() - t0;
  }
  const int sig = g_bus_signal;
  // The robot is stopped before anything else is done (that could fail
  // again). A second signal during the ramp stops at once.
  std::vector<std::string> ramp_notes;
  RampToStop(ramp_notes);
  s.tick_lateness = lateness.Summary();
  if (opts_.progress == RunOptions::Progress::InPlace) err << '\n';
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  const auto odo = bus_.LatestOdometry();
  if (odo) driven.push_back({odo->value.pose.x, odo->value.pose.y});
  s.sim_time = bus_.Now() - t0;
  s.distance = odo ? odo->value.distance : 0;
  s.final_pose = odo ? odo->value.pose : hal::Pose{};
  s.max_deviation = env_.MaxDeviation();
  s.commands_started = sink.started;
  s.commands_ended = sink.ended;
  s.commands_failed = sink.failed;
  s.notes = sink.notes;
  s.notes.insert(s.notes.end(), ramp_notes.begin(), ramp_notes.end());
  for (const std::string& w : bus_.Warnings()) s.notes.push_back("ros2: " + w);
  s.unfired_guards = sink.unfired;
  if (const auto& p = hal_.ProtectiveStopCause()) {
    s.protective_stop = p->message;
    s.protective_stop_t = p->stamp - t0;
  }
  if (aborted) {
    s.why = RunMessage(DiagId::RunAborted, aborted_at, AbortCause(aborted));
  } else if (sig != 0) {
    s.why = Interrupted(sig);
  } else if (!sink.first_failure.empty()) {
    s.why = sink.first_failure;
  } else if (hal_.InProtectiveStop()) {
    s.why = ProtectiveStopWhy(hal_);
  } else if (!vm_->Finished()) {
    s.why = fmt::format("--max-time {} s reached", opts_.max_time);
  } else {
    s.completed = true;
  }
  if (trace_file) trace_file->flush();
  if (!opts_.plot_svg.empty()) {
    sim::SvgPlot plot(fmt::format("{} — {} over ROS 2 (odometry)", opts_.task, loaded_.model.name));
    bool first = true;
    for (const motion::Plan& plan : env_.Plans()) {
      for (const motion::RefPath& seg : plan.segments) {
        std::vector<sim::Vec2> pts;
        for (const motion::RefPoint& q : seg.points) pts.push_back({q.x, q.y});
        plot.AddReference(std::move(pts), first ? "reference" : "");
        first = false;
      }
    }
    plot.AddTrajectory(driven, "driven (odometry)");
    if (!driven.empty()) {
      plot.AddMarker(driven.front(), "start", "#2ca02c");
      plot.AddMarker(driven.back(), "end", "#1f77b4");
    }
    (void)plot.Save(opts_.plot_svg);
  }
  return s;
}

}  // namespace

std::string RampToStop(hal::Hal& hal, double max_accel, const std::function<void()>& wait,
                       const std::function<bool()>& cut_short,
                       const std::function<void()>& stop_now) {
  const double dt = runtime::kControlPeriod;
  std::exception_ptr failed;
  try {
    double v = hal.LastDrive().speed;
    while (v != 0 && !cut_short()) {
      const double mag = std::max(0.0, std::abs(v) - max_accel * dt);
      v = std::copysign(mag, v);
      if (!hal.Drive(mag == 0 ? 0 : v, hal.LastDrive().curvature)) hal.Stop();
      wait();
    }
  } catch (...) {
    failed = std::current_exception();  // nothing here may throw again
  }
  stop_now();
  if (!failed) return {};
  // Said only after the robot is stopped; formatting allocates.
  try {
    return AbortCause(failed);
  } catch (...) {
    return "out of memory";
  }
}

namespace {

RunSummary RunOnBus(const RunOptions& opts, Loaded& l, std::ostream& err) {
  RunSummary fail;
  ros2::Ros2Options ro;
  if (const char* env = std::getenv("ROS_DOMAIN_ID"); env != nullptr && *env != '\0') {
    if (!ros2::SetOption(ro, std::string("domain=") + env, &fail.error)) {
      fail.error = "ROS_DOMAIN_ID: " + fail.error;
      return fail;
    }
  }
  for (const std::string& kv : opts.ros2_options) {
    if (!ros2::SetOption(ro, kv, &fail.error)) return fail;
  }
  try {
    ros2::Ros2Backend bus(l.model, ro);
    std::string missing;
    constexpr double kWaitForRobot = 10;  // s
    if (!bus.WaitForRobot(kWaitForRobot, &missing)) {
      const bool odo = missing.rfind("odometry", 0) == 0;
      fail.error = fmt::format(
          "{} [{}]",
          fmt::format(fmt::runtime(Info(DiagId::RosNoRobot).tmpl), odo ? "odometry" : "scan",
                      ros2::DdsTopicName(odo ? ro.odom_topic : ro.scan_topic), kWaitForRobot,
                      ro.domain),
          Info(DiagId::RosNoRobot).name);
      return fail;
    }
    BusSession session(opts, l, bus);
    RunSummary s = session.Run(err);
    s.robot = l.model.name;
    s.world = fmt::format("ROS 2 domain {}", ro.domain);
    return s;
  } catch (const ros2::DdsError& e) {
    fail.error = e.what();
    return fail;
  }
}

}  // namespace

std::string WorldComment(std::string_view text) {
  return LeadingDirective(text, "world");
}

// Where a program position stands in the task's sources: the statement's
// first character in the file of that name (an image's sources are not
// there: the image file itself, at its start).
SourceRange SourceRangeOf(SourceManager& sm, const Program& p, const SourcePos& at) {
  const std::string name = at.file < p.files.size() ? p.files[at.file] : std::string();
  for (FileId f = 0; f < sm.FileCount(); ++f) {
    const SourceFile& file = sm.File(f);
    if (file.Name() != name || file.Text().empty()) continue;
    const uint32_t begin =
        std::min<uint32_t>(file.LineStart(at.line) + (at.col > 0 ? at.col - 1 : 0),
                           static_cast<uint32_t>(file.Text().size()));
    return {f, begin, begin};
  }
  return {sm.FileCount() > 0 ? FileId{0} : sm.Add(name, ""), 0, 0};
}

// Where the task looks for the charger (BAD-INPUTS W-06): the first command
// with the word `charger` among its arguments, e.g. go_charger's
// findtarget(scanner,charger); nullopt when it never does.
std::optional<SourcePos> ChargerUse(const Program& p) {
  for (const CallSite& site : p.sites) {
    for (const SiteArg& a : site.args) {
      if (a.kind == SiteArg::Kind::Word && a.index < p.strings.size() &&
          p.strings[a.index] == "charger")
        return site.pos;
    }
  }
  return std::nullopt;
}

// The run with its journal (--journal, journal.h): a journal an earlier run
// left "running" is said first, and kept; this run's end is written last.
RunSummary Journaled(const RunOptions& opts, Loaded& l, std::string_view world, std::ostream& err,
                     const std::function<RunSummary()>& run) {
  if (opts.journal.empty()) return run();
  std::string previous;
  JournalRecord what;
  what.task = opts.task;
  what.robot = l.model.name;
  what.world = std::string(world);
  auto journal = RunJournal::Begin(opts.journal, what, &previous);
  if (!journal) {
    RunSummary fail;
    fail.error = journal.error();
    return fail;
  }
  if (!previous.empty()) err << "ilmr-run: warning: " << previous << '\n';
  l.journal = &*journal;
  RunSummary s = run();
  l.journal = nullptr;
  if (!previous.empty()) s.notes.insert(s.notes.begin(), previous);
  if (!journal->End(s.completed ? "completed" : s.why, s.sim_time) && s.output_error.empty())
    s.output_error = CannotWrite(opts.journal);
  return s;
}

RunSummary RunTask(const RunOptions& opts, std::ostream& err) {
  RunSummary fail;
  Loaded l;
  std::string world_name = opts.world;
  if (!LoadTask(opts, l, world_name, err, fail.error)) return fail;
  if (opts.robot_bus == "ros2")
    return Journaled(opts, l, "ros2", err, [&] { return RunOnBus(opts, l, err); });
  if (world_name.empty()) world_name = sim::kDefaultWorld;
  if (!sim::LoadWorldFor(world_name, l.model, l.world, err)) {
    fail.error = fmt::format("cannot load world `{}`", world_name);
    return fail;
  }
  if (auto at = ChargerUse(l.program); at && !l.world.charger) {
    DiagnosticEngine diags;
    diags.Emit(DiagId::WorldNoCharger, SourceRangeOf(l.sources, l.program, *at), l.world.name);
    for (const auto& d : diags.All()) err << FormatText(l.sources, d) << '\n';
  }
  RunSummary s = Journaled(opts, l, l.world.name, err, [&] {
    Session session(opts, l);
    return session.Run(err);
  });
  if (!s.loaded) return s;
  s.robot = l.model.name;
  s.world = l.world.name;
  return s;
}

std::string RequestRealtime() {
  std::string out;
  sched_param sp{};
  sp.sched_priority = std::min(50, sched_get_priority_max(SCHED_FIFO));
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    out = fmt::format("SCHED_FIFO priority {}", sp.sched_priority);
  } else {
    out = fmt::format("SCHED_FIFO not permitted ({}): the normal scheduler", std::strerror(errno));
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    out += "; memory locked";
  } else {
    out += fmt::format("; memory not locked ({})", std::strerror(errno));
  }
  return out;
}

namespace {

// The real-time lines of the summary, or nothing.
std::string LatenessLines(const RunSummary& s) {
  std::string out;
  if (s.tick_lateness) {
    const sim::LatenessSummary& l = *s.tick_lateness;
    out += fmt::format(
        "  realtime: {} ticks of {:.0f} µs; tick lateness p50 {:.0f} µs, p99 {:.0f} µs, max {:.0f} "
        "µs; {} overrun{} (ticks later than one period)\n",
        l.ticks, l.period_us, l.p50_us, l.p99_us, l.max_us, l.overruns, l.overruns == 1 ? "" : "s");
  }
  if (!s.rt.empty()) out += "  --rt: " + s.rt + "\n";
  return out;
}

using ReportJson = nlohmann::ordered_json;

// A figure of the report as the text summary rounds it: `decimals` places
// (the value of fmt's `{:.Nf}`), null when it is not finite.
ReportJson Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return nullptr;
  return std::stod(fmt::format("{:.{}f}", v, decimals));
}

ReportJson PoseJson(const hal::Pose& p) {
  return {{"x", Fixed(p.x, 4)}, {"y", Fixed(p.y, 4)}, {"h_deg", Fixed(p.h * kDegPerRad, 3)}};
}

// The real-time fields, at the end of a report.
void AddLateness(ReportJson& j, const RunSummary& s) {
  if (s.tick_lateness) {
    const sim::LatenessSummary& l = *s.tick_lateness;
    j["tick_lateness_us"] = {
        {"p50", Fixed(l.p50_us, 1)}, {"p99", Fixed(l.p99_us, 1)}, {"max", Fixed(l.max_us, 1)}};
    j["ticks_paced"] = l.ticks;
    j["tick_period_us"] = Fixed(l.period_us, 1);
    j["overruns"] = l.overruns;
  }
  if (!s.rt.empty()) j["rt"] = s.rt;
}

// The registry ids (issue 7, item 9) of the failure and of each note, in the
// notes' order; null where a line carries none (a ROS 2 bus warning).
void AddDiagIds(ReportJson& j, const RunSummary& s) {
  auto id = [](const std::string& text) -> ReportJson {
    auto i = TrailingDiagId(text);
    return i ? ReportJson(std::string(Info(*i).name)) : ReportJson(nullptr);
  };
  j["why_id"] = id(s.why);
  ReportJson ids = ReportJson::array();
  for (const auto& n : s.notes) ids.push_back(id(n));
  j["note_ids"] = std::move(ids);
}

}  // namespace

std::string FormatSummary(const RunSummary& s) {
  std::string out = s.completed ? "completed" : "not completed: " + s.why;
  if (!s.has_truth) {
    out += fmt::format(
        "\n  robot {} over {} (no ground truth: odometry figures, collisions not known)\n"
        "  time {:.2f} s, odometry distance {:.2f} m, final odometry pose ({:.2f}, {:.2f}, "
        "{:.1f}°)\n"
        "  max deviation from the reference path {:.3f} m (odometry)\n"
        "  commands started {}, ended {} ({} failed)\n",
        s.robot, s.world, s.sim_time, s.distance, s.final_pose.x, s.final_pose.y,
        s.final_pose.h * kDegPerRad, s.max_deviation, s.commands_started, s.commands_ended,
        s.commands_failed);
    for (const auto& g : s.unfired_guards) out += "  guard at " + g + " never fired\n";
    for (const auto& n : s.notes) out += "  note " + n + "\n";
    return out + LatenessLines(s);
  }
  out += fmt::format(
      "\n  robot {} in world {}\n  sim time {:.2f} s, distance {:.2f} m, final pose ({:.2f}, "
      "{:.2f}, {:.1f}°)\n"
      "  max deviation from the reference path {:.3f} m (true pose; estimated {:.3f} m), "
      "collisions {}\n"
      "  commands started {}, ended {} ({} failed)\n",
      s.robot, s.world, s.sim_time, s.distance, s.final_pose.x, s.final_pose.y,
      s.final_pose.h * kDegPerRad, s.max_deviation, s.max_estimated_deviation, s.collisions,
      s.commands_started, s.commands_ended, s.commands_failed);
  for (const auto& g : s.unfired_guards) out += "  guard at " + g + " never fired\n";
  for (const auto& n : s.notes) out += "  note " + n + "\n";
  return out + LatenessLines(s);
}

// The report (--report, ilmr-mcp's simulate_task): nlohmann-json, keys in
// this order, figures rounded as the text summary rounds them.
std::string FormatReportJson(const RunSummary& s, const RunOptions& opts) {
  ReportJson j;
  j["completed"] = s.completed;
  if (s.has_truth) j["stalled"] = s.stalled;
  j["why"] = s.why;
  j["task"] = opts.task;
  j["robot"] = s.robot;
  if (!s.has_truth) {
    // A real robot: what needs the truth (collisions, true distance and
    // pose) is absent; the odometry's figures are named as such.
    j["robot_bus"] = s.robot_bus;
    j["bus"] = s.world;
    j["time_s"] = Fixed(s.sim_time, 3);
    j["odometry_distance_m"] = Fixed(s.distance, 4);
    j["odometry_final_pose"] = PoseJson(s.final_pose);
    j["max_deviation_m"] = Fixed(s.max_deviation, 4);
  } else {
    j["world"] = s.world;
    j["seed"] = opts.seed;
    j["sim_time_s"] = Fixed(s.sim_time, 3);
    j["distance_m"] = Fixed(s.distance, 4);
    j["final_pose"] = PoseJson(s.final_pose);
    j["final_speed_mps"] = Fixed(s.final_speed, 4);
    j["collisions"] = s.collisions;
    j["max_deviation_m"] = Fixed(s.max_deviation, 4);
    j["max_estimated_deviation_m"] = Fixed(s.max_estimated_deviation, 4);
  }
  j["commands_started"] = s.commands_started;
  j["commands_ended"] = s.commands_ended;
  j["commands_failed"] = s.commands_failed;
  j["notes"] = s.notes;
  j["guards_never_fired"] = s.unfired_guards;
  AddDiagIds(j, s);
  AddLateness(j, s);
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace ilmr::tools
