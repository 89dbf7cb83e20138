// The scheduler around the dispatch loop (vm.h explains one tick): fibers
// and their completion, commands and the movement lock, linking, the end
// rule. The opcodes themselves run in dispatch.cpp.
#include "vm/vm.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "grammar/diagnostics.h"

namespace ilmr {
namespace {

constexpr uint32_t kNone = UINT32_MAX;
// Initial value stack of a fiber; Execute grows it up to limits::kMaxStackDepth.
constexpr uint32_t kStackCapacity = 16;

bool Alive(const CommandRecord& r) {
  return r.state != CommandState::Ended;
}

}  // namespace

Vm::Vm(const CommandRegistry& registry, VmConfig config)
    : registry_(registry), config_(config), dt_(1.0 / (config.tick_hz > 0 ? config.tick_hz : 100)) {
  scratch_.stack.resize(kStackCapacity);
}

Vm::~Vm() = default;

void Vm::Load(const Program& program, ProgramTrust trust) {
  prog_ = &program;
  trusted_ = trust == ProgramTrust::Verified;
  vars_.assign(program.variables.size(), VarFields{});
  if (program.main_block >= program.blocks.size()) {
    Event e;
    e.kind = EventKind::RuntimeError;
    e.detail = "program has no main block";
    Emit(std::move(e));
    finished_ = true;
    return;
  }
  Event e;
  e.kind = EventKind::TaskStarted;
  e.pos = program.blocks[program.main_block].pos;
  Emit(std::move(e));
  main_fiber_ = NewFiber(kNone, program.main_block, program.blocks[program.main_block].entry);
}

void Vm::Tick() {
  if (prog_ == nullptr || finished_) return;
  ++tick_;
  ++run_ticks_;
  TickCommands();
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

// ---- fibers -----------------------------------------------------------------

uint32_t Vm::NewFiber(uint32_t parent, uint32_t block, uint32_t entry, int32_t binding) {
  uint32_t id;
  if (!free_fibers_.empty()) {
    id = free_fibers_.back();
    free_fibers_.pop_back();
  } else {
    id = static_cast<uint32_t>(fibers_.size());
    fibers_.push_back(std::make_unique<Fiber>());
    fibers_.back()->stack.resize(kStackCapacity);
  }
  Fiber& f = *fibers_[id];
  uint32_t gen = f.gen + 1;
  std::vector<double> stack = std::move(f.stack);
  std::vector<double> locals = std::move(f.locals);
  f = Fiber{};
  f.stack = std::move(stack);
  f.locals = std::move(locals);
  f.locals.clear();
  // A skill's parameters are visible to every block nested in its call (the
  // call's own fiber gets them in CallSkill, after this copy).
  if (parent != kNone)
    f.locals.assign(fibers_[parent]->locals.begin(), fibers_[parent]->locals.end());
  f.id = id;
  f.gen = gen;
  f.parent = parent;
  f.block = block;
  f.first_block = block;
  MarkEntered(block);
  f.pc = entry;
  f.binding = binding;
  if (parent != kNone) {
    Fiber& p = *fibers_[parent];
    ++p.pending;
    f.skill_depth = p.skill_depth;
    // Inside a while, the work is charged to the outermost enclosing while.
    const Fiber& acct = BudgetAccount(p);
    if (&acct != &p || prog_->blocks[p.first_block].kind == BlockKind::While) {
      f.budget_fiber = acct.id;
      f.budget_gen = acct.gen;
    }
  }
  live_.push_back(id);
  if (Tracing(EventKind::BlockStarted)) Emit(FiberEvent(EventKind::BlockStarted, f));
  return id;
}

void Vm::MarkEntered(uint32_t block) {
  if (!config_.live) return;
  if (block_entered_.size() <= block) block_entered_.resize(block + 1);
  block_entered_[block] = true;
}

Fiber& Vm::BudgetAccount(Fiber& f) {
  if (f.budget_fiber >= fibers_.size()) return f;
  Fiber& a = *fibers_[f.budget_fiber];
  return a.gen == f.budget_gen && a.state != FiberState::Complete ? a : f;
}

bool Vm::Ready(Fiber& f) {
  switch (f.state) {
    case FiberState::Runnable: {
      // A loop that used up its instruction budget goes on next tick.
      if (!f.budget_wait) return true;
      const Fiber& a = BudgetAccount(f);
      return a.budget_tick != tick_ || a.budget_used < config_.instructions_per_tick;
    }
    case FiberState::Poll:
      return true;
    case FiberState::WaitTime:
      return run_ticks_ >= f.wake_tick;
    case FiberState::WaitVar:
      return f.wait_var < vars_.size() && vars_[f.wait_var].Status();
    case FiberState::WaitCmd:
      return f.wait_cmd == nullptr;
    case FiberState::Join:
      return f.pending == 0;
    default:
      return false;
  }
}

void Vm::RunFiber(Fiber& f) {
  f.state = FiberState::Runnable;
  f.budget_wait = false;
  Fiber& a = BudgetAccount(f);
  if (a.budget_tick != tick_) {
    a.budget_tick = tick_;
    a.budget_used = 0;
  }
  if (Execute(f) == ExecStatus::Error) FiberError(f, std::move(exec_error_));
}

// A skill call expands in place (notes, "Skills"): the call's fiber and the
// blocks of the skill's top level run at once, before the caller's cursor
// moves on, so what they start comes before what follows the call.
void Vm::RunInPlace(uint32_t id) {
  Fiber& c = *fibers_[id];
  if (Ready(c)) RunFiber(c);
}

void Vm::RunFibers() {
  in_pass_ = true;
  writes_in_pass_ = false;
  size_t i = 0;
  for (;;) {
    for (; i < live_.size(); ++i) {
      Fiber& f = *fibers_[live_[i]];
      if (Ready(f)) RunFiber(f);
    }
    if (again_.empty()) break;
    // Two buffers swapped, so waking allocates nothing after the first ticks.
    woken_.clear();
    woken_.swap(again_);
    for (uint32_t id : woken_) {
      Fiber& f = *fibers_[id];
      f.queued_again = false;
      if (f.state == FiberState::Join && Ready(f)) RunFiber(f);
    }
  }
  in_pass_ = false;
}

void Vm::CursorDone(Fiber& f) {
  uint32_t next = prog_->blocks[f.block].next;
  if (next < prog_->blocks.size()) {
    MarkEntered(next);
    f.block = next;
    f.pc = prog_->blocks[next].entry;
    f.state = FiberState::Runnable;
    return;
  }
  f.state = FiberState::CursorDone;
  bool keep_open = config_.live && f.id == main_fiber_;
  if (f.pending == 0 && !keep_open) CompleteFiber(f, Outcome::Done);
}

void Vm::CompleteFiber(Fiber& f, Outcome outcome) {
  f.state = FiberState::Complete;
  ++completed_since_compact_;
  const BlockInfo& block = prog_->blocks[f.first_block];
  int32_t binding = f.binding;
  // A while that completes sets its variable itself (SetDone); one that is
  // ended gets status 1 and its outcome here.
  if (binding < 0 && block.kind == BlockKind::While && outcome != Outcome::Done)
    binding = block.binding;
  if (binding >= 0 && static_cast<size_t>(binding) < vars_.size()) {
    // A skill call's variable is written at the calling statement.
    const SourcePos at = f.call_pos.line != 0 ? f.call_pos : block.pos;
    SetVar(static_cast<uint32_t>(binding), Field::Status, 1, at, f.id);
    SetVar(static_cast<uint32_t>(binding), Field::Ok, static_cast<double>(outcome), at, f.id);
  }
  if (Tracing(EventKind::BlockEnded)) {
    Event e = FiberEvent(EventKind::BlockEnded, f);
    e.outcome = outcome;
    Emit(std::move(e));
  }
  if (priority_fiber_ == f.id) priority_fiber_ = kNone;
  ChildDone(f.parent);
}

void Vm::ChildDone(uint32_t parent) {
  if (parent == kNone) return;
  Fiber& p = *fibers_[parent];
  if (p.pending > 0) --p.pending;
  if (p.pending != 0) return;
  if (p.state == FiberState::Join && in_pass_ && !p.queued_again) {
    p.queued_again = true;
    again_.push_back(p.id);
  } else if (p.state == FiberState::CursorDone && !(config_.live && p.id == main_fiber_)) {
    CompleteFiber(p, Outcome::Done);
  }
}

// Ends f and everything under it in O(fibers + commands): live_ is in
// creation order, so one forward pass finds every descendant (a parent is
// always listed before its children); commands are ended next, then the
// fibers, children before parents.
void Vm::KillFiber(Fiber& f, Outcome outcome) {
  if (f.state == FiberState::Complete || f.state == FiberState::Dying) return;
  ++killing_;
  const uint64_t epoch = ++kill_epoch_;
  std::vector<uint32_t> doomed;
  f.state = FiberState::Dying;
  f.doomed = epoch;
  doomed.push_back(f.id);
  for (uint32_t id : live_) {
    Fiber& c = *fibers_[id];
    if (c.state == FiberState::Complete || c.state == FiberState::Dying || c.parent == kNone)
      continue;
    if (fibers_[c.parent]->doomed != epoch) continue;
    c.state = FiberState::Dying;
    c.doomed = epoch;
    doomed.push_back(id);
  }
  for (size_t i = 0; i < cmds_.size(); ++i) {
    CommandRecord& r = *cmds_[i];
    if (Alive(r) && fibers_[r.fiber]->doomed == epoch) EndCommand(r, outcome, true);
  }
  --killing_;
  for (auto it = doomed.rbegin(); it != doomed.rend(); ++it) {
    Fiber& d = *fibers_[*it];
    d.pending = 0;
    d.wait_cmd = nullptr;
    CompleteFiber(d, outcome);
  }
}

void Vm::FiberError(Fiber& f, std::string detail) {
  Event e = FiberEvent(EventKind::RuntimeError, f);
  e.pos = StmtPos(f, f.pc);
  e.outcome = Outcome::Failed;
  e.detail = std::move(detail);
  Emit(std::move(e));
  KillFiber(f, Outcome::Failed);
  GrantLock();
}

bool Vm::IsAncestor(uint32_t maybe_ancestor, uint32_t fiber) const {
  for (uint32_t p = fibers_[fiber]->parent; p != kNone; p = fibers_[p]->parent) {
    if (p == maybe_ancestor) return true;
  }
  return false;
}

uint32_t Vm::EnclosingWhile(uint32_t fiber) const {
  for (uint32_t p = fiber; p != kNone; p = fibers_[p]->parent) {
    if (prog_->blocks[fibers_[p]->block].kind == BlockKind::While) return p;
  }
  return kNone;
}

// ---- guard scope (notes, "if / while") ---------------------------------------

bool Vm::IsScope(const Fiber& f) const {
  if (f.parent == kNone) return true;  // the task
  BlockKind k = prog_->blocks[f.block].kind;
  return k == BlockKind::While || prog_->blocks[f.first_block].kind == BlockKind::Skill;
}

bool Vm::IsUnfiredGuard(const Fiber& f) const {
  return f.state == FiberState::Poll && !f.guard_fired &&
         prog_->blocks[f.first_block].kind == BlockKind::If;
}

// One pass over the fibers (creation order: parents first) gives each its
// scope, and marks a scope busy when something in it other than an unfired
// guard is pending: a cursor not past its end, a nested scope, a command
// running or queued. An unfired guard in a scope that is not busy is
// evaluated once more (it may fire: its body is new work) and otherwise
// dropped. Returns whether anything changed.
bool Vm::DropIdleGuards() {
  bool any = false;
  for (uint32_t id : live_) {
    if (IsUnfiredGuard(*fibers_[id])) {
      any = true;
      break;
    }
  }
  if (!any) return false;
  scope_of_.assign(fibers_.size(), kNone);
  scope_busy_.assign(fibers_.size(), 0);
  for (uint32_t id : live_) {
    const Fiber& f = *fibers_[id];
    if (f.state == FiberState::Complete || f.parent == kNone) continue;
    const Fiber& p = *fibers_[f.parent];
    const uint32_t scope = IsScope(p) ? p.id : scope_of_[p.id];
    scope_of_[id] = scope;
    if (scope == kNone || IsUnfiredGuard(f)) continue;
    if (IsScope(f) || f.state != FiberState::CursorDone) scope_busy_[scope] = 1;
  }
  for (const auto& r : cmds_) {
    if (!Alive(*r)) continue;
    const Fiber& owner = *fibers_[r->fiber];
    const uint32_t scope = IsScope(owner) ? owner.id : scope_of_[owner.id];
    if (scope != kNone) scope_busy_[scope] = 1;
  }
  bool changed = false;
  in_pass_ = true;
  for (size_t i = 0; i < live_.size(); ++i) {
    Fiber& g = *fibers_[live_[i]];
    if (!IsUnfiredGuard(g) || g.id >= scope_of_.size()) continue;
    const uint32_t scope = scope_of_[g.id];
    if (scope == kNone || scope_busy_[scope] != 0) continue;
    if (config_.live && scope == main_fiber_) continue;  // a live VM keeps watching
    changed = true;
    RunFiber(g);  // the last evaluation
    if (!IsUnfiredGuard(g)) continue;
    if (Tracing(EventKind::GuardDropped)) {
      Event e = FiberEvent(EventKind::GuardDropped, g);
      e.detail = "never fired; nothing else pending in its scope";
      Emit(std::move(e));
    }
    CompleteFiber(g, Outcome::None);
  }
  in_pass_ = false;
  return changed;
}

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
    if (start_limit_ticks_++ == 0 && Tracing(EventKind::CommandNote)) {
      const CallSite& s = prog_->sites[site];
      Event e;
      e.tick = tick_;
      e.kind = EventKind::CommandNote;
      e.pos = s.pos;
      e.fiber = f.id;
      e.site = site;
      e.subject = std::string(Spec(s.command).name);
      e.detail = fmt::format(fmt::runtime(Info(DiagId::RunCommandStartLimit).tmpl),
                             config_.max_starts_per_tick) +
                 " [RunCommandStartLimit]";
      Emit(std::move(e));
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
  if (s.binding >= 0 && static_cast<size_t>(s.binding) < vars_.size())
    ClearVar(static_cast<uint32_t>(s.binding));
  rec.cmd = registry_.Create(s);
  if (rec.cmd == nullptr) {
    CommandNote(rec, fmt::format("no implementation of `{}` is registered", Spec(s.command).name));
    EndCommand(rec, Outcome::Failed, false);
    return;
  }
  rec.movement = rec.cmd->AsMovement();
  if (rec.is_movement && (stopped_ || lock_holder_ != nullptr || !lock_queue_.empty())) {
    rec.state = CommandState::Queued;
    lock_queue_.push_back(&rec);
    if (Tracing(EventKind::CommandQueued)) Emit(CommandEvent(EventKind::CommandQueued, rec));
  } else if (stopped_ && Held(rec)) {
    rec.state = CommandState::PendingStart;
    if (Tracing(EventKind::CommandQueued)) Emit(CommandEvent(EventKind::CommandQueued, rec));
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
    switch (a.kind) {
      case SiteArg::Kind::Const:
        v.number = a.number;
        break;
      case SiteArg::Kind::Expr: {
        std::string err;
        if (!EvalExpr(a.index, owner, v.number, err)) {
          CommandNote(rec, fmt::format("argument {}: {}", a.param + 1, err));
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

bool Vm::EvalExpr(uint32_t entry, const Fiber& owner, double& out, std::string& err) {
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
  err = st == ExecStatus::Error ? std::move(exec_error_)
                                : std::string("argument expression did not return");
  return false;
}

void Vm::BeginCommand(CommandRecord& rec) {
  if (!EvalArgs(rec)) {
    Event e = CommandEvent(EventKind::RuntimeError, rec);
    e.detail = "its arguments could not be evaluated";
    Emit(std::move(e));
    EndCommand(rec, Outcome::Failed, false);
    return;
  }
  rec.state = CommandState::Running;
  rec.started_tick = tick_;
  if (rec.is_movement) {
    lock_holder_ = &rec;
    if (Tracing(EventKind::CommandGotLock)) Emit(CommandEvent(EventKind::CommandGotLock, rec));
  }
  if (Tracing(EventKind::CommandStarted)) Emit(CommandEvent(EventKind::CommandStarted, rec));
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
  if (Tracing(EventKind::CommandLinked)) {
    Event e = CommandEvent(EventKind::CommandLinked, running);
    e.has_value = true;
    e.value = left;
    e.detail = fmt::format("to `{}`", Spec(prog_->sites[next.site].command).name);
    Emit(std::move(e));
  }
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
  if (s.binding >= 0 && static_cast<size_t>(s.binding) < vars_.size()) {
    VarFields& v = vars_[static_cast<size_t>(s.binding)];
    v.Set(Field::Status, 1);
    v.Set(Field::Ok, static_cast<double>(outcome));
    if (in_pass_) writes_in_pass_ = true;
  }
  if (Tracing(EventKind::CommandEnded)) {
    Event e = CommandEvent(EventKind::CommandEnded, rec);
    e.outcome = outcome;
    Emit(std::move(e));
  }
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

// ---- control ----------------------------------------------------------------

void Vm::DoBreakAll(uint32_t by_fiber) {
  Event e;
  e.tick = tick_;
  e.kind = EventKind::Break;
  if (by_fiber != kNone) {
    e = FiberEvent(EventKind::Break, *fibers_[by_fiber]);
    e.pos = StmtPos(*fibers_[by_fiber], at_pc_);
  }
  e.detail = "protective stop";
  Emit(std::move(e));
  if (main_fiber_ == kNone) return;
  Fiber& m = *fibers_[main_fiber_];
  if (!config_.live) {
    KillFiber(m, Outcome::Broken);
  } else {
    ++killing_;
    for (size_t i = 0; i < live_.size(); ++i) {
      Fiber& c = *fibers_[live_[i]];
      if (c.parent == m.id) KillFiber(c, Outcome::Broken);
    }
    --killing_;
  }
  GrantLock();
}

void Vm::DoBreakName(uint32_t by_fiber, std::string_view name) {
  std::vector<CommandRecord*> cmds;
  std::vector<uint32_t> fibers;
  auto bound_to = [&](int32_t binding) {
    return binding >= 0 && static_cast<size_t>(binding) < prog_->variables.size() &&
           prog_->variables[static_cast<size_t>(binding)] == name;
  };
  for (auto& r : cmds_) {
    const CallSite& s = prog_->sites[r->site];
    if (Alive(*r) && (Spec(s.command).name == name || bound_to(s.binding))) cmds.push_back(r.get());
  }
  uint32_t w = (name == "while" && by_fiber != kNone) ? EnclosingWhile(by_fiber) : kNone;
  for (uint32_t id : live_) {
    const Fiber& f = *fibers_[id];
    if (f.state == FiberState::Complete || id == main_fiber_) continue;
    const BlockInfo& b = prog_->blocks[f.block];
    bool label = b.label < prog_->strings.size() && prog_->strings[b.label] == name;
    if (w != kNone ? id == w : (label || bound_to(b.binding) || bound_to(f.binding)))
      fibers.push_back(id);
  }
  if (cmds.empty() && fibers.empty()) {
    for (auto& r : cmds_) {
      const CallSite& s = prog_->sites[r->site];
      if (Alive(*r) && s.text < prog_->strings.size() &&
          prog_->strings[s.text].find(name) != std::string::npos)
        cmds.push_back(r.get());
    }
  }
  Event e = by_fiber != kNone ? FiberEvent(EventKind::Break, *fibers_[by_fiber]) : Event{};
  if (by_fiber != kNone) e.pos = StmtPos(*fibers_[by_fiber], at_pc_);
  e.kind = EventKind::Break;
  e.tick = tick_;
  e.subject = std::string(name);
  e.has_value = true;
  e.value = static_cast<double>(cmds.size() + fibers.size());
  Emit(std::move(e));
  ++killing_;
  for (CommandRecord* r : cmds) EndCommand(*r, Outcome::Broken, true);
  for (uint32_t id : fibers) KillFiber(*fibers_[id], Outcome::Broken);
  --killing_;
  GrantLock();
}

// `stop` pauses the robot's operation (notes, "Stopping things"): the
// running movement is suspended (a controlled standstill) and actuator and
// manipulate requests in progress are held; queued movements stay queued and
// new held requests wait. Everything else goes on: cursors, timers, guards,
// sensors, variables.
bool Vm::Held(const CommandRecord& rec) const {
  const CommandId id = prog_->sites[rec.site].command;
  return rec.is_movement || id == CommandId::Actuator || id == CommandId::Manipulate;
}

void Vm::DoStop(SourcePos pos) {
  if (stopped_) return;
  stopped_ = true;
  stop_pos_ = pos;
  Event e;
  e.tick = tick_;
  e.kind = EventKind::Stop;
  e.pos = pos;
  Emit(std::move(e));
  for (size_t i = 0; i < cmds_.size(); ++i) {
    CommandRecord& r = *cmds_[i];
    if (r.state != CommandState::Running || !Held(r)) continue;
    r.state = CommandState::Suspended;
    CommandContext ctx(*this, r);
    r.cmd->Suspend(ctx);
  }
}

void Vm::DoCont(SourcePos pos) {
  if (!stopped_) return;
  stopped_ = false;
  Event e;
  e.tick = tick_;
  e.kind = EventKind::Cont;
  e.pos = pos;
  Emit(std::move(e));
  for (size_t i = 0; i < cmds_.size(); ++i) {
    CommandRecord& r = *cmds_[i];
    if (r.state == CommandState::Suspended) {
      r.state = CommandState::Running;
      CommandContext ctx(*this, r);
      r.cmd->Resume(ctx);
    } else if (r.state == CommandState::PendingStart) {
      BeginCommand(r);
    }
  }
  GrantLock();
}

void Vm::DoPriority(Fiber& f) {
  if (f.priority) return;
  f.priority = true;
  priority_fiber_ = f.id;
  Event pe = FiberEvent(EventKind::Priority, f);
  pe.pos = StmtPos(f, at_pc_);
  Emit(std::move(pe));
  ++killing_;
  for (size_t i = 0; i < live_.size(); ++i) {
    Fiber& g = *fibers_[live_[i]];
    if (g.id == f.id || g.state == FiberState::Complete) continue;
    if (IsAncestor(g.id, f.id) || IsAncestor(f.id, g.id)) continue;
    KillFiber(g, Outcome::Broken);
  }
  for (size_t i = 0; i < cmds_.size(); ++i) {
    CommandRecord& r = *cmds_[i];
    if (Alive(r) && r.fiber != f.id && !IsAncestor(f.id, r.fiber))
      EndCommand(r, Outcome::Broken, true);
  }
  --killing_;
  GrantLock();
}

void Vm::ClearVar(uint32_t v) {
  vars_[v] = VarFields{};
  if (in_pass_) writes_in_pass_ = true;
}

void Vm::SetVar(uint32_t v, Field field, double value, SourcePos pos, uint32_t fiber) {
  vars_[v].Set(field, value);
  if (in_pass_) writes_in_pass_ = true;
  if (!Tracing(EventKind::VariableWritten)) return;
  Event e;
  e.tick = tick_;
  e.kind = EventKind::VariableWritten;
  e.pos = pos;
  e.fiber = fiber;
  e.subject = prog_->variables[v];
  e.detail = std::string(FieldName(field));
  e.has_value = true;
  e.value = value;
  Emit(std::move(e));
}

bool Vm::VarsEqual(uint32_t a, uint32_t b) const {
  const VarFields& x = vars_[a];
  const VarFields& y = vars_[b];
  if (x.has_pose && y.has_pose) {
    double d = std::hypot(x.Get(Field::X) - y.Get(Field::X), x.Get(Field::Y) - y.Get(Field::Y));
    return d <= config_.pose_tolerance;
  }
  return x.Get(Field::Value) == y.Get(Field::Value);
}

void Vm::WriteField(CommandRecord& rec, Field field, double value) {
  const CallSite& s = prog_->sites[rec.site];
  if (s.binding < 0 || static_cast<size_t>(s.binding) >= vars_.size()) return;
  auto v = static_cast<uint32_t>(s.binding);
  if (field == Field::X || field == Field::Y || field == Field::H) vars_[v].has_pose = true;
  if (config_.trace_command_writes) {
    SetVar(v, field, value, s.pos, rec.fiber);
  } else {
    vars_[v].Set(field, value);
    if (in_pass_) writes_in_pass_ = true;
  }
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

void Vm::CommandNote(CommandRecord& rec, std::string text) {
  if (!Tracing(EventKind::CommandNote)) return;
  Event e = CommandEvent(EventKind::CommandNote, rec);
  e.detail = std::move(text);
  Emit(std::move(e));
}

// ---- the end rule -------------------------------------------------------------

void Vm::CheckEnd() {
  if (main_fiber_ == kNone) return;
  if (fibers_[main_fiber_]->state == FiberState::Complete) {
    finished_ = true;
    Event e;
    e.tick = tick_;
    e.kind = EventKind::TaskEnded;
    e.detail = "every block is complete";
    Emit(std::move(e));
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
  Event e;
  if (waiting != nullptr) {
    e = FiberEvent(EventKind::TaskStalled, *waiting);
    e.pos = PosAt(*prog_, waiting->wait_pc, e.pos);
    e.subject = "wait";
    e.var = prog_->variables[waiting->wait_var];
    e.detail = fmt::format("wait({}) waits for `{}`, which nothing running or armed can set", e.var,
                           e.var);
    if (stopped_) e.detail += "; the task is stopped and nothing left can `cont`";
  } else {
    e.kind = EventKind::TaskStalled;
    e.pos = stop_pos_;
    e.subject = "stop";
    e.detail = "the task is stopped and nothing left can `cont`";
  }
  stall_pos_ = e.pos;
  stall_detail_ = e.detail;
  Emit(std::move(e));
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
  Event e;
  e.tick = tick_;
  e.kind = accepted ? EventKind::InputAccepted : EventKind::InputRejected;
  e.pos = pos;
  e.detail = std::move(detail);
  Emit(std::move(e));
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

std::string Vm::BlockLabel(uint32_t block) const {
  uint32_t s = prog_->blocks[block].label;
  return s < prog_->strings.size() ? prog_->strings[s] : std::string("block");
}

Event Vm::FiberEvent(EventKind kind, const Fiber& f) const {
  Event e;
  e.tick = tick_;
  e.kind = kind;
  e.pos = prog_->blocks[f.first_block].pos;
  e.fiber = f.id;
  e.subject = BlockLabel(f.first_block);
  int32_t b = f.binding >= 0 ? f.binding : prog_->blocks[f.first_block].binding;
  if (b >= 0 && static_cast<size_t>(b) < prog_->variables.size())
    e.var = prog_->variables[static_cast<size_t>(b)];
  return e;
}

Event Vm::CommandEvent(EventKind kind, const CommandRecord& rec) const {
  const CallSite& s = prog_->sites[rec.site];
  Event e;
  e.tick = tick_;
  e.kind = kind;
  e.pos = s.pos;
  e.fiber = rec.fiber;
  e.site = rec.site;
  e.subject = std::string(Spec(s.command).name);
  if (s.binding >= 0 && static_cast<size_t>(s.binding) < prog_->variables.size())
    e.var = prog_->variables[static_cast<size_t>(s.binding)];
  return e;
}

}  // namespace ilmr
