// One test per rule of ILMR-NOTES.md ("Blocks and the cursor", "Movement
// lock", "if / while", "Variables", "Stopping things", "Skills") on
// hand-assembled programs with scripted doubles. Each asserts the tick at
// which something happens, so it fails if its rule breaks.
#include <gtest/gtest.h>

#include <limits>

#include "bytecode/verify.h"
#include "grammar/diagnostics.h"
#include "tests/vm/asm_helper.h"
#include "tests/vm/harness.h"

namespace ilmr::test {
namespace {

using C = CommandId;

FakeSpec SensorAt(uint64_t tick, double value = 1) {
  FakeSpec s;
  s.report_tick = tick;
  s.value = value;
  return s;
}

FakeSpec Metres(double m, bool linkable = false) {
  FakeSpec s;
  s.metres = m;
  s.linkable = linkable;
  return s;
}

// ---- Blocks and the cursor ---------------------------------------------------

TEST(BlocksRule, StartingACommandDoesNotStopTheCursor) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Sensor, 1, "s", {}, "s=sensor(scanner)");
  a.Assign(b, "x", 1);
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["s=sensor(scanner)"] = SensorAt(50);
  h.Load();
  h.vm->Tick();
  EXPECT_EQ(h.Value("x"), 1);
  EXPECT_FALSE(h.Var("s").Status());
  EXPECT_TRUE(h.Run());
  EXPECT_EQ(h.vm->TickCount(), 50u);
}

TEST(BlocksRule, WaitSecondsStopsTheCursor) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Assign(b, "x", 1);
  a.WaitT(b, 0.5);
  a.Assign(b, "x", 2);
  a.End(b);
  Harness h(a.Finish());
  h.Run(50);
  EXPECT_EQ(h.Value("x"), 1);
  h.vm->Tick();
  EXPECT_EQ(h.Value("x"), 2);  // 0.5 s = 50 ticks after tick 1
  EXPECT_TRUE(h.vm->Finished());
}

TEST(BlocksRule, InitStopsTheCursorUntilItEnds) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Init(b, 1);
  a.Assign(b, "x", 1);
  a.End(b);
  Harness h(a.Finish());
  FakeSpec init;
  init.ticks = 3;
  h.script.by_name["init"] = init;
  h.Run(3);
  EXPECT_EQ(h.vm->FindVariable("x").has_value() ? h.Value("x") : 0, 0);
  h.vm->Tick();
  EXPECT_EQ(h.Value("x"), 1);
}

TEST(BlocksRule, WaitVariableStopsTheCursorUntilStatusIsOne) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Sensor, 1, "d", {}, "d=sensor(scanner,door)");
  a.WaitV(b, "d");
  a.Assign(b, "x", 1);
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["d=sensor(scanner,door)"] = SensorAt(30);
  h.Run(29);
  EXPECT_EQ(h.Value("x"), 0);
  h.vm->Tick();
  EXPECT_EQ(h.Value("x"), 1);
}

TEST(BlocksRule, BlocksOnOneLevelRunSideBySide) {
  Asm a;
  uint32_t b1 = a.TopBlock(1);
  a.WaitT(b1, 1);
  a.Assign(b1, "a", 1);
  a.End(b1);
  uint32_t b2 = a.TopBlock(4);
  a.Assign(b2, "b", 1);
  a.End(b2);
  Harness h(a.Finish());
  h.Run(1);
  EXPECT_EQ(h.Value("b"), 1);
  EXPECT_EQ(h.Value("a"), 0);
}

TEST(BlocksRule, BlockCompletesWhenEverythingItStartedIsComplete) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Goahead, 1, "g", {Asm::Num(0, 1)}, "g=goahead(1)");
  a.End(b);
  Harness h(a.Finish());
  EXPECT_TRUE(h.Run());
  // The cursor passed End at tick 1; the block ends with its command at 11.
  EXPECT_EQ(h.TickOf(EventKind::BlockEnded, "block"), 11u);
  EXPECT_EQ(h.TickOf(EventKind::CommandEnded, "goahead"), 11u);
  EXPECT_EQ(h.TickOf(EventKind::TaskEnded), 11u);
}

