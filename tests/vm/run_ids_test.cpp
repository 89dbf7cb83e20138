// Run-time failures carry a registry id (issue 7, item 9): every
// runtime_error event and every command note ends with ` [RunX]`, an id of
// grammar/diagnostics.def, which the JSON forms give as "id". One case per
// failure of the dispatch loop and the scheduler (vm/dispatch.cpp, vm.cpp);
// the runtime commands' notes are tests/commands/run_ids_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "grammar/diagnostics.h"
#include "tests/vm/asm_helper.h"
#include "tests/vm/harness.h"

namespace ilmr::test {
namespace {

using C = CommandId;

// Every runtime_error and command_note of the trace names an id; returns
// the ids in order.
std::vector<std::string> Ids(const std::vector<Event>& events) {
  std::vector<std::string> ids;
  for (const Event& e : events) {
    if (e.kind != EventKind::RuntimeError && e.kind != EventKind::CommandNote) continue;
    const auto id = e.id;
    EXPECT_TRUE(id.has_value()) << "emitted without an id: " << FormatEventText(e);
    if (!id) continue;
    EXPECT_EQ(Info(*id).name.substr(0, 3), "Run") << e.detail;
    // The text shows it at the end.
    EXPECT_TRUE(e.detail.ends_with(" [" + std::string(Info(*id).name) + "]")) << e.detail;
    // The JSON form gives it as a field.
    EXPECT_NE(FormatEventJson(e, {}).find("\"id\":\"" + std::string(Info(*id).name) + "\""),
              std::string::npos);
    ids.emplace_back(Info(*id).name);
  }
  return ids;
}

std::vector<std::string> RunIds(Program p, uint64_t ticks = 10) {
  Harness h(std::move(p));
  h.Run(ticks);
  return Ids(h.trace.Events());
}

using Ids_ = std::vector<std::string>;

TEST(RunIds, AnErrorCarriesItsIdAndShowsItAtTheEnd) {
  const Error e = RunError(DiagId::RunTooManyBlocks, 7);
  EXPECT_EQ(e.id, DiagId::RunTooManyBlocks);
  EXPECT_EQ(e.message, "more than 7 blocks running at once (limits::kMaxFibers)");
  EXPECT_EQ(ErrorText(e),
            "more than 7 blocks running at once (limits::kMaxFibers) [RunTooManyBlocks]");
  // An error of a library without registry rows shows its message only.
  EXPECT_EQ(ErrorText(Error("free text")), "free text");
  Event ev;
  SetError(ev, e);
  EXPECT_EQ(ev.id, DiagId::RunTooManyBlocks);
  EXPECT_EQ(ev.detail, ErrorText(e));
}

TEST(RunIds, MalformedCode) {
  {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Op(b, OpCode::Add);
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunStackUnderflow"});
  }
  {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Op(b, OpCode::LoadV, {999, 0});
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunIndexOutOfRange"});
  }
  {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Op(b, OpCode::Jmp, {1u << 30});
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunCodeOutOfRange"});
  }
  {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Op(b, static_cast<OpCode>(0xFFFF));
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunUnknownOpcode"});
  }
  {
    // The last block of the layout ends inside an instruction.
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Op(b, OpCode::PushK);
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunTruncatedInstruction"});
  }
  {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Op(b, OpCode::PushK, {a.K(1)});
    a.Op(b, OpCode::Ret);
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunRetOutsideExpression"});
  }
  {
    // A statement-level instruction inside an argument expression: the
    // expression's error is the command's note, then the command fails.
    Asm a;
    uint32_t b = a.TopBlock(1);
    SiteArg bad = a.ExprArg(0, [](Asm& s, uint32_t blk) { s.Op(blk, OpCode::Join); });
    a.Cmd(b, C::Goahead, 1, "g", {bad}, "g=goahead(x)");
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), (Ids_{"RunOpcodeInExpression", "RunArgumentsFailed"}));
  }
  {
    Asm a;
    uint32_t b = a.TopBlock(1);
    for (size_t i = 0; i <= limits::kMaxStackDepth; ++i) a.Op(b, OpCode::PushK, {a.K(1)});
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunStackOverflow"});
  }
}

