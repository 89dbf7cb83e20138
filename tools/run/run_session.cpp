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
#include <cmath>
#include <csignal>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <ostream>

#include "bytecode/compile.h"
#include "bytecode/lower.h"
#include "bytecode/verify.h"
#include "frontend/lexer_directive.h"
#include "grammar/geometry.h"
#include "host/bus_body.h"
#include "host/robot_stack.h"
#include "host/run_outputs.h"
#include "host/sim_body.h"
#include "model/robot_model.h"
#include "ros2/ros2_backend.h"
#include "simulator/simulator.h"
#include "simulator/world.h"
#include "tools/ilmrc_driver.h"
#include "tools/run/journal.h"
#include "tools/run/path_files.h"
#include "vm/trace.h"
#include "vm/vm.h"

namespace ilmr::tools {
namespace {

constexpr double kProgressEvery = 10.0;   // sim-seconds between progress lines (not a TTY)
constexpr double kProgressInPlace = 0.5;  // sim-seconds between in-place updates (TTY)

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
  const host::Thrown t = host::Describe(e);
  return t.out_of_memory ? t.what : "internal error: " + t.what;
}

// A run that ended in a protective stop: its cause with the cause's own id
// (RunEStop, RunOdometryJump, RunDriveNotFollowing, …), as the HAL latched it.
Error ProtectiveStopWhy(const hal::Hal& hal) {
  const hal::HalReport& cause = *hal.ProtectiveStopCause();
  return Error(cause.id, cause.message);
}

// Sets why the run did not complete, and its id.
void SetWhy(RunSummary& s, const Error& why) {
  s.why = ErrorText(why);
  s.why_id = why.id;
}

// The robot and its model, for the summary and the report.
void SetModel(RunSummary& s, const RobotModel& m) {
  s.robot = m.name;
  const std::string where = ModelWhere(m);
  const size_t open = where.find(" (");
  s.model_file =
      open == std::string::npos ? m.source : where.substr(open + 2, where.size() - open - 3);
  s.model_degraded = m.degraded;
  s.model_reasons = m.reasons;
  s.model_max_speed = m.max_speed;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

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
    for (const auto& d : diags.All()) err << ShownPaths(opts, FormatText(sm, d)) << '\n';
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
    if (!m) return error = "cannot load the robot model", false;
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
  for (std::string& f : out.program.files) f = ShownPaths(opts, f);
  if (world_name.empty()) world_name = WorldComment(sm.File(task->source.file).Text());
  return true;
}

// SIGINT and SIGTERM while a run goes (on the simulator and on a robot): the
// run ends with a controlled stop and writes its outputs (and its journal's
// end); a second signal cuts the stop ramp short.
std::atomic<int> g_bus_signal{0}, g_bus_signals{0};
extern "C" void OnBusSignal(int sig) {
  g_bus_signal = sig;
  ++g_bus_signals;
}

std::string Interrupted(int sig) {
  return fmt::format("interrupted by {}; the robot was stopped",
                     sig == SIGINT ? "SIGINT" : "SIGTERM");
}

// One run on the host's RobotStack over a body (the simulator or a ROS 2
// robot), with the host's outputs (host/run_outputs.h) and the progress
// line, an observer of every step.
class Session : public host::StepObserver {
 public:
  Session(const RunOptions& o, Loaded& l, host::Body& body, hal::HalConfig config = {})
      : opts_(o), loaded_(l), body_(body), stack_(body, l.model, {.hal = config}) {
    if (const std::string folder = PathsFolder(o); !folder.empty()) {
      path_files_.emplace(folder);
      stack_.Env().Paths().SetArchive(&*path_files_);
    }
  }

  RunSummary Run(std::ostream& err);
  void OnStep(const host::RobotStack& stack) override;

 private:
  // Opens --events and --trace before anything runs; an error names the file.
  std::string OpenOutputs();
  // Flushes and closes them; the first failed write, or empty.
  std::string CloseOutputs();
  void Progress(bool final);
  std::string ProgressLine() const;
  std::string WritePlot();
  // The summary's figures of the body: the truth, or a robot's odometry.
  void Collect(RunSummary& s) const;
  void Conclude(RunSummary& s, const std::exception_ptr& aborted, double aborted_at, int sig) const;

