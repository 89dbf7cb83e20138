// The cooperative scheduler: runs a lowered Program's blocks as fibers, each
// with its own cursor and value stack, and ticks every active command once
// per tick of a virtual clock (100 Hz by default). No wall-clock reads; the
// same program, registry and inputs give the same trace bit for bit.
//
// One tick, in this fixed order:
//   1. the tick counter and the virtual time that timers (wait(seconds)) and
//      commands see advance (also while the task is stopped);
//   2. every running command is ticked once, in the order the commands were
//      started (a suspended one is not); before the running movement is
//      ticked the linking hook runs (see MovementCommand); a command that
//      ends writes its bound variable (status 1, ok) and a freed movement
//      lock is granted to the head of the queue at once (unless stopped);
//      then the live readings: a one-shot reading that ended done
//      (Command::Rereads) reads again while a pending `if` guard reads its
//      variable (ILMR-NOTES "Failures");
//   3. every fiber that can go on runs, in the order the fibers were created
//      (children forked during the pass run later in the same pass; a parent
//      whose children all completed during the pass runs again after it),
//      each until its cursor stops: wait, init, a join, a guard that is false
//      (PollF: re-evaluated next tick), its end, or the per-tick instruction
//      budget (a loop then goes on next tick). A skill call runs in place:
//      the call's fiber and its top-level blocks run at once, before the
//      caller's cursor moves on;
//   4. the guard rule: an unfired guard whose scope (innermost while
//      iteration, skill call, else the task) has nothing else pending gets
//      one last evaluation and is dropped (event guard_dropped); what that
//      completes runs on in this tick (step 3 again);
//   5. unless stopped, the movement lock is granted to the head of the queue
//      when it is free;
//   6. the end rule: the task ends when its main block is complete; it
//      stalls (Stalled(), event task_stalled) when nothing can change any
//      more — no variable written in the pass, no command that can make
//      progress, no cursor runnable, on a timer or an init — while a cursor
//      waits on wait(var), or the task is stopped with nothing left to
//      `cont`. A live VM (VmConfig::live) never ends by itself.
// `stop` suspends the running movement and holds actuator and manipulate
// commands (running ones get Suspend, new ones wait); everything else runs.
// Commands started during a tick are started (Start) at once and first
// ticked on the next tick; at most max_starts_per_tick a tick (a fiber at
// the next start waits for the next tick, as at the instruction budget).
// Errors never throw across Tick: a runtime error ends its command or fiber
// with outcome failed and a runtime_error event.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bytecode/program.h"
#include "grammar/limits.h"
#include "vm/command.h"
#include "vm/trace.h"