TEST(BlocksRule, CommandsAreTickedInStartOrder) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Actuator, 1, "", {}, "actuator(a)");
  a.Cmd(b, C::Actuator, 2, "", {}, "actuator(b)");
  a.Cmd(b, C::Actuator, 3, "", {}, "actuator(c)");
  a.End(b);
  Harness h(a.Finish());
  FakeSpec two;
  two.ticks = 2;
  h.script.by_name["actuator"] = two;
  h.Run();
  std::vector<std::string> at2;
  for (const auto& l : h.script.log)
    if (l.rfind("2 tick", 0) == 0) at2.push_back(l);
  EXPECT_EQ(at2, (std::vector<std::string>{"2 tick actuator(a)", "2 tick actuator(b)",
                                           "2 tick actuator(c)"}));
}

// ---- Movement lock ----------------------------------------------------------

TEST(MovementLockRule, OneMovementAtATimeInFifoOrderCursorGoesOn) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Goahead, 1, "m1", {Asm::Num(0, 1)}, "m1=goahead(1)");
  a.Cmd(b, C::Turn, 2, "m2", {}, "m2=turn(left)");
  a.Cmd(b, C::Goahead, 3, "m3", {Asm::Num(0, 2)}, "m3=goahead(2)");
  a.Assign(b, "x", 1);
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["m2=turn(left)"] = Metres(0.5);
  h.Run(1);
  EXPECT_EQ(h.Value("x"), 1);  // the cursor did not wait for the lock
  EXPECT_EQ(h.vm->QueuedMovements(), 2u);
  h.Run();
  EXPECT_EQ(h.TickOf(EventKind::CommandGotLock, "", 0), 1u);
  EXPECT_EQ(h.TickOf(EventKind::CommandGotLock, "turn"), 11u);
  EXPECT_EQ(h.TickOf(EventKind::CommandGotLock, "goahead", 1), 16u);
  EXPECT_EQ(h.TickOf(EventKind::CommandEnded, "goahead", 1), 36u);
}

TEST(MovementLockRule, QueuedMovementReadsVariableArgumentsWhenItGetsTheLock) {
  Asm a;
  uint32_t b1 = a.TopBlock(1);
  a.Cmd(b1, C::Goahead, 1, "", {Asm::Num(0, 1)}, "goahead(1)");
  a.Cmd(b1, C::GotoXY, 2, "", {a.VarArg(0, "door")}, "gotoxy(door)");
  a.End(b1);
  uint32_t b2 = a.TopBlock(4);
  a.Cmd(b2, C::Sensor, 4, "door", {}, "door=sensor(scanner,door)");
  a.End(b2);
  Harness h(a.Finish());
  FakeSpec door = SensorAt(5);
  door.pose = {7, 2, 0};
  door.has_pose = true;
  h.script.by_text["door=sensor(scanner,door)"] = door;
  h.Run();
  EXPECT_TRUE(h.Logged("11 goal 7.000000 gotoxy(door)"));
}

TEST(MovementLockRule, LinkingHandsOverWithoutAStop) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Goahead, 1, "", {Asm::Num(0, 1)}, "goahead(1)");
  a.Cmd(b, C::Goahead, 2, "", {}, "goahead(2)");
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["goahead(2)"] = Metres(2, true);
  h.Run();
  ASSERT_EQ(h.Count(EventKind::CommandLinked), 1);
  // 0.5 m left at tick 7 (0.1 m per tick from tick 2): the next starts then.
  EXPECT_EQ(h.TickOf(EventKind::CommandLinked), 7u);
  EXPECT_TRUE(h.Logged("7 start-linked goahead(2)"));
  EXPECT_FALSE(h.Logged("7 arrive goahead(1)"));
}

TEST(MovementLockRule, NoLinkWhenTheNextCannotPlanFromTheHandover) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Goahead, 1, "", {Asm::Num(0, 1)}, "goahead(1)");
  a.Cmd(b, C::Goahead, 2, "", {}, "goahead(2)");
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["goahead(2)"] = Metres(2, false);
  h.Run();
  EXPECT_EQ(h.Count(EventKind::CommandLinked), 0);
  EXPECT_TRUE(h.Logged("11 start goahead(2)"));
}

// ---- if / while --------------------------------------------------------------

TEST(IfRule, GuardIsAWhenThatDoesNotStopTheCursor) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  uint32_t body = a.If(b, 1, a.VarTrue("s"));
  a.AddTo(body, "x", 1);
  a.End(body);
  a.Assign(b, "y", 1);
  a.End(b);
  uint32_t b2 = a.TopBlock(5);
  a.Cmd(b2, C::Sensor, 5, "s", {}, "s=sensor(scanner)");
  a.End(b2);
  Harness h(a.Finish());
  h.script.by_text["s=sensor(scanner)"] = SensorAt(20);
  h.Run(1);
  EXPECT_EQ(h.Value("y"), 1);
  EXPECT_EQ(h.Value("x"), 0);
  h.Run();
  EXPECT_EQ(h.TickOf(EventKind::GuardFired), 20u);
  EXPECT_EQ(h.Value("x"), 1);  // the body ran once
}