TEST(RunIds, ArithmeticAndWaits) {
  {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.Op(b, OpCode::PushK, {a.K(1)});
    a.Op(b, OpCode::PushK, {a.K(0)});
    a.Op(b, OpCode::Div);
    a.Op(b, OpCode::StoreV, {a.Var("x")});
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunDivisionByZero"});
  }
  {
    // In an argument: the note keeps the inner id, the error is the command's.
    Asm a;
    uint32_t b = a.TopBlock(1);
    SiteArg bad = a.ExprArg(0, [](Asm& s, uint32_t blk) {
      s.Op(blk, OpCode::PushK, {s.K(1)});
      s.Op(blk, OpCode::LoadV, {s.Var("zero"), static_cast<uint32_t>(Field::Value)});
      s.Op(blk, OpCode::Div);
    });
    a.Cmd(b, C::Goahead, 1, "g", {bad}, "g=goahead(1/zero)");
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), (Ids_{"RunDivisionByZero", "RunArgumentsFailed"}));
  }
  {
    // An expression that loops: its budget ends it.
    Asm a;
    uint32_t b = a.TopBlock(1);
    SiteArg loop = a.ExprArg(0, [](Asm& s, uint32_t blk) {
      s.Op(blk, OpCode::PushK, {s.K(1)});
      s.Op(blk, OpCode::Pop);
      s.Jump(blk, OpCode::Jmp, 0);
    });
    a.Cmd(b, C::Goahead, 1, "g", {loop}, "g=goahead(x)");
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), (Ids_{"RunExpressionBudget", "RunArgumentsFailed"}));
  }
  {
    Asm a;
    uint32_t b = a.TopBlock(1);
    a.WaitT(b, std::numeric_limits<double>::infinity());
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunWaitNonFinite"});
  }
}

// A negative time computed at run time (a literal one is CheckNegativeWait
// before the run): a note with its id, no wait, and the task goes on.
TEST(RunIds, ANegativeWaitIsANoteAndDoesNotWait) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.WaitT(b, -2.5);
  a.End(b);
  Harness h(a.Finish());
  h.Run(3);
  EXPECT_EQ(Ids(h.trace.Events()), Ids_{"RunWaitNegative"});
  EXPECT_TRUE(h.vm->Finished());
  for (const Event& e : h.trace.Events()) {
    if (e.kind != EventKind::CommandNote) continue;
    EXPECT_EQ(e.subject, "wait");
    EXPECT_EQ(e.detail,
              "`wait(-2.5)` with a negative time from the task's values; it does not wait (as "
              "`wait(0)`) [RunWaitNegative]");
  }
}

TEST(RunIds, LimitsAndTheScheduler) {
  {
    Asm a;
    uint32_t sk = a.Skill("deep", 0, 10);
    a.CallSkill(sk, 0, {});
    a.End(sk);
    uint32_t b = a.TopBlock(1);
    a.CallSkill(b, 0, {});
    a.End(b);
    EXPECT_EQ(RunIds(a.Finish()), Ids_{"RunSkillTooDeep"});
  }
  {
    // A loop forking blocks that never end, until the fiber limit.
    Asm a;
    uint32_t b = a.TopBlock(1);
    uint32_t child = a.NewBlock(BlockKind::Plain, "forever", 2);
    a.WaitV(child, "never");
    a.End(child);
    a.Fork(b, child);
    a.Jump(b, OpCode::Jmp, 0);
    VmConfig cfg;
    Harness h(a.Finish(), cfg);
    h.Run(limits::kMaxFibers / 1000 + 50);
    EXPECT_EQ(Ids(h.trace.Events()), Ids_{"RunTooManyBlocks"});
  }
  {
    Program p = Asm().Finish();
    p.main_block = 99;
    EXPECT_EQ(RunIds(std::move(p)), Ids_{"RunNoMainBlock"});
  }
  // RunNoImplementation: RuntimeErrors.CommandWithoutAnImplementationFails
  // (rules_test.cpp).
}

}  // namespace
}  // namespace ilmr::test