  const RunOptions& opts_;
  Loaded& loaded_;
  host::Body& body_;
  std::unique_ptr<host::EventLog> sink_;
  host::RobotStack stack_;
  std::optional<PathFiles> path_files_;  // --paths: the recorded paths kept between runs
  std::unique_ptr<std::ofstream> events_file_, trace_file_;
  std::unique_ptr<host::TickTrace> trace_;
  host::DrivenPath driven_;
  std::ostream* err_ = nullptr;
  double next_progress_ = 0;
};

std::string Session::OpenOutputs() {
  sink_ = std::make_unique<host::EventLog>(loaded_.program, nullptr);
  if (!opts_.events_jsonl.empty()) {
    errno = 0;
    events_file_ = std::make_unique<std::ofstream>(opts_.events_jsonl);
    if (!*events_file_) return CannotWrite(opts_.events_jsonl);
    sink_ = std::make_unique<host::EventLog>(loaded_.program, events_file_.get());
  }
  stack_.Machine().SetTrace(sink_.get());
  if (!opts_.trace_csv.empty()) {
    errno = 0;
    trace_file_ = std::make_unique<std::ofstream>(opts_.trace_csv);
    if (!*trace_file_) return CannotWrite(opts_.trace_csv);
    trace_ = std::make_unique<host::TickTrace>(*trace_file_);
    stack_.AddObserver(trace_.get());
  }
  stack_.AddObserver(&driven_);
  stack_.AddObserver(this);
  return {};
}

void Session::OnStep(const host::RobotStack& /*stack*/) {
  Progress(false);
}

std::string Session::ProgressLine() const {
  const Vm& vm = stack_.Machine();
  const host::BodyState b = body_.State().value_or(host::BodyState{});
  const hal::Pose& p = b.pose;
  if (body_.HasTruth()) {
    return fmt::format(
        "t={:7.1f}s  x={:7.2f} y={:7.2f} h={:7.1f}°  v={:5.2f}  {} active, {} queued",
        stack_.Elapsed(), p.x, p.y, p.h * kDegPerRad, b.speed, vm.ActiveCommands(),
        vm.QueuedMovements());
  }
  return fmt::format(
      "t={:7.1f}s  odometry x={:7.2f} y={:7.2f} h={:7.1f}°  cmd v={:5.2f}  {} active  {}",
      stack_.Elapsed(), p.x, p.y, p.h * kDegPerRad, stack_.Hal().LastDrive().speed,
      vm.ActiveCommands(), body_.LinkStats());
}

void Session::Progress(bool final) {
  using P = RunOptions::Progress;
  if (opts_.progress == P::None || err_ == nullptr) return;
  const double every = opts_.progress == P::InPlace ? kProgressInPlace : kProgressEvery;
  if (!final && stack_.Elapsed() + 1e-9 < next_progress_) return;
  next_progress_ = stack_.Elapsed() + every;
  const std::string line = ProgressLine();
  if (opts_.progress == P::InPlace) {
    *err_ << '\r' << line << "\x1b[K" << (final ? "\n" : "") << std::flush;
  } else if (!final) {
    *err_ << line << '\n';
  }
}

std::string Session::WritePlot() {
  if (opts_.plot_svg.empty()) return {};
  if (body_.HasTruth()) {
    return host::WritePlot(stack_, driven_, &loaded_.world,
                           fmt::format("{} — {} in {}", ShownPaths(opts_, opts_.task),
                                       loaded_.model.name, loaded_.world.name),
                           opts_.plot_svg);
  }
  return host::WritePlot(stack_, driven_, nullptr,
                         fmt::format("{} — {} over ROS 2 (odometry)", ShownPaths(opts_, opts_.task),
                                     loaded_.model.name),
                         opts_.plot_svg);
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

void Session::Collect(RunSummary& s) const {
  const host::BodyState b = body_.State().value_or(host::BodyState{});
  const hal::Hal& hal = stack_.Hal();
  s.sim_time = stack_.Elapsed();
  s.distance = b.distance;
  s.final_pose = b.pose;
  s.commands_started = sink_->started;
  s.commands_ended = sink_->ended;
  s.commands_failed = sink_->failed;
  s.failures = sink_->failures;
  s.notes = sink_->notes;
  s.note_ids = sink_->note_ids;
  s.unfired_guards = sink_->unfired;
  if (const auto& p = hal.ProtectiveStopCause()) {
    s.protective_stop = p->message;
    s.protective_stop_t = p->stamp - (stack_.Now() - stack_.Elapsed());
  }
  // The protective field: off only by the model file, which the summary
  // says first; its stops and resumes, where they happened.
  if (!hal.Field().on) {
    s.notes.insert(s.notes.begin(), ErrorText(RunError(DiagId::RunFieldOff, hal.Model().source)));
    s.note_ids.insert(s.note_ids.begin(), DiagId::RunFieldOff);
  }
  for (const hal::HalReport& r : hal.Reports()) {
    if (r.id == DiagId::RunFieldStop || r.id == DiagId::RunFieldMoving ||
        r.id == DiagId::RunFieldSwing || r.id == DiagId::RunFieldClear) {
      s.notes.push_back(fmt::format("t={:.2f} s field: {}",
                                    r.stamp - (stack_.Now() - stack_.Elapsed()),
                                    ErrorText(Error(r.id, r.message))));
      s.note_ids.push_back(r.id);
    }
  }
  auto* sim_body = dynamic_cast<const host::SimBody*>(&body_);
  if (sim_body == nullptr) {
    s.has_truth = false;
    s.robot_bus = "ros2";
    s.max_deviation = stack_.Motion().MaxDeviation();
    return;
  }
  const sim::Simulator& sim = sim_body->Sim();
  s.final_speed = b.speed;
  s.collisions = sim.CollisionCount();
  s.max_deviation = stack_.Motion().MaxTrueDeviation();
  s.max_estimated_deviation = stack_.Motion().MaxDeviation();
  // What the Hal saw that no command failed on: fixes lost (the robot goes
  // on on dead reckoning), a movement held for the first valid readings
  // (H-02), a scanner stuck while the robot stood.
  for (const hal::HalReport& r : hal.Reports()) {
    const bool note = r.sensor == hal::SensorId::NavFix || r.id == DiagId::RunAwaitingSensors ||
                      r.id == DiagId::RunSensorStuckStanding;
    if (!note) continue;
    s.notes.push_back(fmt::format(
        "t={:.2f} s {}: {}", r.stamp - (stack_.Now() - stack_.Elapsed()),
        r.sensor == hal::SensorId::NavFix ? std::string_view("navi") : hal::SensorName(r.sensor),
        ErrorText(Error(r.id, r.message))));
    s.note_ids.push_back(r.id);
  }
  s.sim_events = sim.Events();
  for (const sim::SimEvent& e : s.sim_events) {
    if (e.IsContact()) s.contacts.push_back(e);
  }
  for (const sim::Rect& box : sim.GetWorld().boxes) s.boxes.push_back(box.center);
  s.boxes_carried = sim.CarriedBoxes().size();
}

// Whether the run completed, and why not: the first cause in the order of
// severity (an internal error, a signal, a contact, a failed command, a
// protective stop, a stall, the time limit).
void Session::Conclude(RunSummary& s, const std::exception_ptr& aborted, double aborted_at,
                       int sig) const {
  const Vm& vm = stack_.Machine();
  const hal::Hal& hal = stack_.Hal();
  if (aborted) {
    SetWhy(s, RunError(DiagId::RunAborted, aborted_at, AbortCause(aborted)));
  } else if (sig != 0) {
    s.why = Interrupted(sig);
  } else if (!s.contacts.empty()) {
    // The first collision, else the first contact (the robot stood).
    const auto first = std::find_if(s.contacts.begin(), s.contacts.end(), [](const auto& e) {
      return e.kind == sim::SimEvent::Kind::Collision;
    });
    const sim::SimEvent& e = first != s.contacts.end() ? *first : s.contacts.front();
    s.why = e.kind == sim::SimEvent::Kind::Collision
                ? fmt::format("collision at t={:.2f} s with {} at {:.2f} m/s", e.t, e.what, e.speed)
                : fmt::format("contact at t={:.2f} s with {} while the robot stood", e.t, e.what);
  } else if (s.collisions > 0) {
    s.why = "collision";
    for (const auto& e : s.sim_events) {
      if (e.kind == sim::SimEvent::Kind::Collision) {
        s.why = fmt::format("collision at t={:.2f} s with {}", e.t, e.what);
        break;
      }
    }
  } else if (!sink_->first_failure.empty() &&
             !(hal.InProtectiveStop() && sink_->first_failure_id == DiagId::RunProtectiveStop)) {
    s.why = sink_->first_failure;
    s.why_id = sink_->first_failure_id;
  } else if (hal.InProtectiveStop()) {
    // Named by its cause, with the cause's id, also when a movement failed
    // on it first (its note, RunProtectiveStop, is among the notes).
    SetWhy(s, ProtectiveStopWhy(hal));
  } else if (vm.Stalled() && s.has_truth) {
    s.stalled = true;
    s.why = fmt::format("stalled at {}:{}: {}", vm.StallPos().line, vm.StallPos().col,
                        vm.StallDetail());
  } else if (!vm.Finished()) {
    s.why = fmt::format("--max-time {} s reached", opts_.max_time);
  } else {
    s.completed = true;
  }
}

RunSummary Session::Run(std::ostream& err) {
  if (std::string e = OpenOutputs(); !e.empty()) {
    RunSummary failed;
    failed.error = e;
    return failed;
  }
  err_ = &err;
  // LoadTask's program passed the verifier (the compile pipeline, ReadImageFile).
  stack_.Load(loaded_.program, Vm::ProgramTrust::Verified);
  // A real robot is always paced to the wall clock; the simulator with --realtime.
  std::optional<host::Pacer> pacer;
  if (opts_.realtime || !body_.HasTruth()) pacer.emplace(stack_.Dt());
  RunSummary s;
  s.loaded = true;
  std::exception_ptr aborted;  // what left a tick, if anything did
  double aborted_at = 0;
  g_bus_signal = 0;
  g_bus_signals = 0;
  auto old_int = std::signal(SIGINT, OnBusSignal);
  auto old_term = std::signal(SIGTERM, OnBusSignal);
  try {
    const Vm& vm = stack_.Machine();
    while (!vm.Finished() && stack_.Elapsed() < opts_.max_time && g_bus_signal == 0) {
      stack_.Step();
      if (loaded_.journal != nullptr) loaded_.journal->Beat(stack_.Elapsed());
      if (pacer) pacer->Wait();
      if (stack_.Halt() != host::HaltCause::None || !sink_->first_failure.empty()) break;
    }
  } catch (...) {
    aborted = std::current_exception();
    aborted_at = stack_.Elapsed();
  }
  const int sig = g_bus_signal;
  // The robot is stopped before anything else is done (that could fail
  // again). A second signal during the stop ends the ramp at once.
  const host::RestResult rest = host::BringToRest(
      stack_, pacer ? &*pacer : nullptr, host::kMaxSettle, [] { return g_bus_signals >= 2; });
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  if (pacer) s.tick_lateness = pacer->Lateness().Summary();
  Progress(true);
  driven_.Close(stack_);
  Collect(s);
  if (!rest.note.empty()) {
    s.notes.push_back(rest.note);
    s.note_ids.push_back(std::nullopt);
  }
  for (const std::string& w : body_.Warnings()) {
    s.notes.push_back("ros2: " + w);
    s.note_ids.push_back(std::nullopt);
  }
  Conclude(s, aborted, aborted_at, sig);
  s.output_error = CloseOutputs();
  if (std::string e = WritePlot(); s.output_error.empty()) s.output_error = e;
  return s;
}

}  // namespace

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
    host::BusBody body(bus);
    hal::HalConfig config;
    config.max_odometry_age = bus.SensorTimeout();
    config.max_scan_age = bus.SensorTimeout();
    Session session(opts, l, body, config);
    RunSummary s = session.Run(err);
    SetModel(s, l.model);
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
  if (!previous.empty()) {
    s.notes.insert(s.notes.begin(), previous);
    s.note_ids.insert(s.note_ids.begin(), DiagId::RunPreviousRunDidNotEnd);
  }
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
    // The faults act from the start: on the readings of start-up too.
    host::SimBody body(l.world, l.model, {.seed = opts.seed}, opts.faults);
    Session session(opts, l, body);
    return session.Run(err);
  });
  if (!s.loaded) return s;
  SetModel(s, l.model);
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
    const host::LatenessSummary& l = *s.tick_lateness;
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

