// LiveRobot (live_robot.h): the simulated robot behind the live interpreter,
// on the host's RobotStack.
#include "tools/live/live_robot.h"

#include <fmt/format.h>

#include <cmath>
#include <ostream>

#include "bytecode/compile.h"
#include "frontend/lexer_directive.h"
#include "grammar/ascii.h"
#include "grammar/command_catalog.h"
#include "grammar/limits.h"
#include "host/sim_body.h"
#include "simulator/simulator.h"
#include "simulator/world.h"
#include "tools/ilmrc_driver.h"
#include "tools/live/limits.h"

namespace ilmr::live {

struct LiveRobot::Parts {
  Parts(sim::World w, const RobotModel& m, uint64_t seed, const std::vector<sim::Fault>& faults)
      : body(std::move(w), m, {.seed = seed}), stack(body, m, {.hal = {}, .live = true}) {
    for (const sim::Fault& f : faults) body.Sim().InjectFault(f);
  }
  host::SimBody body;
  host::RobotStack stack;
  std::unique_ptr<LiveSession> session;
};

namespace {

std::string_view StateName(CommandState s) {
  return NameIn(kCommandStateNames, s);
}

}  // namespace

std::unique_ptr<LiveRobot> LiveRobot::Create(const LiveOptions& opts, std::ostream& err,
                                             std::string& error) {
  SourceManager sm;
  DiagnosticEngine diags;
  std::string task_text;
  if (!opts.task.empty()) {
    auto text = ReadFile(opts.task);
    if (!text) {
      error = fmt::format("cannot read `{}`: {}", opts.task, text.error());
      return nullptr;
    }
    task_text = std::move(*text);
  }
  tools::DriverOptions dopts{opts.robot, opts.skill_dirs, opts.stdlib};
  std::optional<TaskSetup> setup =
      LoadTaskSetup(tools::PipelineOptions(dopts, Stage::Program), task_text, sm, diags);
  for (const auto& d : diags.All()) err << FormatText(sm, d) << '\n';
  if (!setup) return error = "cannot load the robot model", nullptr;
  if (diags.HasErrors()) return error = "errors in the skill libraries", nullptr;
  std::string world_name = opts.world;
  if (world_name.empty()) world_name = LeadingDirective(task_text, "world");
  if (world_name.empty()) world_name = sim::kDefaultWorld;
  sim::World world;
  if (!sim::LoadWorldFor(world_name, setup->model, world, err))
    return error = fmt::format("cannot load world `{}`", world_name), nullptr;

  std::unique_ptr<LiveRobot> robot(new LiveRobot());
  robot->parts_ = std::make_unique<Parts>(std::move(world), setup->model, opts.seed, opts.faults);
  Parts& p = *robot->parts_;
  p.session = std::make_unique<LiveSession>(p.stack.Machine(), std::move(*setup));
  robot->session_ = p.session.get();
  robot->session_->Machine().SetTrace(robot.get());
  if (!task_text.empty()) {
    LineResult r = robot->session_->FeedTask(task_text);
    if (r.status != LineStatus::Accepted) {
      for (const auto& d : r.diagnostics) {
        std::string line = FormatText(robot->Sources(), d);
        // The fragment is named <live>; the user knows it as the file.
        if (line.rfind("<live>:", 0) == 0) line = opts.task + line.substr(6);
        err << line << '\n';
      }
      error = fmt::format("`{}` was rejected: {}", opts.task, r.message);
      return nullptr;
    }
  }
  return robot;
}

LiveRobot::~LiveRobot() {
  if (session_ != nullptr) session_->Machine().SetTrace(nullptr);
}

void LiveRobot::Tick() {
  parts_->stack.Step();
}

host::RestResult LiveRobot::BringToRest(host::Pacer* pacer, double max_wait) {
  return host::BringToRest(parts_->stack, pacer, max_wait);
}

double LiveRobot::Dt() const {
  return parts_->stack.Dt();
}
double LiveRobot::Now() const {
  return parts_->stack.Now();
}
uint64_t LiveRobot::TickCount() const {
  return session_->Machine().TickCount();
}

host::RobotStack& LiveRobot::Stack() {
  return parts_->stack;
}

ControlResult LiveRobot::Refused() const {
  return {false, "input refused: a `priority = highest` block is running until it completes"};
}

ControlResult LiveRobot::Stop() {
  if (!session_->Machine().AcceptsInput()) return Refused();
  session_->Machine().OutsideStop();
  return {true, {}};
}

ControlResult LiveRobot::Cont() {
  if (!session_->Machine().AcceptsInput()) return Refused();
  session_->Machine().OutsideCont();
  return {true, {}};
}

ControlResult LiveRobot::Break(const std::string& name) {
  if (!session_->Machine().AcceptsInput()) return Refused();
  session_->Machine().OutsideBreak(AsciiLower(name));
  return {true, {}};
}

LineResult LiveRobot::Feed(std::string_view line) {
  if (auto refused = RefusedWhileLatched()) return *refused;
  return session_->Feed(line);
}

LineResult LiveRobot::Load(std::string_view text) {
  if (auto refused = RefusedWhileLatched()) return *refused;
  return session_->FeedTask(text);
}

// While a protective stop is latched nothing new may start: what is fed
// now would run after a reset, which must resume nothing.
std::optional<LineResult> LiveRobot::RefusedWhileLatched() const {
  const auto& cause = parts_->stack.Hal().ProtectiveStopCause();
  if (!cause) return std::nullopt;
  DiagnosticEngine d;
  d.Emit(DiagId::RunInputRefused, SourceRange{},
         fmt::format("a protective stop is latched ({}); `reset` it first", cause->message));
  LineResult r;
  r.status = LineStatus::Rejected;
  r.diagnostics = d.All();
  r.message = "input refused: a protective stop is latched; `reset` it first";
  return r;
}

ControlResult LiveRobot::Reset() {
  if (hal::Verdict v = parts_->stack.ResetProtectiveStop(); !v) return {false, v.reason};
  return {true, {}};
}

std::vector<VariableInfo> LiveRobot::Variables() const {
  const Vm& vm = session_->Machine();
  std::vector<VariableInfo> out;
  const auto& names = session_->Prog().variables;
  for (uint32_t i = 0; i < names.size(); ++i) {
    const VarFields& f = vm.Variable(i);
    out.push_back({names[i], f.Get(Field::Status), f.Get(Field::Ok), f.Get(Field::X),
                   f.Get(Field::Y), f.Get(Field::H), f.Get(Field::Value), f.Get(Field::Dist)});
  }
  return out;
}

StatusInfo LiveRobot::Status() const {
  const Vm& vm = session_->Machine();
  const sim::Simulator& sim = parts_->body.Sim();
  const hal::Hal& hal = parts_->stack.Hal();
  StatusInfo s;
  s.tick = vm.TickCount();
  s.time = sim.Now();
  s.pose = sim.TruePose();
  s.speed = sim.Truth().speed;
  s.cmd_v = hal.LastDrive().speed;
  s.stopped = vm.Stopped();
  s.accepts_input = vm.AcceptsInput();
  s.queued = vm.QueuedMovements();
  s.held = session_->Held();
  s.collisions = sim.CollisionCount();
  if (const auto& cause = hal.ProtectiveStopCause()) s.protective_stop = cause->message;
  s.estop_pressed = sim.EStopPressed();
  const CommandRecord* holder = vm.MovementHolder();
  for (const CommandRecord* r : vm.CommandList()) {
    const CallSite& site = session_->Prog().sites[r->site];
    CommandInfo c;
    c.site = r->site;
    c.name = std::string(Spec(site.command).name);
    if (site.binding >= 0) c.var = session_->Prog().variables[static_cast<size_t>(site.binding)];
    c.state = std::string(StateName(r->state));
    c.movement = r->is_movement;
    c.holds_lock = r == holder;
    c.started_tick = r->started_tick;
    if (c.holds_lock) s.movement = c;
    s.commands.push_back(std::move(c));
  }
  s.variables = Variables();
  return s;
}

bool LiveRobot::AtRest() const {
  return parts_->stack.AtRest();
}

bool LiveRobot::Idle() const {
  const Vm& vm = session_->Machine();
  return vm.ActiveCommands() == 0 && vm.QueuedMovements() == 0;
}

int LiveRobot::AddListener(Listener l) {
  listeners_.emplace_back(next_listener_, std::move(l));
  return next_listener_++;
}

void LiveRobot::RemoveListener(int id) {
  std::erase_if(listeners_, [id](const auto& p) { return p.first == id; });
}

void LiveRobot::OnEvent(const Event& e) {
  history_.push_back(e);
  if (history_.size() > limits::kLiveEventHistory) {
    dropped_through_tick_ = history_.front().tick;
    dropped_any_ = true;
    history_.pop_front();
  }
  // A listener may remove itself (a dropped client): iterate over a copy.
  auto current = listeners_;
  for (auto& [id, l] : current) l(e);
}

std::vector<Event> LiveRobot::EventsFrom(uint64_t from_tick, bool& truncated) const {
  truncated = dropped_any_ && from_tick <= dropped_through_tick_;
  std::vector<Event> out;
  for (const Event& e : history_)
    if (e.tick >= from_tick) out.push_back(e);
  return out;
}

}  // namespace ilmr::live