// ILMR-NOTES "Failures": a one-shot reading under a watching guard stays
// live. The reading (0.1 per tick from its first report at tick 2) ends
// done at 0.2; the guard `if(b > 5)` keeps it reading every tick until it
// fires (tick 51), and then it reads no more. Without Rereads the guard
// never sees more than 0.2.
TEST(IfRule, AOneShotReadingUnderAPendingGuardStaysLiveUntilTheGuardFires) {
  for (const bool rereads : {true, false}) {
    SCOPED_TRACE(rereads);
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Cmd(b, C::Sensor, 1, "b", {}, "b=sensor(battery)");
    uint32_t body = a.If(b, 2, a.Compare("b", OpCode::Gt, 5));
    a.AddTo(body, "x", 1);
    a.End(body);
    a.WaitT(b, 1);
    a.End(b);
    Harness h(a.Finish());
    FakeSpec spec;
    spec.report_after = 1;
    spec.value = 0;
    spec.slope = 0.1;
    spec.rereads = rereads;
    h.script.by_text["b=sensor(battery)"] = spec;
    EXPECT_TRUE(h.Run(1000));
    if (rereads) {
      EXPECT_EQ(h.TickOf(EventKind::GuardFired), 51u);
      EXPECT_EQ(h.Value("x"), 1);
      EXPECT_NEAR(h.Value("b"), 5.1, 1e-9) << "no reading after the guard fired";
    } else {
      EXPECT_EQ(h.TickOf(EventKind::GuardFired), UINT64_MAX);
      EXPECT_EQ(h.Count(EventKind::GuardDropped), 1);
      EXPECT_NEAR(h.Value("b"), 0.2, 1e-9);
    }
    // One start, one end: the reads again are no commands of the task.
    EXPECT_EQ(h.Count(EventKind::CommandStarted), 1);
    EXPECT_EQ(h.Count(EventKind::CommandEnded), 1);
  }
}

TEST(IfRule, UnfiredGuardAloneEndsTheTaskAndIsReported) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  uint32_t body = a.If(b, 1, a.VarTrue("never"));
  a.End(body);
  a.Cmd(b, C::Goahead, 3, "", {Asm::Num(0, 1)}, "goahead(1)");
  a.End(b);
  Harness h(a.Finish());
  EXPECT_TRUE(h.Run(1000));
  EXPECT_EQ(h.vm->TickCount(), 11u);
  EXPECT_EQ(h.Count(EventKind::GuardDropped), 1);
}

TEST(IfRule, UnfiredGuardWaitsWhileATimerRuns) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  uint32_t body = a.If(b, 1, a.VarTrue("never"));
  a.End(body);
  a.WaitT(b, 1);
  a.End(b);
  Harness h(a.Finish());
  EXPECT_TRUE(h.Run(1000));
  EXPECT_EQ(h.vm->TickCount(), 101u);
}

TEST(IfRule, GuardThatAnotherBlockMakesTrueLaterInTheTickStillFires) {
  Asm a;
  uint32_t b1 = a.TopBlock(1);
  uint32_t body = a.If(b1, 1, a.Compare("x", OpCode::Eq, 1));
  a.Assign(body, "fired", 1);
  a.End(body);
  a.End(b1);
  uint32_t b2 = a.TopBlock(4);
  a.Assign(b2, "x", 1);
  a.End(b2);
  Harness h(a.Finish());
  EXPECT_TRUE(h.Run(100));
  EXPECT_EQ(h.Value("fired"), 1);
  EXPECT_EQ(h.Count(EventKind::GuardDropped), 0);
}

TEST(WhileRule, LoopsUntilFalseThenSetsItsVariable) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Assign(b, "cnt", 0);
  uint32_t body = a.While(b, 2, a.Compare("cnt", OpCode::Lt, 3), "w");
  a.AddTo(body, "cnt", 1);
  a.End(body);
  a.End(b);
  Harness h(a.Finish());
  h.Run(1);
  EXPECT_EQ(h.Value("cnt"), 3);  // a body that completes within a tick iterates again
  EXPECT_TRUE(h.Var("w").Status());
  EXPECT_EQ(h.Var("w").Ok(), Outcome::Done);
}

