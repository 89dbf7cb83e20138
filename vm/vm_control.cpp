// Control statements that reach across blocks (vm.h): break (everything, or
// by name: command, bound variable, block label, source text), stop and
// cont (suspend and resume the running movement and held requests), and
// priority (end every other block; refuse outside input until done).
#include <fmt/format.h>

#include <string>
#include <string_view>
#include <vector>

#include "vm/vm_internal.h"

namespace ilmr {

using vm_detail::Alive;

void Vm::DoBreakAll(uint32_t by_fiber) {
  TraceBreak(by_fiber, [](Event& e) { e.detail = "protective stop"; });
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
    const std::string* var = BoundName(binding);
    return var != nullptr && *var == name;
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
  TraceBreak(by_fiber, [&](Event& e) {
    e.subject = std::string(name);
    e.has_value = true;
    e.value = static_cast<double>(cmds.size() + fibers.size());
  });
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
  TraceTask(EventKind::Stop, [&](Event& e) { e.pos = pos; });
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
  TraceTask(EventKind::Cont, [&](Event& e) { e.pos = pos; });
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
  TraceFiber(EventKind::Priority, f, [&](Event& e) { e.pos = StmtPos(f, at_pc_); });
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

}  // namespace ilmr
