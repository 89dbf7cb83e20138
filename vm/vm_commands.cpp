// Commands (vm.h): starting a call site under the tick's start limit,
// evaluating its arguments, the movement lock (queue, grant, linking one
// movement into the next), ticking and ending commands, compaction; and the
// variables commands and opcodes write (with their trace events). The
// re-entrancy of EndCommand → GrantLock → BeginCommand is stated in vm.h.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "bytecode/reads.h"
#include "grammar/diagnostics.h"
#include "vm/vm_internal.h"

namespace ilmr {

using vm_detail::Alive;

// ---- commands ---------------------------------------------------------------

bool Vm::StartAllowed(const Fiber& f, uint32_t site) {
  if (starts_tick_ != tick_) {
    starts_tick_ = tick_;
    starts_ = 0;
  }
  if (starts_ < config_.max_starts_per_tick) {
    ++starts_;
    return true;
  }
  if (start_limit_tick_ != tick_) {
    start_limit_tick_ = tick_;
    if (start_limit_ticks_++ == 0) {
      TraceTask(EventKind::CommandNote, [&](Event& e) {
        const CallSite& s = prog_->sites[site];
        e.pos = s.pos;
        e.fiber = f.id;
        e.site = site;
        e.subject = std::string(Spec(s.command).name);
        SetError(e, RunError(DiagId::RunCommandStartLimit, config_.max_starts_per_tick));
      });
    }
  }
  return false;
}

void Vm::StartSite(Fiber& f, uint32_t site, bool wait) {
  const CallSite& s = prog_->sites[site];
  auto owned = std::make_unique<CommandRecord>();
  CommandRecord& rec = *owned;
  rec.site = site;
  rec.fiber = f.id;
  rec.is_movement = s.command < CommandId::kCount && Spec(s.command).movement;
  rec.seq = next_seq_++;
  cmds_.push_back(std::move(owned));
  ++alive_cmds_;
  ++f.pending;
  if (wait) {
    f.state = FiberState::WaitCmd;
    f.wait_cmd = &rec;
  }
  if (auto v = BoundVar(s.binding)) ClearVar(*v);
  rec.cmd = registry_.Create(s);
  if (rec.cmd == nullptr) {
    CommandNote(rec, RunError(DiagId::RunNoImplementation, Spec(s.command).name));
    EndCommand(rec, Outcome::Failed, false);
    return;
  }
  rec.movement = rec.cmd->AsMovement();
  if (rec.is_movement && (stopped_ || lock_holder_ != nullptr || !lock_queue_.empty())) {
    rec.state = CommandState::Queued;
    lock_queue_.push_back(&rec);
    TraceCommand(EventKind::CommandQueued, rec);
  } else if (stopped_ && Held(rec)) {
    rec.state = CommandState::PendingStart;
    TraceCommand(EventKind::CommandQueued, rec);
  } else {
    BeginCommand(rec);
  }
}

bool Vm::EvalArgs(CommandRecord& rec) {
  const CallSite& s = prog_->sites[rec.site];
  const Fiber& owner = *fibers_[rec.fiber];
  rec.args.clear();
  rec.args.reserve(s.args.size());
  for (const SiteArg& a : s.args) {
    ArgValue v;
    v.param = a.param;
    v.index = a.index;
    v.name = a.word;
    switch (a.kind) {
      case SiteArg::Kind::Const:
        v.number = a.number;
        break;
      case SiteArg::Kind::Expr: {
        Error err;
        if (!EvalExpr(a.index, owner, v.number, err)) {
          err.message = fmt::format("argument {}: {}", a.param + 1, err.message);
          CommandNote(rec, err);
          return false;
        }
        break;
      }
      case SiteArg::Kind::Variable:
        v.kind = ArgValue::Kind::Variable;
        if (a.index < vars_.size()) v.var = vars_[a.index];
        break;
      case SiteArg::Kind::Local:
        v.number = a.index < owner.locals.size() ? owner.locals[a.index] : 0;
        break;
      case SiteArg::Kind::Word:
        v.kind = ArgValue::Kind::Word;
        break;
      case SiteArg::Kind::Device:
        v.kind = ArgValue::Kind::Device;
        v.device = static_cast<int32_t>(a.index);
        break;
    }
    rec.args.push_back(v);
  }
  return true;
}

bool Vm::EvalExpr(uint32_t entry, const Fiber& owner, double& out, Error& err) {
  scratch_.pc = entry;
  scratch_.sp = 0;
  scratch_.state = FiberState::Runnable;
  scratch_.budget_tick = tick_;
  scratch_.budget_used = 0;
  scratch_.locals = owner.locals;
  ExecStatus st = Execute(scratch_);
  if (st == ExecStatus::Returned) {
    out = ret_value_;
    return true;
  }
  err = st == ExecStatus::Error
            ? std::move(exec_error_)
            : RunError(DiagId::RunOpcodeInExpression, "a suspending instruction");
  return false;
}

void Vm::BeginCommand(CommandRecord& rec) {
  if (!EvalArgs(rec)) {
    TraceCommand(EventKind::RuntimeError, rec, [this, &rec](Event& e) {
      SetError(e, RunError(DiagId::RunArgumentsFailed, Spec(prog_->sites[rec.site].command).name));
    });
    EndCommand(rec, Outcome::Failed, false);
    return;
  }
  rec.state = CommandState::Running;
  rec.started_tick = tick_;
  if (rec.is_movement) {
    lock_holder_ = &rec;
    TraceCommand(EventKind::CommandGotLock, rec);
  }
  TraceCommand(EventKind::CommandStarted, rec);
  CommandContext ctx(*this, rec);
  AfterStatus(rec, rec.cmd->Start(ctx));
}

void Vm::AfterStatus(CommandRecord& rec, CommandStatus s) {
  if (s == CommandStatus::Done) EndCommand(rec, Outcome::Done, false);
  if (s == CommandStatus::Failed) EndCommand(rec, Outcome::Failed, false);
}

void Vm::GrantLock() {
  if (stopped_ || killing_ > 0 || granting_) return;
  granting_ = true;
  while (lock_holder_ == nullptr && !lock_queue_.empty()) {
    CommandRecord* next = lock_queue_.front();
    lock_queue_.pop_front();
    BeginCommand(*next);
  }
  granting_ = false;
}

void Vm::TryLink(CommandRecord& running) {
  if (lock_queue_.empty() || running.movement == nullptr) return;
  double left = running.movement->RemainingPath();
  if (!(left <= config_.link_distance)) return;
  CommandRecord& next = *lock_queue_.front();
  if (next.movement == nullptr || !EvalArgs(next)) return;
  Handover h{running.movement->FinalPose(), left};
  CommandContext next_ctx(*this, next);
  if (!next.movement->CanLinkFrom(h, next_ctx)) return;
  CommandContext ctx(*this, running);
  if (!running.movement->HandOver(*next.movement, ctx)) return;
  next.linked = true;
  next.handover = h;
  TraceCommand(EventKind::CommandLinked, running, [&](Event& e) {
    e.has_value = true;
    e.value = left;
    e.detail = fmt::format("to `{}`", Spec(prog_->sites[next.site].command).name);
  });
  EndCommand(running, Outcome::Done, false);
}

void Vm::TickCommands() {
  size_t n = cmds_.size();
  for (size_t i = 0; i < n; ++i) {
    CommandRecord& rec = *cmds_[i];
    if (rec.state != CommandState::Running || rec.started_tick == tick_) continue;
    if (&rec == lock_holder_) {
      TryLink(rec);
      if (rec.state != CommandState::Running) continue;
    }
    CommandContext ctx(*this, rec);
    CommandStatus s = rec.cmd->Tick(ctx);
    if (s != CommandStatus::Running) AfterStatus(rec, s);
  }
}

void Vm::EndCommand(CommandRecord& rec, Outcome outcome, bool halt) {
  if (!Alive(rec)) return;
  bool started = rec.state == CommandState::Running || rec.state == CommandState::Suspended;
  if (halt && started) {
    CommandContext ctx(*this, rec);
    rec.cmd->Halt(ctx);
  }
  if (rec.state == CommandState::Queued) {
    auto it = std::find(lock_queue_.begin(), lock_queue_.end(), &rec);
    if (it != lock_queue_.end()) lock_queue_.erase(it);
  }
  rec.state = CommandState::Ended;
  --alive_cmds_;
  ++ended_since_compact_;
  first_ended_seq_ = std::min(first_ended_seq_, rec.seq);
  const CallSite& s = prog_->sites[rec.site];
  if (auto b = BoundVar(s.binding)) {
    VarFields& v = vars_[*b];
    v.Set(Field::Status, 1);
    v.Set(Field::Ok, static_cast<double>(outcome));
    if (in_pass_) writes_in_pass_ = true;
    if (outcome == Outcome::Done && rec.cmd != nullptr) {
      CommandContext ctx(*this, rec);
      if (rec.cmd->Rereads(ctx)) KeepReading(rec, *b);
    }
  }
  TraceCommand(EventKind::CommandEnded, rec, [&](Event& e) { e.outcome = outcome; });
  Fiber& f = *fibers_[rec.fiber];
  if (f.wait_cmd == &rec) f.wait_cmd = nullptr;
  if (lock_holder_ == &rec) {
    lock_holder_ = nullptr;
    GrantLock();
  }
  ChildDone(rec.fiber);
}

// Drops ended command records and completed fibers at the end of a tick,
// at a cost proportional to what ended: the records are erased from the
// earliest ended one on (cmds_ is in start order, found by binary search),
// and only when that tail is short beside what ended or the ended records
// are a good part of the list (ticking skips ended records until then), so
// a command ending among 10,000 running ones does not move all of them.
void Vm::Compact() {
  if (ended_since_compact_ > 0) {
    auto first = std::lower_bound(cmds_.begin(), cmds_.end(), first_ended_seq_,
                                  [](const auto& r, uint64_t seq) { return r->seq < seq; });
    const auto tail = static_cast<size_t>(cmds_.end() - first);
    if (tail <= 8 * ended_since_compact_ || 2 * ended_since_compact_ >= alive_cmds_) {
      cmds_.erase(std::remove_if(first, cmds_.end(), [](const auto& r) { return !Alive(*r); }),
                  cmds_.end());
      ended_since_compact_ = 0;
      first_ended_seq_ = UINT64_MAX;
    }
  }
  if (completed_since_compact_ == 0) return;
  completed_since_compact_ = 0;
  std::erase_if(live_, [this](uint32_t id) {
    if (fibers_[id]->state != FiberState::Complete || id == main_fiber_) return false;
    free_fibers_.push_back(id);
    return true;
  });
}

// ---- variables ----------------------------------------------------------------

// ---- live readings -------------------------------------------------------------

void Vm::KeepReading(CommandRecord& rec, uint32_t var) {
  DropReading(var);
  auto r = std::make_unique<LiveReading>();
  r->var = var;
  r->rec.site = rec.site;
  r->rec.fiber = rec.fiber;
  r->rec.args = rec.args;
  r->rec.state = CommandState::Queued;  // its own instance starts at the first watch
  readings_.push_back(std::move(r));
}

// Before the fibers run, so a pending guard sees the newest reading.
void Vm::RefreshReadings() {
  watched_.clear();
  for (uint32_t id : live_) {
    const Fiber& f = *fibers_[id];
    if (f.state != FiberState::Poll || f.guard_fired) continue;
    if (f.block >= guard_reads_.size()) guard_reads_.resize(prog_->blocks.size());
    if (f.block >= guard_reads_.size()) continue;
    auto& reads = guard_reads_[f.block];
    if (!reads) reads = GuardReads(*prog_, f.block);
    watched_.insert(watched_.end(), reads->begin(), reads->end());
  }
  std::erase_if(readings_, [this](const std::unique_ptr<LiveReading>& r) {
    CommandRecord& rec = r->rec;
    if (std::find(watched_.begin(), watched_.end(), r->var) == watched_.end()) {
      // Nothing watches it now: it stops reading (a guard that is armed
      // again later starts it afresh).
      rec.cmd.reset();
      rec.state = CommandState::Queued;
      return false;
    }
    CommandContext ctx(*this, rec);
    CommandStatus st;
    if (rec.state == CommandState::Queued) {
      rec.cmd = registry_.Create(prog_->sites[rec.site]);
      if (rec.cmd == nullptr) return true;
      rec.state = CommandState::Running;
      st = rec.cmd->Start(ctx);
    } else {
      st = rec.cmd->Tick(ctx);
    }
    return st == CommandStatus::Failed;
  });
}

void Vm::ClearVar(uint32_t v) {
  DropReading(v);
  vars_[v] = VarFields{};
  if (in_pass_) writes_in_pass_ = true;
}

void Vm::SetVar(uint32_t v, Field field, double value, SourcePos pos, uint32_t fiber) {
  vars_[v].Set(field, value);
  if (in_pass_) writes_in_pass_ = true;
  TraceTask(EventKind::VariableWritten, [&](Event& e) {
    e.pos = pos;
    e.fiber = fiber;
    e.subject = prog_->variables[v];
    e.detail = std::string(FieldName(field));
    e.has_value = true;
    e.value = value;
  });
}

bool Vm::VarsEqual(uint32_t a, uint32_t b) const {
  const VarFields& x = vars_[a];
  const VarFields& y = vars_[b];
  if (x.has_place && y.has_place) {
    return std::hypot(x.place_x - y.place_x, x.place_y - y.place_y) <= config_.pose_tolerance;
  }
  if (x.has_pose && y.has_pose) {
    double d = std::hypot(x.Get(Field::X) - y.Get(Field::X), x.Get(Field::Y) - y.Get(Field::Y));
    return d <= config_.pose_tolerance;
  }
  return x.Get(Field::Value) == y.Get(Field::Value);
}

void Vm::WriteField(CommandRecord& rec, Field field, double value) {
  const CallSite& s = prog_->sites[rec.site];
  const auto bound = BoundVar(s.binding);
  if (!bound) return;
  const uint32_t v = *bound;
  if (field == Field::X || field == Field::Y || field == Field::H) vars_[v].has_pose = true;
  if (config_.trace_command_writes) {
    SetVar(v, field, value, s.pos, rec.fiber);
  } else {
    vars_[v].Set(field, value);
    if (in_pass_) writes_in_pass_ = true;
  }
}

void Vm::WritePlace(CommandRecord& rec, double x, double y) {
  const auto bound = BoundVar(prog_->sites[rec.site].binding);
  if (!bound) return;
  VarFields& v = vars_[*bound];
  v.has_place = true;
  v.place_x = x;
  v.place_y = y;
}

bool Vm::WriteNamed(CommandRecord& rec, std::string_view name, Field field, double value) {
  const auto& names = prog_->variables;
  for (size_t i = 0; i < names.size() && i < vars_.size(); ++i) {
    if (names[i] != name) continue;
    const auto v = static_cast<uint32_t>(i);
    if (field == Field::X || field == Field::Y || field == Field::H) vars_[v].has_pose = true;
    SetVar(v, field, value, prog_->sites[rec.site].pos, rec.fiber);
    return true;
  }
  return false;
}

void Vm::CommandNote(CommandRecord& rec, const Error& note) {
  TraceCommand(EventKind::CommandNote, rec, [&](Event& e) { SetError(e, note); });
}

}  // namespace ilmr