TEST(WhileRule, DoesNotStopTheEnclosingCursor) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  uint32_t body = a.While(b, 1, a.Compare("cnt", OpCode::Lt, 2));
  a.WaitT(body, 1);
  a.AddTo(body, "cnt", 1);
  a.End(body);
  a.Assign(b, "y", 1);
  a.End(b);
  Harness h(a.Finish());
  h.Run(1);
  EXPECT_EQ(h.Value("y"), 1);
  EXPECT_EQ(h.Value("cnt"), 0);
  EXPECT_TRUE(h.Run());
  EXPECT_EQ(h.Value("cnt"), 2);
}

TEST(WhileRule, LoopYieldsAtTheInstructionBudget) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  uint32_t body = a.While(b, 1, a.Compare("cnt", OpCode::Lt, 1000));
  a.AddTo(body, "cnt", 1);
  a.End(body);
  a.End(b);
  VmConfig cfg;
  cfg.instructions_per_tick = 100;
  Harness h(a.Finish(), cfg);
  h.Run(1);
  EXPECT_GT(h.Value("cnt"), 0);
  EXPECT_LT(h.Value("cnt"), 1000);
  EXPECT_TRUE(h.Run());
  EXPECT_EQ(h.Value("cnt"), 1000);
  EXPECT_GT(h.vm->TickCount(), 10u);
}

TEST(ConditionRule, EqualityOfTwoPosesUsesTheTolerance) {
  for (double dx : {0.3, 0.8}) {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Cmd(b, C::Sensor, 1, "door", {}, "door=sensor(scanner,door)");
    a.Cmd(b, C::Sensor, 2, "mydoor", {}, "mydoor=sensor(scanner,mydoor)");
    a.WaitV(b, "door");
    a.WaitV(b, "mydoor");
    uint32_t body = a.If(b, 3, [&](Asm& s, uint32_t blk) {
      s.Op(blk, OpCode::EqVar, {s.Var("door"), s.Var("mydoor")});
    });
    a.Assign(body, "same", 1);
    a.End(body);
    a.End(b);
    Harness h(a.Finish());
    FakeSpec d1 = SensorAt(3);
    d1.pose = {1, 1, 0};
    d1.has_pose = true;
    FakeSpec d2 = d1;
    d2.value = 5;
    d2.pose.x += dx;
    h.script.by_text["door=sensor(scanner,door)"] = d1;
    h.script.by_text["mydoor=sensor(scanner,mydoor)"] = d2;
    h.Run(100);
    EXPECT_EQ(h.Value("same"), dx < 0.5 ? 1 : 0) << "dx " << dx;
  }
}

// Two doors compare by their places (the openings' centres), not by their
// poses half a robot length through: the same door seen from its two sides
// (Figure 20's MyDoor from the lab, Door from the corridor) has poses 1.2 m
// apart on MoRo and is equal; two doors side by side with poses within the
// tolerance are not.
TEST(ConditionRule, EqualityOfTwoDoorsComparesTheirOpenings) {
  struct Case {
    double pose_dx, place_dx;
    bool same;
  };
  for (const Case c : {Case{1.2, 0.1, true}, Case{0.3, 1.0, false}}) {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Cmd(b, C::Sensor, 1, "door", {}, "door=sensor(scanner,door)");
    a.Cmd(b, C::Sensor, 2, "mydoor", {}, "mydoor=sensor(scanner,mydoor)");
    a.WaitV(b, "door");
    a.WaitV(b, "mydoor");
    uint32_t body = a.If(b, 3, [&](Asm& s, uint32_t blk) {
      s.Op(blk, OpCode::EqVar, {s.Var("door"), s.Var("mydoor")});
    });
    a.Assign(body, "same", 1);
    a.End(body);
    a.End(b);
    Harness h(a.Finish());
    FakeSpec d1 = SensorAt(3);
    d1.pose = {0.6, 0, 0};
    d1.has_pose = true;
    d1.place = {0, 0, 0};
    d1.has_place = true;
    FakeSpec d2 = d1;
    d2.pose = {0.6 - c.pose_dx, 0, 3.14159};
    d2.place.x += c.place_dx;
    h.script.by_text["door=sensor(scanner,door)"] = d1;
    h.script.by_text["mydoor=sensor(scanner,mydoor)"] = d2;
    h.Run(100);
    EXPECT_EQ(h.Value("same"), c.same ? 1 : 0)
        << "poses " << c.pose_dx << " apart, places " << c.place_dx;
  }
}

