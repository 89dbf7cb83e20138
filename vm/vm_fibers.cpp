// Fibers (vm.h): creating one for a block, which are ready, running them
// (in place for a skill call), a cursor passing its block's end, completion
// and its bookkeeping up the tree, killing a subtree, and guard scopes (an
// `if` whose guard can no longer fire is dropped).
#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "vm/vm_internal.h"

namespace ilmr {

using vm_detail::Alive;
using vm_detail::kStackCapacity;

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
  TraceFiber(EventKind::BlockStarted, f);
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

bool Vm::Spun(Fiber& acct) {
  if (acct.spin_tick != tick_) {
    acct.spin_ticks = acct.spin_tick + 1 == tick_ ? acct.spin_ticks + 1 : 1;
    acct.spin_tick = tick_;
  }
  return acct.spin_ticks >= config_.runaway_ticks;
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
  if (Execute(f) == ExecStatus::Error) {
    // A runaway halts its whole loop (the account), not only the block
    // whose jump noticed it.
    Fiber& failed = runaway_ ? BudgetAccount(f) : f;
    runaway_ = false;
    FiberError(failed, std::move(exec_error_));
  }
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
  if (auto v = BoundVar(binding)) {
    // A skill call's variable is written at the calling statement.
    const SourcePos at = f.call_pos.line != 0 ? f.call_pos : block.pos;
    SetVar(*v, Field::Status, 1, at, f.id);
    SetVar(*v, Field::Ok, static_cast<double>(outcome), at, f.id);
  }
  TraceFiber(EventKind::BlockEnded, f, [&](Event& e) { e.outcome = outcome; });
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

void Vm::FiberError(Fiber& f, const Error& error) {
  TraceFiber(EventKind::RuntimeError, f, [&](Event& e) {
    e.pos = StmtPos(f, f.pc);
    e.outcome = Outcome::Failed;
    SetError(e, error);
  });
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
    TraceFiber(EventKind::GuardDropped, g,
               [](Event& e) { e.detail = "never fired; nothing else pending in its scope"; });
    CompleteFiber(g, Outcome::None);
  }
  in_pass_ = false;
  return changed;
}

}  // namespace ilmr