namespace ilmr {

struct VmConfig {
  double tick_hz = limits::kTickHz;
  // Metres left on the running movement when the next may link (model link_distance).
  double link_distance = 0.5;
  // `==` between two poses (model pose_tolerance).
  double pose_tolerance = 0.5;
  uint32_t instructions_per_tick = limits::kInstructionsPerTick;
  uint32_t runaway_ticks = limits::kRunawayTicks;
  // Commands all fibers together may start in one tick; past it a fiber
  // waits at its start instruction for the next tick (RunCommandStartLimit
  // is noted once per run).
  uint32_t max_starts_per_tick = limits::kMaxCommandStartsPerTick;
  // A live interpreter keeps its main block open for appended lines.
  bool live = false;
  // Also trace every field a command writes through its context (noisy).
  bool trace_command_writes = false;
  CommandEnv* env = nullptr;
};

enum class FiberState : uint8_t {
  Runnable,    // runs in this tick's pass
  Poll,        // a guard was false: runs again next tick
  WaitTime,    // wait(seconds)
  WaitVar,     // wait(var)
  WaitCmd,     // init: until its command ends
  Join,        // until every child is complete
  CursorDone,  // passed End; complete when everything it started is
  Dying,       // being ended (break / priority)
  Complete,
};

struct Fiber {
  uint32_t id = 0;
  uint32_t gen = 0;  // bumped when the slot is reused
  uint32_t parent = kNone;
  uint32_t block = 0;
  uint32_t pc = 0;
  FiberState state = FiberState::Runnable;
  uint32_t pending = 0;  // children and commands not yet complete
  int32_t binding = -1;  // variable set when this fiber completes (skill call, while)
  uint32_t skill_depth = 0;
  bool priority = false;     // ran `priority = highest`
  bool guard_fired = false;  // an If block's guard became true
  bool queued_again = false;
  uint64_t wake_tick = 0;  // WaitTime: unfrozen tick to go on at
  uint32_t wait_var = 0;
  uint32_t wait_pc = 0;  // WaitVar: the instruction (its statement is the stall's line)
  SourcePos call_pos;    // a skill call's fiber: the calling statement
  CommandRecord* wait_cmd = nullptr;
  // The instruction budget (VmConfig::instructions_per_tick) is charged to
  // an account: the outermost enclosing while's fiber for everything run
  // inside a while (its body blocks, nested whiles, skill calls), else the
  // fiber itself, so a loop pays for its whole iteration, not only for its
  // own cursor. Only a backward jump yields for the budget (budget_wait).
  uint32_t budget_fiber = kNone;  // kNone: this fiber
  uint32_t budget_gen = 0;
  bool budget_wait = false;
  uint64_t budget_tick = UINT64_MAX;
  uint32_t budget_used = 0;
  // The runaway detector (on the account): the last tick it yielded at the
  // budget and how many ticks in a row it did.
  uint64_t spin_tick = UINT64_MAX;
  uint32_t spin_ticks = 0;
  uint32_t sp = 0;
  std::vector<double> stack;
  std::vector<double> locals;
  uint64_t doomed = 0;       // KillFiber's mark
  uint32_t first_block = 0;  // the block it was started for (f.block follows `next`)
};

// clang-format off
#define ILMR_COMMAND_STATES(X) \
  X(Queued, "queued") X(PendingStart, "starting") X(Running, "running") \
  X(Suspended, "suspended") X(Ended, "ended")
// clang-format on
enum class CommandState : uint8_t { ILMR_COMMAND_STATES(ILMR_ENUMERATOR) };
inline constexpr std::string_view kCommandStateNames[] = {ILMR_COMMAND_STATES(ILMR_ENUM_NAME)};

struct CommandRecord {
  std::unique_ptr<Command> cmd;
  MovementCommand* movement = nullptr;
  bool is_movement = false;
  uint32_t site = 0;
  uint32_t fiber = 0;
  CommandState state = CommandState::Queued;
  std::vector<ArgValue> args;
  bool linked = false;
  Handover handover;
  uint64_t started_tick = 0;
  uint64_t seq = 0;  // start order: cmds_ is sorted by it
};

// A one-shot reading kept after it ended done (Command::Rereads): read
// again while a pending guard watches its variable.
struct LiveReading {
  uint32_t var = 0;
  CommandRecord rec;  // not in the command list: it takes no lock, ends nothing
};

// Result of running one fiber's code (dispatch.cpp).
enum class ExecStatus : uint8_t { Yield, Returned, Error };

class Vm {
 public:
  // Value stacks start small and grow up to limits::kMaxStackDepth (the
  // verifier's limit); fibers are bounded by limits::kMaxFibers.
  // Rounds of "drop idle guards, run what that completed" in one tick; a
  // loop body of nothing but unfired guards iterates this often per tick.
  static constexpr uint32_t kMaxGuardRounds = 1000;

  explicit Vm(const CommandRegistry& registry, VmConfig config = {});
  ~Vm();
  Vm(const Vm&) = delete;
  Vm& operator=(const Vm&) = delete;

  void SetTrace(TraceSink* sink) { trace_ = sink; }
  // Starts the program's main block. The Program must outlive the Vm (and
  // may grow between ticks through the incremental interface below).
  // ProgramTrust::Verified: the caller ran the verifier (bytecode/verify.h)
  // on exactly this program and it passed (ilmr-run: the compile pipeline
  // and ReadImageFile both verify), so the dispatch loop skips what the
  // verifier proved (pc and opcode range, truncation, operand indices, stack
  // underflow, ops out of place); anything else runs fully checked. A
  // program that grows (ProgramGrew: live input, not re-verified) drops back
  // to the checked loop.
  enum class ProgramTrust : uint8_t { Unverified, Verified };
  void Load(const Program& program, ProgramTrust trust = ProgramTrust::Unverified);
  void Tick();
  // Ticks until Finished() or `max_ticks` ticks; returns whether it finished.
  bool Run(uint64_t max_ticks);
  bool Finished() const { return finished_; }
  // Finished because the task stalled (the end rule, notes "if / while"):
  // a cursor waits for what nothing running or armed can do. Where and why.
  bool Stalled() const { return stalled_; }
  SourcePos StallPos() const { return stall_pos_; }
  const std::string& StallDetail() const { return stall_detail_; }