// ---- Variables -----------------------------------------------------------------

TEST(VariablesRule, BindingResetsOnStartAndStatusIsOneHoweverItEnds) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Assign(b, "ok1", 5);
  a.Cmd(b, C::Actuator, 2, "ok1", {}, "ok1=actuator(a)");
  a.Cmd(b, C::Actuator, 3, "bad", {}, "bad=actuator(b)");
  a.End(b);
  Harness h(a.Finish());
  FakeSpec slow;
  slow.ticks = 3;
  FakeSpec fail = slow;
  fail.fail = true;
  h.script.by_text["ok1=actuator(a)"] = slow;
  h.script.by_text["bad=actuator(b)"] = fail;
  h.Run(1);
  EXPECT_FALSE(h.Var("ok1").Status());
  EXPECT_EQ(h.Value("ok1"), 0);  // reset when the command started
  h.Run();
  EXPECT_TRUE(h.Var("ok1").Status());
  EXPECT_EQ(h.Var("ok1").Ok(), Outcome::Done);
  EXPECT_TRUE(h.Var("bad").Status());
  EXPECT_EQ(h.Var("bad").Ok(), Outcome::Failed);
}

TEST(VariablesRule, WaitOnABrokenCommandDoesNotHang) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::FollowWall, 1, "f", {}, "f=followwall(middle)");
  a.WaitV(b, "f");
  a.Assign(b, "after", 1);
  a.End(b);
  uint32_t b2 = a.TopBlock(5);
  a.WaitT(b2, 0.1);
  a.BreakName(b2, "followwall");
  a.End(b2);
  Harness h(a.Finish());
  h.script.by_text["f=followwall(middle)"] = Metres(100);
  EXPECT_TRUE(h.Run(1000));
  EXPECT_EQ(h.Value("after"), 1);
  EXPECT_EQ(h.Var("f").Ok(), Outcome::Broken);
}

TEST(VariablesRule, MovementWritesTravelledDistanceWhileItRuns) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::FollowWall, 1, "dist", {}, "dist=followwall(left)");
  uint32_t body = a.If(b, 2, a.Compare("dist", OpCode::Gt, 0.5));
  a.BreakName(body, "followwall");
  a.End(body);
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["dist=followwall(left)"] = Metres(100);
  EXPECT_TRUE(h.Run(1000));
  // dist passes 0.5 m after six ticks of 0.1 m (from tick 2): tick 7.
  EXPECT_EQ(h.TickOf(EventKind::GuardFired), 7u);
  EXPECT_EQ(h.Var("dist").Ok(), Outcome::Broken);
}

TEST(VariablesRule, ClearResetsAllFields) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Assign(b, "v", 4);
  a.Op(b, OpCode::Clear, {a.Var("v")});
  a.End(b);
  Harness h(a.Finish());
  h.Run();
  EXPECT_EQ(h.Value("v"), 0);
  EXPECT_FALSE(h.Var("v").Status());
}

// ---- Stopping things ------------------------------------------------------------

TEST(BreakRule, BreakAloneEndsEveryCommandAndBlock) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Goahead, 1, "g", {}, "g=goahead(10)");
  a.Cmd(b, C::Sensor, 2, "s", {}, "s=sensor(scanner)");
  a.WaitT(b, 0.05);
  a.Op(b, OpCode::Break);
  a.Assign(b, "never", 1);
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["g=goahead(10)"] = Metres(10);
  EXPECT_TRUE(h.Run(1000));
  EXPECT_EQ(h.vm->TickCount(), 6u);
  EXPECT_TRUE(h.Logged("6 halt g=goahead(10)"));
  EXPECT_TRUE(h.Logged("6 halt s=sensor(scanner)"));
  EXPECT_EQ(h.Var("g").Ok(), Outcome::Broken);
  EXPECT_EQ(h.Value("never"), 0);
}

TEST(BreakRule, BreakByCommandNameEndsOnlyThoseCommands) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::FollowWall, 1, "f", {}, "f=followwall(middle)");
  a.Cmd(b, C::Sensor, 2, "s", {}, "s=sensor(scanner)");
  a.WaitT(b, 0.05);
  a.BreakName(b, "followwall");
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["f=followwall(middle)"] = Metres(100);
  h.script.by_text["s=sensor(scanner)"] = SensorAt(20);
  h.Run();
  EXPECT_EQ(h.Var("f").Ok(), Outcome::Broken);
  EXPECT_EQ(h.Var("s").Ok(), Outcome::Done);
  EXPECT_EQ(h.TickOf(EventKind::CommandEnded, "followwall"), 6u);
}