// The robot model: its file, whether it is degraded, and why.
ReportJson ModelJson(const RunSummary& s) {
  ReportJson reasons = ReportJson::array();
  for (const ModelReason& r : s.model_reasons) {
    reasons.push_back({{"line", r.line},
                       {"col", r.col},
                       {"key", r.key},
                       {"message", r.message},
                       {"id", std::string(Info(r.id).name)}});
  }
  return {{"file", s.model_file}, {"degraded", s.model_degraded}, {"reasons", std::move(reasons)}};
}

// The real-time fields, at the end of a report.
void AddLateness(ReportJson& j, const RunSummary& s) {
  if (s.tick_lateness) {
    const host::LatenessSummary& l = *s.tick_lateness;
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
  auto id = [](const std::optional<DiagId>& i) -> ReportJson {
    return i ? ReportJson(std::string(Info(*i).name)) : ReportJson(nullptr);
  };
  j["why_id"] = id(s.why_id);
  ReportJson ids = ReportJson::array();
  for (size_t i = 0; i < s.notes.size(); ++i)
    ids.push_back(id(i < s.note_ids.size() ? s.note_ids[i] : std::nullopt));
  j["note_ids"] = std::move(ids);
}

}  // namespace

namespace {
// Handled failures named on the summary's first line, at most.
constexpr size_t kFailuresShown = 3;

size_t HandledFailures(const RunSummary& s) {
  return static_cast<size_t>(
      std::count_if(s.failures.begin(), s.failures.end(),
                    [](const host::CommandFailure& f) { return f.handled; }));
}

// One contact of the summary: "contact t=4.46 s: person p1, robot at 0.50 m/s
// (a collision)" or "…, robot standing".
std::string ContactLine(const sim::SimEvent& c) {
  if (c.kind == sim::SimEvent::Kind::Collision)
    return fmt::format("contact t={:.2f} s: {}, robot at {:.2f} m/s (a collision)", c.t, c.what,
                       c.speed);
  return fmt::format("contact t={:.2f} s: {}, robot standing", c.t, c.what);
}
}  // namespace

