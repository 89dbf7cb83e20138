// The dispatch loop: runs one fiber's code until its cursor stops (vm.h). It
// is the one long function of the VM (STYLE.md): hot state lives in locals,
// its macros are defined here and #undef'd after it, and everything that is
// not arithmetic or a jump calls out to the scheduler (vm*.cpp). The loop
// trusts the verifier for the program's shape but still bounds-checks what
// a malformed program could use to escape (indices, stack depth), ending the
// fiber with a runtime error instead.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "grammar/diagnostics.h"
#include "vm/vm.h"

namespace ilmr {
namespace {

constexpr uint32_t kOpCount = static_cast<uint32_t>(OpCode::kCount);
// Opcodes that share a case below step by the first one's width.
static_assert(kWidth<OpCode::EqVar> == kWidth<OpCode::NeVar>);
static_assert(kWidth<OpCode::Jmp> == kWidth<OpCode::JmpF>);
static_assert(kWidth<OpCode::Reset> == kWidth<OpCode::Clear>);
static_assert(kWidth<OpCode::Start> == kWidth<OpCode::StartWait>);
static_assert(kWidth<OpCode::Stop> == kWidth<OpCode::Cont>);

// Ticks a wait(seconds) holds the cursor: whole ticks, rounded up, so the
// same program gives the same trace at every tick rate that divides it.
uint64_t WaitTicks(double seconds, double hz) {
  double n = std::ceil(seconds * hz - 1e-9);
  if (n <= 0) return 0;
  if (n > 1e15) return UINT64_C(1000000000000000);
  return static_cast<uint64_t>(n);
}

// A failure's message (FAIL below), formatted out of line, off the
// dispatch loop's hot path. The arguments are taken by value: a reference
// to the loop's `pc` or `raw` would let their addresses escape, and the
// compiler then stores them to the stack on every instruction (what cost
// the compiled loop 230 → 246 instructions an iteration, issue 15).
template <typename... Args>
[[gnu::cold, gnu::noinline]] void RunFailure(Error& out, DiagId id, Args... args) {
  out = RunError(id, args...);
}

}  // namespace

bool Vm::GrowStack(Fiber& f) {
  size_t n = f.stack.size();
  if (n >= limits::kMaxStackDepth) return false;
  f.stack.resize(std::min<size_t>(limits::kMaxStackDepth, n < 8 ? 16 : 2 * n));
  return true;
}

ExecStatus Vm::Execute(Fiber& f) {
  return trusted_ ? Dispatch<true>(f) : Dispatch<false>(f);
}

// kTrusted: the program passed the verifier (Vm::Load), so the checks it
// proves compile away (UNPROVEN below); what it cannot prove stays: division
// by zero, a value stack that must grow, the fiber limit, skill depth, waits
// on non-finite times, the instruction budget.
template <bool kTrusted>
ExecStatus Vm::Dispatch(Fiber& f) {
  const uint32_t* code = prog_->code.data();
  const auto code_size = static_cast<uint32_t>(prog_->code.size());
  const double* konst = prog_->constants.data();
  const auto nconst = static_cast<uint32_t>(prog_->constants.size());
  VarFields* vars = vars_.data();
  const auto nvars = static_cast<uint32_t>(vars_.size());
  double* stack = f.stack.data();
  auto cap = static_cast<uint32_t>(f.stack.size());
  const bool expr_mode = &f == &scratch_;
  const uint32_t budget = config_.instructions_per_tick;
  uint32_t pc = f.pc;
  uint32_t sp = f.sp;
  // The budget is charged to f's account (vm.h, Fiber::budget_fiber); a
  // call out that runs another fiber of the account in place (a skill call)
  // charges it too, so `used` is read back after every call out.
  Fiber& acct = expr_mode ? f : BudgetAccount(f);
  uint32_t used = acct.budget_used;

#define SAVE() (f.pc = pc, f.sp = sp, acct.budget_used = used)
// FAIL(DiagId::RunX, args...): ends the fiber with the run-time diagnostic of
// the registry (diagnostics.def), its message ending in [Id].
#define FAIL(id, ...)                                       \
  do {                                                      \
    SAVE();                                                 \
    RunFailure(exec_error_, id __VA_OPT__(, ) __VA_ARGS__); \
    return ExecStatus::Error;                               \
  } while (0)
#define YIELD(st)             \
  do {                        \
    f.state = (st);           \
    SAVE();                   \
    return ExecStatus::Yield; \
  } while (0)
#define A(i) code[pc + 1 + (i)]
// A check the verifier proves for every verified program.
#define UNPROVEN(cond) (!kTrusted && (cond))
#define NEED(n) \
  if (UNPROVEN(sp < (n))) FAIL(DiagId::RunStackUnderflow, pc)
#define PUSH(v)                                                                      \
  do {                                                                               \
    if (sp >= cap) {                                                                 \
      if (!GrowStack(f)) FAIL(DiagId::RunStackOverflow, pc, limits::kMaxStackDepth); \
      stack = f.stack.data();                                                        \
      cap = static_cast<uint32_t>(f.stack.size());                                   \
    }                                                                                \
    stack[sp++] = (v);                                                               \
  } while (0)
#define BINARY(name, expr)      \
  do {                          \
    NEED(2);                    \
    double b = stack[--sp];     \
    double a = stack[sp - 1];   \
    stack[sp - 1] = (expr);     \
    pc += kWidth<OpCode::name>; \
  } while (0)
#define CHECK_VAR(v) \
  if (UNPROVEN((v) >= nvars)) FAIL(DiagId::RunIndexOutOfRange, "variable", (v), pc)
#define FIBER_ONLY() \
  if (UNPROVEN(expr_mode)) FAIL(DiagId::RunOpcodeInExpression, Info(op).name)
#define CALLED_OUT()                                                                               \
  do {                                                                                             \
    vars = vars_.data();                                                                           \
    used = acct.budget_used;                                                                       \
    if (f.state == FiberState::Dying || f.state == FiberState::Complete) return ExecStatus::Yield; \
  } while (0)

  for (;;) {
    if (UNPROVEN(pc >= code_size)) FAIL(DiagId::RunCodeOutOfRange, pc);
    const uint32_t raw = code[pc];
    if (UNPROVEN(raw >= kOpCount)) FAIL(DiagId::RunUnknownOpcode, raw, pc);
    if (UNPROVEN(pc + kOpTable[raw].width > code_size)) FAIL(DiagId::RunTruncatedInstruction, pc);
    const auto op = static_cast<OpCode>(raw);
    ++used;
    switch (op) {
      // ---- values ----
      case OpCode::PushK:
        if (UNPROVEN(A(0) >= nconst)) FAIL(DiagId::RunIndexOutOfRange, "constant", A(0), pc);
        PUSH(konst[A(0)]);
        pc += kWidth<OpCode::PushK>;
        break;
      case OpCode::LoadV:
        CHECK_VAR(A(0));
        if (UNPROVEN(A(1) >= static_cast<uint32_t>(Field::kCount)))
          FAIL(DiagId::RunIndexOutOfRange, "field", A(1), pc);
        PUSH(vars[A(0)].f[A(1)]);
        pc += kWidth<OpCode::LoadV>;
        break;
      case OpCode::StoreV: {
        CHECK_VAR(A(0));
        NEED(1);
        VarFields& v = vars[A(0)];
        v.Set(Field::Value, stack[--sp]);
        v.Set(Field::Status, 1);
        DropReading(A(0));  // assigned: no longer a reading's
        writes_in_pass_ = in_pass_;
        if (Tracing(EventKind::VariableWritten)) {
          SAVE();
          SetVar(A(0), Field::Value, v.Get(Field::Value), StmtPos(f, pc), f.id);
        }
        pc += kWidth<OpCode::StoreV>;
        break;
      }
      case OpCode::LoadL:
        if (A(0) >= f.locals.size()) FAIL(DiagId::RunIndexOutOfRange, "parameter", A(0), pc);
        PUSH(f.locals[A(0)]);
        pc += kWidth<OpCode::LoadL>;
        break;
      case OpCode::Pop:
        NEED(1);
        --sp;
        pc += kWidth<OpCode::Pop>;
        break;
      case OpCode::Neg:
        NEED(1);
        stack[sp - 1] = -stack[sp - 1];
        pc += kWidth<OpCode::Neg>;
        break;
      case OpCode::Add:
        BINARY(Add, a + b);
        break;
      case OpCode::Sub:
        BINARY(Sub, a - b);
        break;
      case OpCode::Mul:
        BINARY(Mul, a * b);
        break;
      case OpCode::Div:
        NEED(2);
        if (stack[sp - 1] == 0) FAIL(DiagId::RunDivisionByZero);
        BINARY(Div, a / b);
        break;
      case OpCode::Lt:
        BINARY(Lt, a < b ? 1.0 : 0.0);
        break;
      case OpCode::Le:
        BINARY(Le, a <= b ? 1.0 : 0.0);
        break;
      case OpCode::Gt:
        BINARY(Gt, a > b ? 1.0 : 0.0);
        break;
      case OpCode::Ge:
        BINARY(Ge, a >= b ? 1.0 : 0.0);
        break;
      case OpCode::Eq:
        BINARY(Eq, a == b ? 1.0 : 0.0);
        break;
      case OpCode::Ne:
        BINARY(Ne, a != b ? 1.0 : 0.0);
        break;
      case OpCode::EqVar:
      case OpCode::NeVar: {
        CHECK_VAR(A(0));
        CHECK_VAR(A(1));
        bool eq = VarsEqual(A(0), A(1));
        PUSH((op == OpCode::EqVar) == eq ? 1.0 : 0.0);
        pc += kWidth<OpCode::EqVar>;
        break;
      }
      case OpCode::Ret:
        if (UNPROVEN(!expr_mode)) FAIL(DiagId::RunRetOutsideExpression, pc);
        NEED(1);
        ret_value_ = stack[--sp];
        SAVE();
        return ExecStatus::Returned;

      // ---- control within a fiber ----
      case OpCode::Jmp:
      case OpCode::JmpF: {
        const uint32_t target = A(0);
        bool jump = true;
        if (op == OpCode::JmpF) {
          NEED(1);
          jump = stack[--sp] == 0;
        }
        if (!jump) {
          pc += kWidth<OpCode::Jmp>;
          break;
        }
        if (target <= pc && used >= budget) {
          if (expr_mode) FAIL(DiagId::RunExpressionBudget, budget);
          if (Spun(acct)) {
            runaway_ = true;
            FAIL(DiagId::RunRunawayLoop, acct.spin_ticks, acct.spin_ticks / config_.tick_hz);
          }
          pc = target;
          f.budget_wait = true;
          YIELD(FiberState::Runnable);
        }
        pc = target;
        break;
      }
      case OpCode::PollF:
        FIBER_ONLY();
        NEED(1);
        if (stack[--sp] == 0) {
          pc = A(0);
          YIELD(FiberState::Poll);
        }
        pc += kWidth<OpCode::PollF>;
        if (!f.guard_fired) {
          f.guard_fired = true;
          TraceFiber(EventKind::GuardFired, f);
        }
        break;
      case OpCode::End:
        FIBER_ONLY();
        SAVE();
        CursorDone(f);
        if (f.state != FiberState::Runnable) return ExecStatus::Yield;
        pc = f.pc;
        break;

      // ---- blocks and waiting ----
      case OpCode::Fork:
        FIBER_ONLY();
        {
          const uint32_t block = A(0);
          if (UNPROVEN(block >= prog_->blocks.size()))
            FAIL(DiagId::RunIndexOutOfRange, "block", block, pc);
          if (live_.size() >= limits::kMaxFibers)
            FAIL(DiagId::RunTooManyBlocks, limits::kMaxFibers);
          pc += kWidth<OpCode::Fork>;
          SAVE();
          // A bound `while` starts here, for the cursor that forks it: its
          // variable is reset now (as a command's at its start), not when
          // the while's fiber first runs, so a `wait(v)` right after it waits
          // for this run of the loop, not a finished earlier one (a while in
          // a loop body). The block's own Reset repeats it.
          const BlockInfo& forked = prog_->blocks[block];
          if (forked.kind == BlockKind::While && forked.binding >= 0 &&
              static_cast<uint32_t>(forked.binding) < nvars)
            ClearVar(static_cast<uint32_t>(forked.binding));
          const uint32_t child = NewFiber(f.id, block, prog_->blocks[block].entry);
          // The blocks of a skill's top level run in place, like the call.
          if (prog_->blocks[f.block].kind == BlockKind::Skill) {
            RunInPlace(child);
            CALLED_OUT();
          }
        }
        break;
      case OpCode::Join:
        FIBER_ONLY();
        pc += kWidth<OpCode::Join>;
        if (f.pending != 0) YIELD(FiberState::Join);
        break;
      case OpCode::WaitTime: {
        FIBER_ONLY();
        NEED(1);
        double t = stack[--sp];
        if (!std::isfinite(t)) FAIL(DiagId::RunWaitNonFinite);
        if (t < 0) NoteNegativeWait(f, pc, t);
        pc += kWidth<OpCode::WaitTime>;
        uint64_t n = WaitTicks(t, config_.tick_hz);
        if (n > 0) {
          f.wake_tick = run_ticks_ + n;
          YIELD(FiberState::WaitTime);
        }
        break;
      }
      case OpCode::WaitVar:
        FIBER_ONLY();
        CHECK_VAR(A(0));
        {
          const uint32_t var = A(0);
          const uint32_t at = pc;
          pc += kWidth<OpCode::WaitVar>;
          if (!vars[var].Status()) {
            f.wait_var = var;
            f.wait_pc = at;
            YIELD(FiberState::WaitVar);
          }
          break;
        }
      case OpCode::SetDone: {
        CHECK_VAR(A(0));
        SAVE();
        const SourcePos pos = StmtPos(f, pc);
        SetVar(A(0), Field::Status, 1, pos, f.id);
        SetVar(A(0), Field::Ok, static_cast<double>(Outcome::Done), pos, f.id);
        pc += kWidth<OpCode::SetDone>;
        break;
      }
      case OpCode::Reset:
      case OpCode::Clear:
        CHECK_VAR(A(0));
        ClearVar(A(0));
        if (op == OpCode::Clear) {
          TraceFiber(EventKind::VariableWritten, f, [&, pc](Event& e) {
            e.pos = StmtPos(f, pc);
            e.subject = prog_->variables[A(0)];
            e.var.clear();
            e.detail = "cleared";
          });
        }
        pc += kWidth<OpCode::Reset>;
        break;

      // ---- commands ----
      case OpCode::Start:
      case OpCode::StartWait: {
        FIBER_ONLY();
        const uint32_t site = A(0);
        if (UNPROVEN(site >= prog_->sites.size()))
          FAIL(DiagId::RunIndexOutOfRange, "call site", site, pc);
        if (!StartAllowed(f, site)) {
          // The tick's start limit: this start runs first next tick (the
          // account's budget is spent, as at a backward jump).
          if (Spun(acct)) {
            runaway_ = true;
            FAIL(DiagId::RunRunawayLoop, acct.spin_ticks, acct.spin_ticks / config_.tick_hz);
          }
          used = budget;
          f.budget_wait = true;
          YIELD(FiberState::Runnable);
        }
        pc += kWidth<OpCode::Start>;
        SAVE();
        const bool wait = op == OpCode::StartWait;
        StartSite(f, site, wait);
        CALLED_OUT();
        if (wait) {
          if (f.wait_cmd != nullptr) return ExecStatus::Yield;
          f.state = FiberState::Runnable;
        }
        break;
      }
      case OpCode::CallSkill: {
        FIBER_ONLY();
        const uint32_t skill = A(0);
        const uint32_t nargs = A(1);
        const uint32_t bind = A(2);
        if (UNPROVEN(skill >= prog_->skills.size()))
          FAIL(DiagId::RunIndexOutOfRange, "skill", skill, pc);
        const SkillInfo& si = prog_->skills[skill];
        if (UNPROVEN(si.block >= prog_->blocks.size()))
          FAIL(DiagId::RunIndexOutOfRange, "skill block", si.block, pc);
        if (live_.size() >= limits::kMaxFibers) FAIL(DiagId::RunTooManyBlocks, limits::kMaxFibers);
        NEED(nargs);
        if (f.skill_depth + 1 > static_cast<uint32_t>(limits::kMaxSkillDepth))
          FAIL(DiagId::RunSkillTooDeep, limits::kMaxSkillDepth);
        pc += kWidth<OpCode::CallSkill>;
        sp -= nargs;
        SAVE();
        int32_t binding = bind < nvars ? static_cast<int32_t>(bind) : -1;
        if (binding >= 0) ClearVar(bind);
        uint32_t child = NewFiber(f.id, si.block, prog_->blocks[si.block].entry, binding);
        Fiber& c = *fibers_[child];
        c.call_pos = StmtPos(f, pc - kWidth<OpCode::CallSkill>);
        c.locals.assign(stack + sp, stack + sp + nargs);
        c.skill_depth = f.skill_depth + 1;
        RunInPlace(child);
        CALLED_OUT();
        break;
      }
      case OpCode::Break:
        FIBER_ONLY();
        at_pc_ = pc;
        pc += kWidth<OpCode::Break>;
        SAVE();
        DoBreakAll(f.id);
        CALLED_OUT();
        break;
      case OpCode::BreakName:
        FIBER_ONLY();
        if (UNPROVEN(A(0) >= prog_->strings.size()))
          FAIL(DiagId::RunIndexOutOfRange, "string", A(0), pc);
        {
          const uint32_t text = A(0);
          at_pc_ = pc;
          pc += kWidth<OpCode::BreakName>;
          SAVE();
          DoBreakName(f.id, prog_->strings[text]);
          CALLED_OUT();
          break;
        }
      case OpCode::Stop:
      case OpCode::Cont:
        FIBER_ONLY();
        pc += kWidth<OpCode::Stop>;
        SAVE();
        if (op == OpCode::Stop) {
          DoStop(StmtPos(f, pc - kWidth<OpCode::Stop>));
        } else {
          DoCont(StmtPos(f, pc - kWidth<OpCode::Stop>));
        }
        CALLED_OUT();
        break;
      case OpCode::Priority:
        FIBER_ONLY();
        at_pc_ = pc;
        pc += kWidth<OpCode::Priority>;
        SAVE();
        DoPriority(f);
        CALLED_OUT();
        break;
      case OpCode::kCount:
        FAIL(DiagId::RunUnknownOpcode, raw, pc);
    }
  }

#undef SAVE
#undef FAIL
#undef YIELD
#undef A
#undef NEED
#undef UNPROVEN
#undef PUSH
#undef BINARY
#undef CHECK_VAR
#undef FIBER_ONLY
#undef CALLED_OUT
}

}  // namespace ilmr