TEST(BreakRule, BreakByBoundVariable) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Sensor, 1, "d", {}, "d=sensor(scanner,door)");
  a.Cmd(b, C::Sensor, 2, "e", {}, "e=sensor(scanner,door)");
  a.WaitT(b, 0.05);
  a.BreakName(b, "d");
  a.End(b);
  Harness h(a.Finish());
  h.script.by_name["sensor"] = SensorAt(20);
  h.Run();
  EXPECT_EQ(h.Var("d").Ok(), Outcome::Broken);
  EXPECT_EQ(h.Var("e").Ok(), Outcome::Done);
}

TEST(BreakRule, BreakBySourceTextWhenNoNameMatches) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Turn, 1, "", {}, "turn(d=90,c=1)");
  a.Cmd(b, C::Sensor, 2, "", {}, "sensor(scanner)");
  a.WaitT(b, 0.05);
  a.BreakName(b, "turn(d=");
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["turn(d=90,c=1)"] = Metres(100);
  h.script.by_text["sensor(scanner)"] = SensorAt(20);
  h.Run();
  EXPECT_TRUE(h.Logged("6 halt turn(d=90,c=1)"));
  EXPECT_FALSE(h.Logged("6 halt sensor(scanner)"));
}

TEST(BreakRule, BreakWhileEndsTheWhileAndAllInside) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  uint32_t body = a.While(b, 1, a.Compare("n", OpCode::Lt, 100), "w");
  a.Cmd(body, C::Sensor, 2, "", {}, "sensor(scanner)");
  uint32_t inner = a.If(body, 3, a.Compare("n", OpCode::Ge, 0));
  a.WaitT(inner, 0.05);
  a.BreakName(inner, "while");
  a.Assign(inner, "never", 1);
  a.End(inner);
  a.End(body);
  a.Assign(b, "after", 1);
  a.End(b);
  Harness h(a.Finish());
  h.script.by_text["sensor(scanner)"] = SensorAt(1000);
  EXPECT_TRUE(h.Run(2000));
  EXPECT_EQ(h.vm->TickCount(), 6u);
  EXPECT_TRUE(h.Logged("6 halt sensor(scanner)"));
  EXPECT_TRUE(h.Var("w").Status());
  EXPECT_EQ(h.Var("w").Ok(), Outcome::Broken);
  EXPECT_EQ(h.Value("never"), 0);
  EXPECT_EQ(h.Value("after"), 1);
}

// stop / cont: tests/vm/semantics_test.cpp (StopRule).

TEST(PriorityRule, EndsEveryOtherBlockAndRefusesInputUntilDone) {
  Asm a;
  uint32_t b1 = a.TopBlock(1);
  a.Cmd(b1, C::FollowWall, 1, "f", {}, "f=followwall(middle)");
  a.Cmd(b1, C::Sensor, 2, "s", {}, "s=sensor(scanner)");
  a.WaitT(b1, 5);
  a.Assign(b1, "never", 1);
  a.End(b1);
  uint32_t b2 = a.TopBlock(5);
  a.Cmd(b2, C::Sensor, 5, "battery", {}, "battery=sensor(battery)");
  uint32_t body = a.If(b2, 6, a.Compare("battery", OpCode::Lt, 24));
  a.Op(body, OpCode::Priority);
  a.Cmd(body, C::Goahead, 8, "home", {Asm::Num(0, 1)}, "home=goahead(1)");
  a.End(body);
  a.End(b2);
  Harness h(a.Finish());
  h.script.by_text["f=followwall(middle)"] = Metres(100);
  FakeSpec battery = SensorAt(10, 20);
  battery.start_value = 30;  // a first reading at start, as a real sensor gives
  h.script.by_text["battery=sensor(battery)"] = battery;
  h.Run(9);
  EXPECT_TRUE(h.vm->AcceptsInput());
  h.Run(1);
  EXPECT_EQ(h.TickOf(EventKind::Priority), 10u);
  EXPECT_FALSE(h.vm->AcceptsInput());
  EXPECT_EQ(h.Var("f").Ok(), Outcome::Broken);
  EXPECT_EQ(h.Var("s").Ok(), Outcome::Broken);
  EXPECT_TRUE(h.Run());
  EXPECT_EQ(h.Var("home").Ok(), Outcome::Done);
  EXPECT_EQ(h.Value("never"), 0);
  EXPECT_EQ(h.vm->TickCount(), 20u);  // home got the freed lock at tick 10
}