  uint64_t TickCount() const { return tick_; }
  double Time() const { return static_cast<double>(run_ticks_) * dt_; }
  double Dt() const { return dt_; }
  const VmConfig& Config() const { return config_; }
  const Program& Prog() const { return *prog_; }
  const VarFields& Variable(uint32_t index) const { return vars_.at(index); }
  std::optional<uint32_t> FindVariable(std::string_view name) const;
  size_t ActiveCommands() const { return alive_cmds_; }
  size_t QueuedMovements() const { return lock_queue_.size(); }
  size_t LiveFibers() const;
  // Ticks in which a start waited for the next tick (max_starts_per_tick).
  uint64_t StartLimitTicks() const { return start_limit_ticks_; }
  bool Stopped() const { return stopped_; }
  // False while a priority block runs: outside input is refused.
  bool AcceptsInput() const { return priority_fiber_ == kNone; }
  // For status displays (ilmr-run --live :status, the planner link): the
  // commands not ended, in start order, and the one holding the movement
  // lock (nullptr when none does).
  std::vector<const CommandRecord*> CommandList() const;
  const CommandRecord* MovementHolder() const { return lock_holder_; }

  // ---- incremental programs and outside control (live interpreter) ----
  // The Program grew (LowerAppend: code, sites, blocks, variables; an
  // existing block's `next` set): take the new tables. `continued` is the
  // block whose `next` now is the joined block (the fiber parked at its End
  // goes on there; if that block's fiber already completed, a new top-level
  // fiber runs the joined block); `main_continued` likewise for the main
  // chain's new forks. kNone for either when not set.
  void ProgramGrew(uint32_t continued = kNone, uint32_t main_continued = kNone);
  void OutsideStop();
  void OutsideCont();
  void OutsideBreak(std::string_view name);  // empty: break everything
  void EmitInput(bool accepted, std::string detail, SourcePos pos);

  // For CommandContext.
  void WriteField(CommandRecord& rec, Field field, double value);
  void WritePlace(CommandRecord& rec, double x, double y);
  // A command writes a global variable it names in an argument
  // (savepos(name)); false when the program has no variable of that name.
  bool WriteNamed(CommandRecord& rec, std::string_view name, Field field, double value);
  void CommandNote(CommandRecord& rec, const Error& note);
  // A command resets a variable it was given (init(variable)), as clear(v).
  void ClearVariable(uint32_t v) {
    if (v < vars_.size()) ClearVar(v);
  }
  const CallSite& SiteOf(const CommandRecord& rec) const { return prog_->sites[rec.site]; }

 private:
  friend class DispatchAccess;
  ExecStatus Execute(Fiber& f);  // dispatch.cpp: the one long function
  template <bool kTrusted>
  ExecStatus Dispatch(Fiber& f);
  bool GrowStack(Fiber& f);

  // fibers (vm_fibers.cpp)
  uint32_t NewFiber(uint32_t parent, uint32_t block, uint32_t entry, int32_t binding = -1);
  void RunFibers();
  void RunInPlace(uint32_t id);
  bool IsScope(const Fiber& f) const;
  bool IsUnfiredGuard(const Fiber& f) const;
  bool DropIdleGuards();
  void MarkEntered(uint32_t block);
  bool Ready(Fiber& f);
  Fiber& BudgetAccount(Fiber& f);
  // The runaway detector: `acct` yields at the budget (or the start limit)
  // in this tick; whether it has done so runaway_ticks ticks in a row.
  bool Spun(Fiber& acct);
  void RunFiber(Fiber& f);
  void CursorDone(Fiber& f);
  void CompleteFiber(Fiber& f, Outcome outcome);
  void ChildDone(uint32_t parent);
  void KillFiber(Fiber& f, Outcome outcome);
  void FiberError(Fiber& f, const Error& error);
  bool IsAncestor(uint32_t maybe_ancestor, uint32_t fiber) const;
  uint32_t EnclosingWhile(uint32_t fiber) const;