std::string FormatSummary(const RunSummary& s) {
  std::string out = s.completed ? "completed" : "not completed: " + s.why;
  if (const size_t n = HandledFailures(s); n > 0) {
    // "completed, 1 failure handled at 5:1 [RunTurnNoRoom]"
    out += fmt::format(", {} failure{} handled at ", n, n == 1 ? "" : "s");
    size_t shown = 0;
    for (const host::CommandFailure& f : s.failures) {
      if (!f.handled) continue;
      if (shown == kFailuresShown) {
        out += ", …";
        break;
      }
      out += (shown++ > 0 ? ", " : "") + f.where;
      if (f.id) out += fmt::format(" [{}]", Info(*f.id).name);
    }
  }
  if (s.model_degraded) out += " (robot model degraded)";
  if (!s.has_truth) {
    out += fmt::format(
        "\n  robot {} over {} (no ground truth: odometry figures, collisions not known)\n"
        "  time {:.2f} s, odometry distance {:.2f} m, final odometry pose ({:.2f}, {:.2f}, "
        "{:.1f}°)\n"
        "  max deviation from the reference path {:.3f} m (odometry)\n",
        s.robot, s.world, s.sim_time, s.distance, s.final_pose.x, s.final_pose.y,
        s.final_pose.h * kDegPerRad, s.max_deviation);
  } else {
    out += fmt::format(
        "\n  robot {} in world {}\n  sim time {:.2f} s, distance {:.2f} m, final pose ({:.2f}, "
        "{:.2f}, {:.1f}°)\n"
        "  max deviation from the reference path {:.3f} m (true pose; estimated {:.3f} m), "
        "collisions {}\n",
        s.robot, s.world, s.sim_time, s.distance, s.final_pose.x, s.final_pose.y,
        s.final_pose.h * kDegPerRad, s.max_deviation, s.max_estimated_deviation, s.collisions);
  }
  if (s.model_degraded) {
    out += fmt::format(
        "  robot model {} is degraded: {} problem{}; the conservative envelope applies (speed at "
        "most {} m/s)\n",
        s.model_file, s.model_reasons.size(), s.model_reasons.size() == 1 ? "" : "s",
        s.model_max_speed);
    for (const ModelReason& r : s.model_reasons) {
      out += r.line > 0 ? fmt::format("    line {}:{}: {} [{}]\n", r.line, r.col, r.message,
                                      Info(r.id).name)
                        : fmt::format("    {} [{}]\n", r.message, Info(r.id).name);
    }
  }
  for (const sim::SimEvent& c : s.contacts) out += "  " + ContactLine(c) + "\n";
  out += fmt::format("  commands started {}, ended {} ({} failed)\n", s.commands_started,
                     s.commands_ended, s.commands_failed);
  for (const host::CommandFailure& f : s.failures) {
    std::string how;
    if (f.handled) {
      how = fmt::format("handled by the task (it reads `{}`)", f.variable);
    } else if (f.fault) {
      how = "a fault of the robot, which ends the run whatever the task reads";
    } else {
      how = f.variable.empty() ? "the task cannot read it (not bound)"
                               : fmt::format("the task never reads `{}`", f.variable);
      if (f.ended_run)
        how += fmt::format(
            ", so the run ended on it; to handle it, bind it (`ok = {}(...)`) and read `ok`",
            f.command);
    }
    out += fmt::format("  failed at {} `{}`{}: {}\n", f.where, f.command,
                       f.id ? fmt::format(" [{}]", Info(*f.id).name) : "", how);
  }
  for (const auto& g : s.unfired_guards) out += "  guard at " + g + " never fired\n";
  for (const auto& n : s.notes) out += "  note " + n + "\n";
  return out + LatenessLines(s);
}