// ---- Skills --------------------------------------------------------------------

TEST(SkillRule, SkillWithParametersRunsAsAChildAndSetsItsBinding) {
  Asm a;
  uint32_t sk = a.Skill("twice", 1, 20);
  a.Op(sk, OpCode::LoadL, {0});
  a.Op(sk, OpCode::PushK, {a.K(2)});
  a.Op(sk, OpCode::Mul);
  a.Op(sk, OpCode::StoreV, {a.Var("x")});
  a.WaitT(sk, 0.1);
  a.End(sk);
  uint32_t b = a.TopBlock(1);
  a.CallSkill(b, 0, {3}, "over");
  a.Assign(b, "during", 1);
  a.WaitV(b, "over");
  a.Assign(b, "after", 1);
  a.End(b);
  Harness h(a.Finish());
  h.Run(1);
  EXPECT_EQ(h.Value("x"), 6);
  EXPECT_EQ(h.Value("during"), 1);  // the call did not stop the cursor
  EXPECT_FALSE(h.Var("over").Status());
  EXPECT_TRUE(h.Run());
  // The skill ends at tick 11 after the caller's cursor was visited in that
  // tick's pass (fibers run in creation order): the wait ends at tick 12.
  EXPECT_EQ(h.TickOf(EventKind::VariableWritten, "after"), 12u);
  EXPECT_EQ(h.Var("over").Ok(), Outcome::Done);
}

// ---- runtime errors, determinism, the trace -------------------------------------

TEST(RuntimeErrors, DivisionByZeroEndsTheFiberWithFailed) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Op(b, OpCode::PushK, {a.K(1)});
  a.Op(b, OpCode::PushK, {a.K(0)});
  a.Op(b, OpCode::Div);
  a.Op(b, OpCode::StoreV, {a.Var("x")});
  a.End(b);
  uint32_t b2 = a.TopBlock(3);
  a.Assign(b2, "y", 1);
  a.End(b2);
  Harness h(a.Finish());
  EXPECT_TRUE(h.Run(10));
  EXPECT_EQ(h.Count(EventKind::RuntimeError), 1);
  EXPECT_EQ(h.Value("y"), 1);
  EXPECT_EQ(h.Value("x"), 0);
}

TEST(RuntimeErrors, ArgumentExpressionErrorFailsOnlyThatCommand) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  SiteArg bad = a.ExprArg(0, [](Asm& s, uint32_t blk) {
    s.Op(blk, OpCode::PushK, {s.K(1)});
    s.Op(blk, OpCode::LoadV, {s.Var("zero"), static_cast<uint32_t>(Field::Value)});
    s.Op(blk, OpCode::Div);
  });
  a.Cmd(b, C::Goahead, 1, "g", {bad}, "g=goahead(1/zero)");
  a.Assign(b, "y", 1);
  a.End(b);
  Harness h(a.Finish());
  EXPECT_TRUE(h.Run(10));
  EXPECT_EQ(h.Var("g").Ok(), Outcome::Failed);
  EXPECT_TRUE(h.Var("g").Status());
  EXPECT_EQ(h.Value("y"), 1);
}

TEST(RuntimeErrors, CommandWithoutAnImplementationFails) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Manipulate, 1, "m", {}, "m=manipulate(take)");
  a.End(b);
  Program p = a.Finish();
  CommandRegistry empty;
  Vm vm(empty);
  TraceRecorder rec;
  vm.SetTrace(&rec);
  vm.Load(p);
  EXPECT_TRUE(vm.Run(5));
  EXPECT_EQ(vm.Variable(0).Ok(), Outcome::Failed);
  bool noted = false;
  for (const Event& e : rec.Events()) {
    if (e.kind != EventKind::CommandNote) continue;
    noted = true;
    EXPECT_EQ(e.id, DiagId::RunNoImplementation) << e.detail;
  }
  EXPECT_TRUE(noted);
}

TEST(RuntimeErrors, MalformedCodeEndsTheFiberInsteadOfCrashing) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Op(b, OpCode::Add);  // stack underflow
  a.End(b);
  uint32_t b2 = a.TopBlock(2);
  a.Op(b2, OpCode::LoadV, {999, 0});  // variable out of range
  a.End(b2);
  uint32_t b3 = a.TopBlock(3);
  a.Op(b3, OpCode::Jmp, {1u << 30});  // jump off the code
  Harness h(a.Finish());
  EXPECT_TRUE(h.Run(10));
  EXPECT_EQ(h.Count(EventKind::RuntimeError), 3);
}

