// The rules of issue 7 (ILMR-NOTES.md, the sections marked "revised") from
// source text: Parse → Check → Lower → run on the VM with the scripted
// doubles of fakes.h. Each test asserts what the rule says happens (a tick,
// a value, an event), so it fails if the rule breaks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bytecode/compile.h"
#include "tests/vm/harness.h"

namespace ilmr::test {
namespace {

Program CompileText(const std::string& text) {
  SourceManager sm;
  DiagnosticEngine diags;
  CompileOptions opt;
  opt.skill_dirs = {std::string(ILMR_SOURCE_DIR) + "/stdlib_skills"};
  FileId f = sm.Add("t.ilmr", text);
  auto p = CompileSource(f, opt, sm, diags);
  std::string all;
  for (const Diagnostic& d : diags.All()) all += FormatText(sm, d) + "\n";
  EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error()) << "\n" << all;
  return p.ok() ? std::move(p.value()) : Program{};
}

FakeSpec SensorAfter(uint64_t ticks, double value = 1) {
  FakeSpec s;
  s.report_after = ticks;
  s.value = value;
  return s;
}

// Index of the first log line that starts with `tick what text`-ish `needle`
// as a substring; SIZE_MAX when none.
size_t LogIndex(const Harness& h, const std::string& needle) {
  for (size_t i = 0; i < h.script.log.size(); ++i)
    if (h.script.log[i].find(needle) != std::string::npos) return i;
  return SIZE_MAX;
}

// ---- 1. skill parameters are bound at the call --------------------------------

TEST(SkillParameters, ReachEveryStatementOfTheBodyIncludingMovements) {
  Harness h(
      CompileText("t = Turn_by(90, 0.5)\n"
                  "wait(t)\n"
                  "\n"
                  "Turn_by(a, c):\n"
                  "speed(0.3)\n"
                  "r = turn(d=a, c=c)\n"
                  "wait(r)\n"));
  ASSERT_TRUE(h.Run(1000));
  ASSERT_EQ(h.script.started_with.count("r = turn(d=a, c=c)"), 1u);
  EXPECT_EQ(h.script.started_with["r = turn(d=a, c=c)"], (std::vector<double>{90, 0.5}));
  EXPECT_EQ(h.Var("t").Ok(), Outcome::Done);
}

TEST(SkillParameters, AQueuedMovementReadsItsParameterWhenItGetsTheLock) {
  // The skill's goahead waits behind the caller's first movement; when it
  // gets the lock its argument is still the call's value.
  Harness h(
      CompileText("goahead(1)\n"
                  "g = Go(1.5)\n"
                  "wait(g)\n"
                  "\n"
                  "Go(len):\n"
                  "m = goahead(len)\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.script.started_with["m = goahead(len)"], (std::vector<double>{1.5}));
  EXPECT_NEAR(h.Var("m").Get(Field::Dist), 1.5, 1e-9);
  EXPECT_GT(h.TickOf(EventKind::CommandGotLock, "goahead", 1), 1u);
}

TEST(SkillParameters, AreVisibleInNestedIfAndWhileAndInExpressions) {
  Harness h(
      CompileText("Count(3, 2)\n"
                  "\n"
                  "Count(n, k):\n"
                  "i = 0\n"
                  "while(i < n)\n"
                  "i = i + 1\n"
                  "endwhile\n"
                  "if(k == 2)\n"
                  "seen = k * 10\n"
                  "endif\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.Value("i"), 3);
  EXPECT_EQ(h.Value("seen"), 20);
  EXPECT_EQ(h.Count(EventKind::RuntimeError), 0);
}

// ---- 2. a skill call expands in place -----------------------------------------

TEST(SkillCallInPlace, TheSkillsMovementQueuesBeforeTheCallersNextMovement) {
  Harness h(
      CompileText("Back\n"
                  "f = goahead(2)\n"
                  "\n"
                  "Back:\n"
                  "speed(-0.4)\n"
                  "b = goahead(-0.5)\n"));
  ASSERT_TRUE(h.Run(1000));
  // The skill's goahead takes the lock at tick 1; the caller's goahead, written
  // after the call, is queued behind it.
  const size_t skill = LogIndex(h, "start b = goahead(-0.5)");
  const size_t caller = LogIndex(h, "start f = goahead(2)");
  ASSERT_NE(skill, SIZE_MAX);
  ASSERT_NE(caller, SIZE_MAX);
  EXPECT_LT(skill, caller);
  EXPECT_EQ(h.script.log[skill].rfind("1 ", 0), 0u) << h.script.log[skill];
  EXPECT_EQ(h.TickOf(EventKind::CommandQueued, "goahead"), 1u);
}

TEST(SkillCallInPlace, NestedSkillsExpandInPlaceToo) {
  Harness h(
      CompileText("Outer\n"
                  "last = goahead(1)\n"
                  "\n"
                  "Outer:\n"
                  "Inner\n"
                  "mid = goahead(2)\n"
                  "\n"
                  "Inner:\n"
                  "first = goahead(3)\n"));
  ASSERT_TRUE(h.Run(1000));
  const size_t first = LogIndex(h, "start first = goahead(3)");
  const size_t mid = LogIndex(h, "start mid = goahead(2)");
  const size_t last = LogIndex(h, "start last = goahead(1)");
  ASSERT_NE(last, SIZE_MAX);
  EXPECT_LT(first, mid);
  EXPECT_LT(mid, last);
}

// ---- 3. guard scope --------------------------------------------------------------

TEST(GuardScope, AnUnfiredGuardInALoopBodyDoesNotHoldTheIteration) {
  Harness h(
      CompileText("n = 0\n"
                  "loop = while(n < 3)\n"
                  "  n = n + 1\n"
                  "  if(n == 3)\n"
                  "    hit = 1\n"
                  "  endif\n"
                  "endwhile\n"
                  "wait(loop)\n"
                  "after = 1\n"));
  ASSERT_TRUE(h.Run(100));
  EXPECT_FALSE(h.vm->Stalled());
  EXPECT_EQ(h.Value("n"), 3);
  EXPECT_EQ(h.Value("hit"), 1);
  EXPECT_EQ(h.Value("after"), 1);
  EXPECT_EQ(h.Var("loop").Ok(), Outcome::Done);
  EXPECT_EQ(h.Count(EventKind::GuardDropped), 2);  // iterations 1 and 2
  EXPECT_EQ(h.Count(EventKind::GuardFired), 1);
  // Iterations that complete within a tick go on in the same tick.
  EXPECT_EQ(h.TickOf(EventKind::BlockEnded, "while"), 1u);
}

TEST(GuardScope, AGuardStaysArmedWhileItsIterationHasACommandRunning) {
  // The 4.5.5 shape: the iteration's sensor runs 10 ticks, then the guard fires.
  Harness h(
      CompileText("cnt = 0\n"
                  "loop = while(cnt < 3)\n"
                  "  door = sensor(scanner,door,left)\n"
                  "  if(door)\n"
                  "    cnt = cnt + 1\n"
                  "  endif\n"
                  "endwhile\n"));
  h.script.by_name["sensor"] = SensorAfter(10);
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.Value("cnt"), 3);
  EXPECT_EQ(h.Count(EventKind::GuardDropped), 0);
  EXPECT_EQ(h.TickOf(EventKind::GuardFired, "", 2), 31u);
}

TEST(GuardScope, ATopLevelGuardWatchesAsLongAsTheTaskHasWork) {
  Harness h(
      CompileText("if(x == 1)\n"
                  "  seen = 1\n"
                  "endif\n"
                  "if(x == 2)\n"
                  "  never = 1\n"
                  "endif\n"
                  "\n"
                  "wait(0.5)\n"
                  "x = 1\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.TickOf(EventKind::GuardFired), 51u);
  EXPECT_EQ(h.Value("seen"), 1);
  // The other one is dropped when nothing else is left: at the end.
  EXPECT_EQ(h.Count(EventKind::GuardDropped), 1);
  EXPECT_EQ(h.TickOf(EventKind::GuardDropped), 51u);
  EXPECT_EQ(h.Value("never"), 0);
}

TEST(GuardScope, TheLastEvaluationSeesWhatEndedInTheSameTick) {
  // The guard's scope (the iteration) runs out of work in the tick the
  // sensor ends; the last evaluation comes after the commands ran, so it fires.
  Harness h(
      CompileText("loop = while(k < 1)\n"
                  "  s = sensor(scanner,door,left)\n"
                  "  if(s.value == 7)\n"
                  "    k = 1\n"
                  "  endif\n"
                  "endwhile\n"));
  h.script.by_name["sensor"] = SensorAfter(5, 7);
  ASSERT_TRUE(h.Run(100));
  EXPECT_EQ(h.Value("k"), 1);
  EXPECT_EQ(h.Count(EventKind::GuardDropped), 0);
}

TEST(GuardScope, AGuardInASkillLivesAsLongAsTheCall) {
  Harness h(
      CompileText("o = Watch\n"
                  "wait(o)\n"
                  "after = 1\n"
                  "\n"
                  "Watch:\n"
                  "m = goahead(1)\n"
                  "if(m)\n"
                  "  arrived = 1\n"
                  "endif\n"
                  "if(m.dist > 5)\n"
                  "  far = 1\n"
                  "endif\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.Value("arrived"), 1);
  EXPECT_EQ(h.Value("far"), 0);
  EXPECT_EQ(h.Value("after"), 1);
  EXPECT_EQ(h.Var("o").Ok(), Outcome::Done);
  EXPECT_EQ(h.Count(EventKind::GuardDropped), 1);
}

// ---- 4. stop / cont ----------------------------------------------------------------

TEST(StopRule, StopPausesTheMovementWhileTimersSensorsAndCursorsGoOn) {
  Harness h(
      CompileText("g = goahead(1)\n"
                  "wait(0.03)\n"
                  "stop\n"
                  "wait(0.06)\n"
                  "cont\n"
                  "\n"
                  "wait(0.1)\n"
                  "z = 1\n"
                  "\n"
                  "s = sensor(scanner,door,left)\n"
                  "\n"
                  "wait(0.05)\n"
                  "a = actuator(brake,on)\n"));
  h.script.by_name["sensor"] = SensorAfter(5);
  h.Run(4);
  ASSERT_TRUE(h.vm->Stopped());
  EXPECT_TRUE(h.Logged("4 suspend g = goahead(1)"));
  const double dist = h.Var("g").Get(Field::Dist);
  h.Run(5);                                      // ticks 5..9: stopped
  EXPECT_EQ(h.Var("g").Get(Field::Dist), dist);  // the movement stands
  EXPECT_TRUE(h.Var("s").Status());              // the sensor went on (tick 6)
  EXPECT_FALSE(h.Var("a").Status());             // the actuator request is held
  ASSERT_TRUE(h.Run());
  EXPECT_TRUE(h.Logged("10 resume g = goahead(1)"));  // wait(0.06) was not frozen
  EXPECT_TRUE(h.Logged("10 start a = actuator(brake,on)"));
  EXPECT_EQ(h.TickOf(EventKind::VariableWritten, "z"), 11u);  // its timer ran through the stop
  EXPECT_EQ(h.Var("g").Ok(), Outcome::Done);
  EXPECT_NEAR(h.Var("g").Get(Field::Dist), 1.0, 1e-9);
  EXPECT_EQ(h.TickOf(EventKind::CommandEnded, "goahead"), 17u);  // 3 ticks + 7 after cont
}

TEST(StopRule, QueuedMovementsWaitForCont) {
  Harness h(
      CompileText("stop\n"
                  "g = goahead(1)\n"
                  "wait(0.2)\n"
                  "cont\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.TickOf(EventKind::CommandGotLock, "goahead"), 21u);
  EXPECT_EQ(h.Var("g").Ok(), Outcome::Done);
}

TEST(StopRule, AStopThatNothingCanContIsAStall) {
  Harness h(
      CompileText("goahead(1)\n"
                  "wait(0.05)\n"
                  "stop\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_TRUE(h.vm->Stalled());
  EXPECT_EQ(h.vm->StallPos().line, 3u);
  EXPECT_NE(h.vm->StallDetail().find("stopped"), std::string::npos) << h.vm->StallDetail();
  EXPECT_EQ(h.Count(EventKind::TaskEnded), 0);
}

// ---- 5. a stall is a failure, not a success ------------------------------------------

TEST(StallRule, AWaitOnAVariableNothingCanSetStallsTheTask) {
  Harness h(
      CompileText("x = sensor(battery)\n"
                  "if(x < 10)\n"
                  "  low = 1\n"
                  "endif\n"
                  "wait(low)\n"
                  "goahead(1)\n"));
  FakeSpec battery = SensorAfter(3, 30);
  battery.start_value = 30;  // a first reading at start, as the runtime's sensor gives
  h.script.by_name["sensor"] = battery;
  ASSERT_TRUE(h.Run(1000));
  EXPECT_TRUE(h.vm->Stalled());
  EXPECT_EQ(h.vm->TickCount(), 4u);  // the sensor ended at tick 4: nothing can set `low` now
  EXPECT_EQ(h.vm->StallPos().line, 5u);
  EXPECT_NE(h.vm->StallDetail().find("`low`"), std::string::npos) << h.vm->StallDetail();
  EXPECT_EQ(h.Count(EventKind::TaskStalled), 1);
  EXPECT_EQ(h.Count(EventKind::TaskEnded), 0);
  EXPECT_EQ(h.Count(EventKind::CommandStarted, "goahead"), 0);
}

TEST(StallRule, NoStallWhileATimerOrACommandCanStillSetIt) {
  Harness h(
      CompileText("wait(v)\n"
                  "w = 1\n"
                  "wait(u)\n"
                  "done = 1\n"
                  "\n"
                  "wait(0.5)\n"
                  "v = 1\n"
                  "\n"
                  "u = goahead(2)\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_FALSE(h.vm->Stalled());
  EXPECT_EQ(h.Value("done"), 1);
  // v is set at tick 51 after the first block's cursor was visited: it
  // goes on at tick 52.
  EXPECT_EQ(h.TickOf(EventKind::TaskEnded), 52u);
}

// ---- a lone variable in a condition: its command ended well --------------------------
// Seed Figure 20: `Ok=Turn(right)` then `If(Ok)`; "when the turn has been
// done, the variable Ok gets a value 1". status is 1 however the command
// ended (so wait(v) never hangs), but `if(v)` fires only for an end that
// went well: not for ok = broken or failed (docs/LANGUAGE.md).

// Runs `ok = turn(right)`, `if(ok)` and `wait(ok)` with the turn scripted as
// `spec`: whether the guard fired and the wait ended.
struct TurnResult {
  bool fired = false;
  bool waited = false;
  Outcome outcome = Outcome::None;
  int dropped = 0;
};
TurnResult IfOnTurn(const FakeSpec& spec) {
  Harness h(
      CompileText("ok = turn(right)\n"
                  "if(ok)\n"
                  "  went = 1\n"
                  "endif\n"
                  "wait(ok)\n"
                  "after = 1\n"));
  h.script.by_name["turn"] = spec;
  EXPECT_TRUE(h.Run(1000));
  EXPECT_FALSE(h.vm->Stalled());
  return {h.Value("went") == 1, h.Value("after") == 1, h.Var("ok").Ok(),
          h.Count(EventKind::GuardDropped)};
}

TEST(CommandResult, IfOnATurnThatFailedDoesNotFireButWaitEnds) {
  FakeSpec failed;
  failed.metres = 0.5;
  failed.fail = true;
  const TurnResult r = IfOnTurn(failed);
  EXPECT_EQ(r.outcome, Outcome::Failed);
  EXPECT_TRUE(r.waited);  // status 1: wait(ok) ended
  EXPECT_FALSE(r.fired);
  EXPECT_EQ(r.dropped, 1);  // reported as a guard that never fired
}

TEST(CommandResult, IfOnATurnThatWasDoneFires) {
  FakeSpec done;
  done.metres = 0.5;
  const TurnResult r = IfOnTurn(done);
  EXPECT_EQ(r.outcome, Outcome::Done);
  EXPECT_TRUE(r.waited);
  EXPECT_TRUE(r.fired);
  EXPECT_EQ(r.dropped, 0);
}

TEST(CommandResult, IfOnATurnEndedByBreakDoesNotFire) {
  Harness h(
      CompileText("ok = turn(right)\n"
                  "if(ok)\n"
                  "  went = 1\n"
                  "endif\n"
                  "\n"
                  "wait(0.05)\n"
                  "break(turn)\n"));
  FakeSpec slow;
  slow.metres = 100;
  h.script.by_name["turn"] = slow;
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.Var("ok").Ok(), Outcome::Broken);
  EXPECT_EQ(h.Var("ok").Get(Field::Status), 1);
  EXPECT_EQ(h.Value("went"), 0);
}

TEST(CommandResult, AnAssignedValueAndAForeverReadingAreTrue) {
  Harness h(
      CompileText("x = 0\n"
                  "if(x)\n"
                  "  a = 1\n"
                  "endif\n"
                  "d = sensor(scanner,door,forever)\n"
                  "if(d)\n"
                  "  b = 1\n"
                  "  break(d)\n"
                  "endif\n"));
  FakeSpec every;
  every.every = 5;
  h.script.by_name["sensor"] = every;
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.Value("a"), 1);  // status 1 by the assignment, ok done
  EXPECT_EQ(h.Value("b"), 1);  // status 1 with the reading while it runs (ok 0)
}

// ---- 7. every event carries its statement's location -----------------------------------

TEST(EventLocations, VariableWritesBreaksAndErrorsNameTheirStatement) {
  Harness h(
      CompileText("f = followwall(middle)\n"
                  "\n"
                  "a = 1\n"
                  "b = 2\n"
                  "wait(0.02)\n"
                  "c = 0\n"
                  "break(followwall)\n"
                  "d = 1 / c\n"));
  h.script.by_name["followwall"].metres = 100;
  ASSERT_TRUE(h.Run(100));
  auto line_of = [&](EventKind kind, const std::string& subject) -> uint32_t {
    for (const Event& e : h.trace.Events())
      if (e.kind == kind && (subject.empty() || e.subject == subject)) return e.pos.line;
    return 0;
  };
  EXPECT_EQ(line_of(EventKind::VariableWritten, "a"), 3u);
  EXPECT_EQ(line_of(EventKind::VariableWritten, "b"), 4u);
  EXPECT_EQ(line_of(EventKind::VariableWritten, "c"), 6u);
  EXPECT_EQ(line_of(EventKind::Break, ""), 7u);
  EXPECT_EQ(line_of(EventKind::RuntimeError, ""), 8u);
}

// ---- 8. a while whose body only computes runs inline ---------------------------------

// The variable writes (name, value, tick, line) of a run, without block events
// and without `z` (which only the forked shape clears).
std::vector<std::string> Writes(const Harness& h) {
  std::vector<std::string> out;
  for (const Event& e : h.trace.Events()) {
    if (e.kind != EventKind::VariableWritten || e.subject == "z") continue;
    out.push_back(e.subject + "=" + std::to_string(e.value) + "@" + std::to_string(e.tick) + ":" +
                  std::to_string(e.pos.line));
  }
  return out;
}

TEST(InlineWhile, BehavesAsTheForkedBodyButForksNoBlock) {
  // The same loop twice: inline (assignments only), and forked (the body also
  // clears a variable nothing reads, which is a command, so it needs a block).
  const std::string head = "z = 0\ni = 0\nj = 0\nloop = while(i < 50)\ni = i + 1\nj = j + i\n";
  Harness in(CompileText(head + "// (no clear)\nendwhile\nwait(loop)\nafter = j\n"));
  Harness forked(CompileText(head + "clear(z)\nendwhile\nwait(loop)\nafter = j\n"));
  ASSERT_TRUE(in.Run(100));
  ASSERT_TRUE(forked.Run(100));
  EXPECT_EQ(in.Value("after"), 1275);
  EXPECT_EQ(forked.Value("after"), 1275);
  EXPECT_EQ(in.Var("loop").Ok(), Outcome::Done);
  EXPECT_EQ(in.vm->TickCount(), forked.vm->TickCount());
  const std::vector<std::string> wi = Writes(in), wf = Writes(forked);
  EXPECT_EQ(wi.size(), wf.size());
  for (size_t k = 0; k < std::min(wi.size(), wf.size()); ++k) EXPECT_EQ(wi[k], wf[k]) << k;
  // 50 iterations: 50 body blocks forked in one shape, none in the other.
  EXPECT_EQ(forked.Count(EventKind::BlockStarted, "block"), 51);
  EXPECT_EQ(in.Count(EventKind::BlockStarted, "block"), 1);
}

// The budget is charged to the work done: a forked body's instructions count
// against its while, as an inline body's do. With 120 instructions a tick,
// the forked loop (13 instructions an iteration: cond 3, JmpF, Fork, Join,
// Jmp, and the body's LoadV PushK Add StoreV Clear End) runs 10 iterations
// in the first tick (it was 18 when only the while's 7 counted); the inline
// one (9: cond 3, JmpF, LoadV PushK Add StoreV, Jmp) runs 14.
TEST(InlineWhile, TheBudgetIsChargedToTheWorkDone) {
  VmConfig cfg;
  cfg.instructions_per_tick = 120;
  Harness in(CompileText("i = 0\nwhile(i < 1000)\ni = i + 1\nendwhile\n"), cfg);
  Harness forked(CompileText("i = 0\nz = 0\nwhile(i < 1000)\ni = i + 1\nclear(z)\nendwhile\n"),
                 cfg);
  in.Run(1);
  forked.Run(1);
  EXPECT_EQ(in.Value("i"), 14);
  EXPECT_EQ(forked.Value("i"), 10);
  ASSERT_TRUE(in.Run());
  ASSERT_TRUE(forked.Run());
  EXPECT_EQ(in.Value("i"), 1000);
  EXPECT_EQ(forked.Value("i"), 1000);
  // Nested work is charged to the outermost while: an inner loop in the body
  // does not get a fresh budget per iteration of the outer one.
  Harness nested(CompileText("while(i < 100)\ni = i + 1\nk = 0\nwhile(k < 100)\nk = k + 1\n"
                             "endwhile\nendwhile\n"),
                 cfg);
  nested.Run(1);
  EXPECT_EQ(nested.Value("i"), 1);
  EXPECT_LT(nested.Value("k"), 14);
  ASSERT_TRUE(nested.Run());
  EXPECT_EQ(nested.Value("i"), 100);
}

// A body that needs a block keeps it: a wait in the body holds the body only
// (the condition is evaluated after the whole iteration), and a command in it
// is ended by break(while) together with the loop.
TEST(InlineWhile, ABodyWithAWaitOrACommandStillRunsAsABlock) {
  Harness h(
      CompileText("i = 0\nloop = while(i < 3)\ni = i + 1\nwait(0.1)\nendwhile\n"
                  "wait(loop)\ndone = i\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.Value("done"), 3);
  EXPECT_EQ(h.Count(EventKind::BlockStarted, "block"), 4);
  EXPECT_EQ(h.TickOf(EventKind::BlockEnded, "while"), 31u);
}

// ---- 9. the tick's bookkeeping follows what changed -------------------------------------

// Commands end at different ticks among others still running; the count of
// active commands, the command list (start order) and the order commands
// are ticked in stay right however the ended records are compacted.
TEST(Bookkeeping, ActiveCountsAndStartOrderSurviveCompaction) {
  std::string text;
  const int n = 40;
  for (int i = 0; i < n; ++i) text += "s" + std::to_string(i) + " = sensor(scanner, door)\n";
  Harness h(CompileText(text));
  // s_i reports (and ends) i % 9 ticks after its start; every 9th never does.
  auto after = [](int i) { return static_cast<uint64_t>(i % 9); };
  for (int i = 0; i < n; ++i) {
    FakeSpec spec;
    spec.report_after = after(i);
    h.script.by_text["s" + std::to_string(i) + " = sensor(scanner, door)"] = spec;
  }
  h.Load();
  for (uint64_t t = 1; t <= 12; ++t) {
    h.vm->Tick();
    // Started in tick 1; s_i with after(i) = k > 0 ends in tick 1 + k.
    size_t alive = 0;
    for (int i = 0; i < n; ++i) alive += after(i) == 0 || 1 + after(i) > t;
    EXPECT_EQ(h.vm->ActiveCommands(), alive) << "tick " << t;
    std::vector<const CommandRecord*> list = h.vm->CommandList();
    EXPECT_EQ(list.size(), alive);
    for (size_t k = 1; k < list.size(); ++k) EXPECT_LT(list[k - 1]->site, list[k]->site);
  }
  // Within a tick, the reports come in start order.
  std::vector<std::string> reports;
  for (const std::string& l : h.script.log)
    if (l.rfind("5 report", 0) == 0) reports.push_back(l);
  ASSERT_EQ(reports.size(), 4u);  // s4, s13, s22, s31
  EXPECT_NE(reports[0].find("s4 "), std::string::npos);
  EXPECT_NE(reports[3].find("s31 "), std::string::npos);
  EXPECT_FALSE(h.vm->Finished());
}

// ---- 10. events are built only for a sink that wants them ---------------------------

class Picky : public TraceSink {
 public:
  void OnEvent(const Event& e) override { kinds.push_back(e.kind); }
  std::vector<EventKind> kinds;
};

TEST(TraceInterest, OnlyTheKindsASinkAskedForAreDelivered) {
  const std::string text =
      "i = 0\nz = 0\nwhile(i < 5)\ni = i + 1\nclear(z)\nendwhile\ng = goahead(1)\n";
  Harness all(CompileText(text));
  ASSERT_TRUE(all.Run(1000));
  Picky picky;
  picky.SetInterest(EventBit(EventKind::CommandStarted) | EventBit(EventKind::CommandEnded));
  Harness some(CompileText(text));
  some.vm->SetTrace(&picky);
  ASSERT_TRUE(some.Run(1000));
  // The same run (same values, same end), only the asked-for kinds.
  EXPECT_EQ(some.Value("i"), 5);
  EXPECT_EQ(some.vm->TickCount(), all.vm->TickCount());
  ASSERT_EQ(picky.kinds.size(), 2u);
  EXPECT_EQ(picky.kinds[0], EventKind::CommandStarted);
  EXPECT_EQ(picky.kinds[1], EventKind::CommandEnded);
  EXPECT_GT(all.Count(EventKind::VariableWritten), 5);
  EXPECT_GT(all.Count(EventKind::BlockStarted), 5);
}

TEST(TraceInterest, ASinkMayWidenItsInterestWhileTheTaskRuns) {
  Harness h(CompileText("wait(0.05)\na = 1\n"));
  h.trace.SetInterest(EventBit(EventKind::TaskEnded));
  h.Run(2);
  EXPECT_EQ(h.trace.Events().size(), 0u);
  h.trace.SetInterest(kAllEvents);
  ASSERT_TRUE(h.Run(100));
  EXPECT_EQ(h.Count(EventKind::VariableWritten, "a"), 1);
  EXPECT_EQ(h.Count(EventKind::TaskEnded), 1);
  EXPECT_EQ(h.Count(EventKind::TaskStarted), 0);
}

// ---- 11. a verified program runs without the checks the verifier proved -----------

TEST(TrustedDispatch, AVerifiedProgramGivesTheSameTraceAsAChecked) {
  const std::string text =
      "n = 0\nloop = while(n < 3)\n  d = sensor(scanner, door)\n  if(d)\n    n = n + 1\n"
      "  endif\nendwhile\nwait(loop)\nm = goahead(n)\nwait(m)\nk = 10 / n\n";
  Harness checked(CompileText(text));
  Harness trusted(CompileText(text));
  checked.script.by_name["sensor"] = SensorAfter(3);
  trusted.script.by_name["sensor"] = SensorAfter(3);
  checked.vm->Load(checked.program);
  trusted.vm->Load(trusted.program, Vm::ProgramTrust::Verified);
  checked.vm->Tick();
  trusted.vm->Tick();
  ASSERT_TRUE(checked.Run(1000));
  ASSERT_TRUE(trusted.Run(1000));
  EXPECT_EQ(trusted.Text(), checked.Text());
  EXPECT_EQ(trusted.Value("k"), 10.0 / 3);
}

// What the verifier cannot prove is still checked in the trusted loop.
TEST(TrustedDispatch, DivisionByZeroIsStillARuntimeError) {
  Harness h(CompileText("z = 0\nk = 1 / z\nafter = 1\n"));
  h.vm->Load(h.program, Vm::ProgramTrust::Verified);
  h.vm->Tick();
  ASSERT_TRUE(h.Run(100));
  EXPECT_EQ(h.Count(EventKind::RuntimeError), 1);
  EXPECT_EQ(h.Value("after"), 0);
}

// A bound `while` in a loop body is reset when its cursor forks it, so the
// second iteration's wait(inner) waits for the second inner loop (it passed
// at once on the first one's status before).
TEST(WhileRule, ABoundWhileInALoopBodyIsResetWhenItStarts) {
  Harness h(CompileText(
      "k = 0\ndone = 0\nwhile(k < 2)\nk = k + 1\nj = 0\ninner = while(j < 3)\nwait(0.1)\n"
      "j = j + 1\nendwhile\nwait(inner)\ndone = done + j\nendwhile\n"));
  ASSERT_TRUE(h.Run(1000));
  EXPECT_EQ(h.Value("done"), 6);
}

// ---- the runaway detector (BAD-INPUTS S-11) ---------------------------------

// A loop that yields at the instruction budget tick after tick is halted
// after VmConfig::runaway_ticks in a row (RunRunawayLoop, at the `while`),
// while the other blocks keep their tick rate.
TEST(RunawayLoop, ASpinningLoopIsHaltedAfterTheLimitAndTheOtherBlocksGoOn) {
  VmConfig cfg;
  cfg.runaway_ticks = 300;
  Harness h(CompileText("w = while(1 == 1)\nn = n + 1\nendwhile\n\nwait(1)\nafter = 1\n"), cfg);
  ASSERT_TRUE(h.Run(1000));
  ASSERT_EQ(h.Count(EventKind::RuntimeError), 1);
  const Event* error = nullptr;
  for (const Event& e : h.trace.Events())
    if (e.kind == EventKind::RuntimeError) error = &e;
  ASSERT_NE(error, nullptr);
  EXPECT_THAT(error->detail, testing::HasSubstr("ran at the instruction budget for 300 ticks"));
  EXPECT_THAT(error->detail, testing::HasSubstr("[RunRunawayLoop]"));
  EXPECT_EQ(error->pos.line, 1u);
  EXPECT_NEAR(static_cast<double>(error->tick), 300, 2);
  EXPECT_EQ(h.Var("w").Ok(), Outcome::Failed);
  // The other block's timer (1 s: 100 ticks) ran on time while the loop spun.
  EXPECT_EQ(h.Value("after"), 1);
  EXPECT_NEAR(static_cast<double>(h.TickOf(EventKind::VariableWritten, "after")), 100, 1);
  EXPECT_GT(h.Value("n"), 300 * 100.0);  // it did spin, at the budget
}

// A loop that waits in every iteration never counts as a runaway, however
// long it runs; nor does a long computation below the limit.
TEST(RunawayLoop, ALoopThatWaitsOrEndsInTimeIsNever) {
  VmConfig cfg;
  cfg.runaway_ticks = 50;
  Harness waits(CompileText("k = 0\nwhile(k < 100)\nwait(0.1)\nk = k + 1\nendwhile\n"), cfg);
  ASSERT_TRUE(waits.Run(5000));
  EXPECT_EQ(waits.Count(EventKind::RuntimeError), 0);
  EXPECT_EQ(waits.Value("k"), 100);
  // Spinning about 36 ticks at a time, three times, with a pause between:
  // never 50 ticks in a row, so never a runaway; the same spinning in one
  // go is one. (A `while` does not hold its block's cursor: the body waits
  // for the inner loop by its variable, then pauses.)
  VmConfig small = cfg;
  small.instructions_per_tick = 100;
  Harness bursts(CompileText("k = 0\nw = while(k < 3)\nk = k + 1\nj = 0\n"
                             "inner = while(j < 400)\nj = j + 1\nendwhile\n"
                             "wait(inner)\nwait(0.05)\nendwhile\n"),
                 small);
  ASSERT_TRUE(bursts.Run(5000));
  EXPECT_EQ(bursts.Count(EventKind::RuntimeError), 0);
  EXPECT_EQ(bursts.Value("k"), 3);
  EXPECT_EQ(bursts.Value("j"), 400);
  Harness at_once(CompileText("j = 0\nwhile(j < 1200)\nj = j + 1\nendwhile\n"), small);
  ASSERT_TRUE(at_once.Run(5000));
  EXPECT_EQ(at_once.Count(EventKind::RuntimeError), 1);
  EXPECT_LT(at_once.Value("j"), 1200);
  Harness computes(CompileText("i = 0\nwhile(i < 30000)\ni = i + 1\nendwhile\n"), cfg);
  ASSERT_TRUE(computes.Run(1000));
  EXPECT_EQ(computes.Count(EventKind::RuntimeError), 0);
  EXPECT_EQ(computes.Value("i"), 30000);
  EXPECT_GT(computes.vm->TickCount(), 10u);
}

// ---- 12. reaction latency in ticks (issue 17; docs/LANGUAGE.md, "Timing") ---------

// A reading arrives (the sensor command, ticked before the fibers, writes
// its variable and ends) → the guard on it fires → the command in its body
// starts: all in the tick the reading arrived, whatever else is running;
// the started command gets its first Tick in the next tick.
TEST(ReactionLatency, ReadingToGuardToStartInOneTick) {
  for (int others : {0, 1000}) {
    SCOPED_TRACE(others);
    std::string text = "d = sensor(scanner, door)\nif(d)\ng = goahead(0.1)\nendif\n";
    for (int i = 0; i < others; ++i) text += "\nsensor(scanner, door, left)";
    Harness h(CompileText(text + "\n"));
    h.script.by_text["d = sensor(scanner, door)"] = SensorAfter(5);
    h.Run(20);
    const uint64_t reading = h.TickOf(EventKind::CommandEnded, "sensor");
    EXPECT_EQ(reading, 6u);
    EXPECT_EQ(h.TickOf(EventKind::GuardFired), reading);
    EXPECT_EQ(h.TickOf(EventKind::CommandStarted, "goahead"), reading);
    EXPECT_TRUE(h.Logged("7 arrive g = goahead(0.1)"));  // 0.1 m: its first tick arrives
  }
}

// break, break(name), stop and priority act on the running movement in the
// tick their statement runs (Halt / Suspend at once, not at a later tick).
TEST(ReactionLatency, ProtectiveStatementsReachTheMovementInTheirTick) {
  for (const std::string reaction : {"break", "break(goahead)", "stop"}) {
    SCOPED_TRACE(reaction);
    Harness h(CompileText("g = goahead(10)\n\nwait(0.05)\n" + reaction + "\n"));
    h.script.by_name["goahead"].metres = 100;
    h.Run(20);
    const std::string what = reaction == "stop" ? "suspend" : "halt";
    EXPECT_TRUE(h.Logged("6 " + what + " g = goahead(10)")) << h.Text();
  }
}

}  // namespace
}  // namespace ilmr::test
