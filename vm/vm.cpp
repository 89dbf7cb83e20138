// The scheduler's frame (vm.h explains one tick): loading a program, the
// tick itself, the end rule (complete or stalled), incremental programs and
// outside control, and the trace. The rest of the scheduler is split by
// what it does: fibers and guard scopes (vm_fibers.cpp), commands, the
// movement lock and variables (vm_commands.cpp), break, stop/cont and
// priority (vm_control.cpp); the opcodes run in dispatch.cpp.
#include "vm/vm.h"

#include <fmt/format.h>

#include <algorithm>

#include "grammar/diagnostics.h"
#include "vm/vm_internal.h"

namespace ilmr {

using vm_detail::Alive;
using vm_detail::kStackCapacity;

Vm::Vm(const CommandRegistry& registry, VmConfig config)
    : registry_(registry),
      config_(config),
      dt_(1.0 / (config.tick_hz > 0 ? config.tick_hz : limits::kTickHz)) {
  scratch_.stack.resize(kStackCapacity);
}

Vm::~Vm() = default;

void Vm::Load(const Program& program, ProgramTrust trust) {
  prog_ = &program;
  trusted_ = trust == ProgramTrust::Verified;
  vars_.assign(program.variables.size(), VarFields{});
  readings_.clear();
  guard_reads_.clear();
  if (program.main_block >= program.blocks.size()) {
    TraceTask(EventKind::RuntimeError,
              [](Event& e) { SetError(e, RunError(DiagId::RunNoMainBlock)); });
    finished_ = true;
    return;
  }
  TraceTask(EventKind::TaskStarted,
            [&](Event& e) { e.pos = program.blocks[program.main_block].pos; });
  main_fiber_ = NewFiber(kNone, program.main_block, program.blocks[program.main_block].entry);
}

void Vm::Tick() {
  if (prog_ == nullptr || finished_) return;
  ++tick_;
  ++run_ticks_;
  TickCommands();
  if (!readings_.empty()) RefreshReadings();
  RunFibers();
  // Guards whose scope has no other work get their last evaluation and are
  // dropped; what that completes (an iteration, a skill call) goes on in
  // the same tick.
  for (uint32_t round = 0; round < kMaxGuardRounds && DropIdleGuards(); ++round) RunFibers();
  GrantLock();
  Compact();
  if (!config_.live) CheckEnd();
}

bool Vm::Run(uint64_t max_ticks) {
  for (uint64_t i = 0; i < max_ticks && !finished_; ++i) Tick();
  return finished_;
}

std::optional<uint32_t> Vm::FindVariable(std::string_view name) const {
  if (prog_ == nullptr) return std::nullopt;
  for (uint32_t i = 0; i < prog_->variables.size(); ++i) {
    if (prog_->variables[i] == name) return i;
  }
  return std::nullopt;
}

std::vector<const CommandRecord*> Vm::CommandList() const {
  std::vector<const CommandRecord*> out;
  for (const auto& r : cmds_)
    if (Alive(*r)) out.push_back(r.get());
  return out;
}

size_t Vm::LiveFibers() const {
  return static_cast<size_t>(std::count_if(live_.begin(), live_.end(), [this](uint32_t id) {
    return fibers_[id]->state != FiberState::Complete;
  }));
}

// ---- the end rule -------------------------------------------------------------

void Vm::CheckEnd() {
  if (main_fiber_ == kNone) return;
  if (fibers_[main_fiber_]->state == FiberState::Complete) {
    finished_ = true;
    TraceTask(EventKind::TaskEnded, [](Event& e) { e.detail = "every block is complete"; });
    return;
  }
  // A stall: nothing can change any more (no variable written in this
  // tick's pass, no command that can make progress, no cursor that can go
  // on or is on a timer or an init) while a cursor waits on a variable.
  if (writes_in_pass_) return;
  if (!stopped_ && alive_cmds_ > 0) return;
  for (const auto& r : cmds_) {
    if (!Alive(*r)) continue;
    // While stopped, a suspended movement and held requests wait for a
    // `cont` that nothing left can give; anything else still runs.
    if (!stopped_ || (!r->is_movement && r->state == CommandState::Running && !Held(*r))) return;
  }
  const Fiber* waiting = nullptr;
  for (uint32_t id : live_) {
    const Fiber& f = *fibers_[id];
    switch (f.state) {
      case FiberState::Runnable:
      case FiberState::WaitTime:
      case FiberState::Dying:
        return;
      case FiberState::WaitCmd:
        if (!stopped_) return;
        break;
      case FiberState::Join:
        if (f.pending == 0) return;
        break;
      case FiberState::WaitVar:
        if (waiting == nullptr) waiting = &f;
        break;
      default:
        break;
    }
  }
  if (waiting == nullptr && !stopped_) return;  // only guards left: dropped next tick
  finished_ = true;
  stalled_ = true;
  // The stall is kept (stall_pos_, stall_detail_) whether or not a sink
  // wants the event.
  if (waiting != nullptr) {
    const std::string& var = prog_->variables[waiting->wait_var];
    stall_pos_ = PosAt(*prog_, waiting->wait_pc, prog_->blocks[waiting->first_block].pos);
    stall_detail_ =
        fmt::format("wait({}) waits for `{}`, which nothing running or armed can set", var, var);
    if (stopped_) stall_detail_ += "; the task is stopped and nothing left can `cont`";
    TraceFiber(EventKind::TaskStalled, *waiting, [&](Event& e) {
      e.pos = stall_pos_;
      e.subject = "wait";
      e.var = var;
      e.detail = stall_detail_;
    });
  } else {
    stall_pos_ = stop_pos_;
    stall_detail_ = "the task is stopped and nothing left can `cont`";
    TraceTask(EventKind::TaskStalled, [&](Event& e) {
      e.pos = stall_pos_;
      e.subject = "stop";
      e.detail = stall_detail_;
    });
  }
}

// ---- incremental programs and outside control -----------------------------

void Vm::ProgramGrew(uint32_t continued, uint32_t main_continued) {
  if (prog_ == nullptr) return;
  trusted_ = false;  // the new code was not verified
  if (vars_.size() < prog_->variables.size()) vars_.resize(prog_->variables.size());
  for (uint32_t b : {continued, main_continued}) {
    if (b >= prog_->blocks.size() || prog_->blocks[b].next >= prog_->blocks.size()) continue;
    bool found = false;
    for (uint32_t id : live_) {
      Fiber& f = *fibers_[id];
      if (f.block != b || f.state == FiberState::Complete || f.state == FiberState::Dying) continue;
      found = true;
      // A parked cursor goes on; a busy one follows `next` when it gets there.
      if (f.state == FiberState::CursorDone) CursorDone(f);
    }
    // No fiber there: if one already ran the block to its end, a new
    // top-level fiber runs the joined code; if none got there yet, the one
    // that does will follow `next`.
    bool ran = b < block_entered_.size() && block_entered_[b];
    if (!found && ran && b != main_continued && main_fiber_ != kNone) {
      uint32_t nb = prog_->blocks[b].next;
      NewFiber(main_fiber_, nb, prog_->blocks[nb].entry);
    }
  }
}

void Vm::OutsideStop() {
  DoStop();
}
void Vm::OutsideCont() {
  DoCont();
}

void Vm::OutsideBreak(std::string_view name) {
  if (name.empty()) {
    DoBreakAll(kNone);
  } else {
    DoBreakName(kNone, name);
  }
}

void Vm::EmitInput(bool accepted, std::string detail, SourcePos pos) {
  TraceTask(accepted ? EventKind::InputAccepted : EventKind::InputRejected, [&](Event& e) {
    e.pos = pos;
    e.detail = std::move(detail);
  });
}

// ---- trace --------------------------------------------------------------------

void Vm::Emit(Event e) {
  if (!Tracing(e.kind)) return;
  e.tick = tick_;
  trace_->OnEvent(e);
}

SourcePos Vm::StmtPos(const Fiber& f, uint32_t pc) const {
  return PosAt(*prog_, pc, prog_->blocks[f.block].pos);
}

void Vm::NoteNegativeWait(const Fiber& f, uint32_t pc, double seconds) {
  TraceFiber(EventKind::CommandNote, f, [&](Event& e) {
    e.pos = StmtPos(f, pc);
    e.subject = "wait";
    SetError(e, RunError(DiagId::RunWaitNegative, fmt::format("{:g}", seconds)));
  });
}

std::string Vm::BlockLabel(uint32_t block) const {
  uint32_t s = prog_->blocks[block].label;
  return s < prog_->strings.size() ? prog_->strings[s] : std::string("block");
}

Event Vm::TaskEvent(EventKind kind) const {
  Event e;
  e.tick = tick_;
  e.kind = kind;
  return e;
}

Event Vm::FiberEvent(EventKind kind, const Fiber& f) const {
  Event e = TaskEvent(kind);
  e.pos = prog_->blocks[f.first_block].pos;
  e.fiber = f.id;
  e.subject = BlockLabel(f.first_block);
  if (const std::string* var =
          BoundName(f.binding >= 0 ? f.binding : prog_->blocks[f.first_block].binding))
    e.var = *var;
  return e;
}

Event Vm::CommandEvent(EventKind kind, const CommandRecord& rec) const {
  const CallSite& s = prog_->sites[rec.site];
  Event e = TaskEvent(kind);
  e.pos = s.pos;
  e.fiber = rec.fiber;
  e.site = rec.site;
  e.subject = std::string(Spec(s.command).name);
  if (const std::string* var = BoundName(s.binding)) e.var = *var;
  return e;
}

}  // namespace ilmr