  // commands and the movement lock (vm_commands.cpp)
  //
  // Re-entrancy: ending the lock holder grants the lock at once, so
  // EndCommand → GrantLock → BeginCommand → Command::Start runs inside the
  // EndCommand that freed it; a command whose Start ends it at once (Done,
  // Failed, arguments that do not evaluate) calls EndCommand again from
  // there. GrantLock is the loop that makes this bounded: `granting_` turns
  // the inner GrantLock into a no-op, and the outer loop hands the lock to
  // the next queued command, one at a time, until one keeps it. During a
  // kill (`killing_`) and while stopped nothing is granted; KillFiber and
  // DoCont grant once afterwards. Nothing below may cache a CommandRecord*
  // of the lock queue across a call to EndCommand.
  //
  // Counts a start against this tick's limit; false (said once) when the
  // limit is reached and the fiber at `site` must wait for the next tick.
  bool StartAllowed(const Fiber& f, uint32_t site);
  void StartSite(Fiber& f, uint32_t site, bool wait);
  bool EvalArgs(CommandRecord& rec);
  bool EvalExpr(uint32_t entry, const Fiber& owner, double& out, Error& err);
  void BeginCommand(CommandRecord& rec);
  void GrantLock();
  void TryLink(CommandRecord& running);
  void TickCommands();
  void EndCommand(CommandRecord& rec, Outcome outcome, bool halt);
  void AfterStatus(CommandRecord& rec, CommandStatus s);
  void Compact();
  // Live readings: kept when a rereading command ends done; read again each
  // tick while a pending `if` guard reads their variable; dropped when the
  // variable is rebound, assigned or cleared, or a reading fails.
  void KeepReading(CommandRecord& rec, uint32_t var);
  void RefreshReadings();
  void DropReading(uint32_t var) {
    if (!readings_.empty())
      std::erase_if(readings_, [var](const auto& r) { return r->var == var; });
  }
  // The binding guard, once: the variable a binding (a site's, a block's or
  // a fiber's) names, or nullopt for -1 and for an index past the variables
  // (BoundVar: the values, vars_; BoundName: the program's names, which a
  // live program's append may grow before ProgramGrew grows vars_).
  std::optional<uint32_t> BoundVar(int32_t binding) const {
    if (binding < 0 || static_cast<size_t>(binding) >= vars_.size()) return std::nullopt;
    return static_cast<uint32_t>(binding);
  }
  const std::string* BoundName(int32_t binding) const {
    if (binding < 0 || static_cast<size_t>(binding) >= prog_->variables.size()) return nullptr;
    return &prog_->variables[static_cast<size_t>(binding)];
  }

  // control: break, stop/cont, priority, variables (vm_control.cpp)
  void DoBreakAll(uint32_t by_fiber);
  void DoBreakName(uint32_t by_fiber, std::string_view name);
  bool Held(const CommandRecord& rec) const;
  void DoStop(SourcePos pos = {});
  void DoCont(SourcePos pos = {});
  void DoPriority(Fiber& f);
  void ClearVar(uint32_t v);
  void SetVar(uint32_t v, Field field, double value, SourcePos pos, uint32_t fiber);
  bool VarsEqual(uint32_t a, uint32_t b) const;
  void CheckEnd();