// The report (--report, ilmr-mcp's simulate_task): nlohmann-json, keys in
// this order, figures rounded as the text summary rounds them.
std::string PathsFolder(const RunOptions& opts) {
  if (!opts.paths_dir.empty()) return opts.paths_dir;
  if (!opts.skill_dirs.empty())
    return (std::filesystem::path(opts.skill_dirs.front()) / "paths").string();
  return {};
}

std::string ShownPaths(const RunOptions& opts, std::string text) {
  for (const auto& [written, recorded] : opts.shown_paths) {
    if (written.empty()) continue;
    for (size_t at = text.find(written); at != std::string::npos;
         at = text.find(written, at + recorded.size()))
      text.replace(at, written.size(), recorded);
  }
  return text;
}

std::string FormatReportJson(const RunSummary& s, const RunOptions& opts) {
  ReportJson j;
  j["completed"] = s.completed;
  if (s.has_truth) j["stalled"] = s.stalled;
  j["why"] = s.why;
  j["task"] = ShownPaths(opts, opts.task);
  j["robot"] = s.robot;
  j["model"] = ModelJson(s);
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
    ReportJson contacts = ReportJson::array();
    for (const sim::SimEvent& c : s.contacts) {
      contacts.push_back({{"t", Fixed(c.t, 2)},
                          {"what", c.what},
                          {"speed_mps", Fixed(c.speed, 2)},
                          {"collision", c.kind == sim::SimEvent::Kind::Collision}});
    }
    j["contacts"] = std::move(contacts);
    j["max_deviation_m"] = Fixed(s.max_deviation, 4);
    j["max_estimated_deviation_m"] = Fixed(s.max_estimated_deviation, 4);
  }
  j["commands_started"] = s.commands_started;
  j["commands_ended"] = s.commands_ended;
  j["commands_failed"] = s.commands_failed;
  ReportJson failures = ReportJson::array();
  for (const host::CommandFailure& f : s.failures) {
    failures.push_back({{"at", f.where},
                        {"command", f.command},
                        {"variable", f.variable},
                        {"id", f.id ? ReportJson(std::string(Info(*f.id).name)) : nullptr},
                        {"note", f.note},
                        {"handled", f.handled},
                        {"fault", f.fault},
                        {"ended_run", f.ended_run}});
  }
  j["failures"] = std::move(failures);
  j["failures_handled"] = HandledFailures(s);
  j["notes"] = s.notes;
  j["guards_never_fired"] = s.unfired_guards;
  AddDiagIds(j, s);
  AddLateness(j, s);
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace ilmr::tools