Program Mixed() {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Cmd(b, C::Goahead, 1, "g", {Asm::Num(0, 1)}, "g=goahead(1)");
  a.Cmd(b, C::Sensor, 2, "d", {}, "d=sensor(scanner,door)");
  uint32_t body = a.If(b, 3, a.VarTrue("d"));
  a.Cmd(body, C::GotoXY, 4, "", {a.VarArg(0, "d")}, "gotoxy(d)");
  a.End(body);
  a.End(b);
  return a.Finish();
}

TEST(Determinism, SameProgramSameTraceBitForBit) {
  std::string first;
  for (int i = 0; i < 2; ++i) {
    Harness h(Mixed());
    FakeSpec d = SensorAt(4);
    d.pose = {3, 0.1, 0.2};
    d.has_pose = true;
    h.script.by_text["d=sensor(scanner,door)"] = d;
    h.Run();
    if (i == 0)
      first = h.Text();
    else
      EXPECT_EQ(first, h.Text());
  }
  EXPECT_FALSE(first.empty());
}

TEST(Trace, JsonHasNoInfinity) {
  Event e;
  e.kind = EventKind::VariableWritten;
  e.has_value = true;
  e.value = std::numeric_limits<double>::infinity();
  EXPECT_NE(FormatEventJson(e, {}).find("\"value\":null"), std::string::npos);
}

TEST(Trace, JsonLinesFormHasTheFields) {
  Event e;
  e.tick = 7;
  e.kind = EventKind::CommandEnded;
  e.pos = {0, 3, 5};
  e.subject = "goahead";
  e.var = "g";
  e.outcome = Outcome::Broken;
  e.detail = "a \"quoted\" word";
  EXPECT_EQ(FormatEventJson(e, {"task.ilmr"}),
            "{\"tick\":7,\"event\":\"command_ended\",\"file\":\"task.ilmr\",\"line\":3,\"col\":5,"
            "\"fiber\":0,"
            "\"subject\":\"goahead\",\"var\":\"g\",\"outcome\":\"broken\",\"detail\":\"a "
            "\\\"quoted\\\" word\"}");
  EXPECT_EQ(FormatEventText(e),
            "     7   3:5   command_ended goahead var=g outcome=broken  a \"quoted\" word");
}

}  // namespace
}  // namespace ilmr::test

namespace ilmr::test {
namespace {

// The value stack starts small and grows to limits::kMaxStackDepth, the
// verifier's limit too: what the verifier accepts runs; one push past it is
// refused by the verifier and, run unverified, a runtime error, not a crash.
TEST(Limits, ValueStackGrowsToItsLimitAndNoFurther) {
  for (size_t depth : {size_t{limits::kMaxStackDepth}, size_t{limits::kMaxStackDepth} + 1}) {
    Asm a;
    uint32_t b = a.TopBlock(1);
    uint32_t one = a.K(1);
    for (size_t i = 0; i < depth; ++i) a.Op(b, OpCode::PushK, {one});
    for (size_t i = 1; i < depth; ++i) a.Op(b, OpCode::Add);
    a.Op(b, OpCode::StoreV, {a.Var("sum")});
    a.End(b);
    Harness h(a.Finish());
    EXPECT_EQ(Verify(h.program).ok(), depth == limits::kMaxStackDepth) << depth;
    EXPECT_TRUE(h.Run(5));
    if (depth == limits::kMaxStackDepth) {
      EXPECT_EQ(h.Value("sum"), static_cast<double>(depth));
      EXPECT_EQ(h.Count(EventKind::RuntimeError), 0);
    } else {
      EXPECT_EQ(h.Count(EventKind::RuntimeError), 1);
    }
  }
}

// Skill calls nest up to limits::kMaxSkillDepth at run time.
TEST(Limits, SkillDepthIsBounded) {
  Asm a;
  uint32_t sk = a.Skill("deep", 0, 10);
  a.CallSkill(sk, 0, {});
  a.End(sk);
  uint32_t b = a.TopBlock(1);
  a.CallSkill(b, 0, {});
  a.End(b);
  Harness h(a.Finish());
  EXPECT_TRUE(h.Run(10));
  EXPECT_EQ(h.Count(EventKind::BlockStarted, "deep"), limits::kMaxSkillDepth);
  EXPECT_EQ(h.Count(EventKind::RuntimeError), 1);
}

}  // namespace
}  // namespace ilmr::test