  // trace
  // Whether the sink wants events of this kind (TraceSink::Interest, read
  // each time: a sink may change it between calls). Nothing is built for an
  // event no sink wants.
  bool Tracing(EventKind k) const {
    return trace_ != nullptr && (trace_->Interest() & EventBit(k)) != 0;
  }
  void Emit(Event e);
  Event TaskEvent(EventKind kind) const;
  Event FiberEvent(EventKind kind, const Fiber& f) const;
  Event CommandEvent(EventKind kind, const CommandRecord& rec) const;
  // The one way events are made: nothing is built unless a sink wants
  // `kind`; then the task's (no fiber), a fiber's or a command's event,
  // completed by `fill(Event&)`, is emitted.
  template <typename Fill>
  void TraceTask(EventKind kind, Fill&& fill) {
    Trace(
        kind, [&] { return TaskEvent(kind); }, fill);
  }
  template <typename Fill>
  void TraceFiber(EventKind kind, const Fiber& f, Fill&& fill) {
    Trace(
        kind, [&] { return FiberEvent(kind, f); }, fill);
  }
  void TraceFiber(EventKind kind, const Fiber& f) {
    TraceFiber(kind, f, [](Event&) {});
  }
  template <typename Fill>
  void TraceCommand(EventKind kind, const CommandRecord& rec, Fill&& fill) {
    Trace(
        kind, [&] { return CommandEvent(kind, rec); }, fill);
  }
  void TraceCommand(EventKind kind, const CommandRecord& rec) {
    TraceCommand(kind, rec, [](Event&) {});
  }
  template <typename Make, typename Fill>
  void Trace(EventKind kind, Make&& make, Fill&& fill) {
    if (!Tracing(kind)) return;
    Event e = make();
    fill(e);
    Emit(std::move(e));
  }
  // A break's event: the breaking fiber's, at its statement, or the task's
  // for a break from outside (by_fiber kNone).
  template <typename Fill>
  void TraceBreak(uint32_t by_fiber, Fill&& fill) {
    if (by_fiber == kNone) return TraceTask(EventKind::Break, fill);
    const Fiber& f = *fibers_[by_fiber];
    TraceFiber(EventKind::Break, f, [&](Event& e) {
      e.pos = StmtPos(f, at_pc_);
      fill(e);
    });
  }
  std::string BlockLabel(uint32_t block) const;
  // The statement the code at `pc` of f belongs to (the line table).
  SourcePos StmtPos(const Fiber& f, uint32_t pc) const;
  // A `wait(t)` whose time came out negative at run time: a note with its
  // id (RunWaitNegative), then no wait. Off the dispatch loop's hot path.
  [[gnu::cold, gnu::noinline]] void NoteNegativeWait(const Fiber& f, uint32_t pc, double seconds);

  const CommandRegistry& registry_;
  VmConfig config_;
  double dt_;
  const Program* prog_ = nullptr;
  bool trusted_ = false;  // Load(…, Verified) and the program has not grown since
  TraceSink* trace_ = nullptr;

  uint64_t tick_ = 0;
  uint64_t run_ticks_ = 0;  // unfrozen ticks
  bool stopped_ = false;
  bool finished_ = false;
  bool stalled_ = false;
  SourcePos stall_pos_, stop_pos_;
  std::string stall_detail_;
  uint32_t main_fiber_ = kNone;
  uint32_t priority_fiber_ = kNone;

  std::vector<VarFields> vars_;
  std::vector<std::unique_ptr<Fiber>> fibers_;  // by id; stable addresses
  std::vector<uint32_t> free_fibers_;
  std::vector<uint32_t> live_;       // fiber ids in creation order
  std::vector<uint32_t> again_;      // woken during this tick's pass
  std::vector<uint32_t> woken_;      // the batch of again_ being run
  std::vector<bool> block_entered_;  // live: blocks some fiber has run
  std::vector<uint32_t> scope_of_;   // DropIdleGuards: each fiber's guard scope
  std::vector<uint8_t> scope_busy_;  // DropIdleGuards: scope has other pending work
  bool in_pass_ = false;
  std::vector<std::unique_ptr<CommandRecord>> cmds_;    // start order
  std::vector<std::unique_ptr<LiveReading>> readings_;  // in the order they were kept
  // GuardReads per block, filled when first asked (RefreshReadings).
  std::vector<std::optional<std::vector<uint32_t>>> guard_reads_;
  std::vector<uint32_t> watched_;  // RefreshReadings: the variables pending guards read
  std::deque<CommandRecord*> lock_queue_;
  CommandRecord* lock_holder_ = nullptr;
  uint64_t kill_epoch_ = 0;
  int killing_ = 0;  // inside a kill: the lock is granted afterwards
  bool granting_ = false;
  bool writes_in_pass_ = false;
  // Kept as things happen, so a tick's bookkeeping costs what changed: the
  // commands not ended, the ended ones still in cmds_ (and the start number
  // of the earliest), the fibers completed since the last Compact.
  size_t alive_cmds_ = 0;
  uint64_t next_seq_ = 0;
  size_t ended_since_compact_ = 0;
  uint64_t first_ended_seq_ = UINT64_MAX;
  size_t completed_since_compact_ = 0;
  Fiber scratch_;  // evaluates argument expressions
  double ret_value_ = 0;
  uint32_t at_pc_ = 0;  // the instruction calling out (break, priority): its statement
  Error exec_error_;
  bool runaway_ = false;  // exec_error_ is the runaway detector's: halt the account
  uint64_t starts_tick_ = 0;
  uint32_t starts_ = 0;
  uint64_t start_limit_ticks_ = 0;
  uint64_t start_limit_tick_ = 0;
};

}  // namespace ilmr
