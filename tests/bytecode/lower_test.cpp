// Lowering shapes: what each construct becomes (the golden files show whole
// programs; these pin the rules one by one), and incremental lowering.
#include "bytecode/lower.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "bytecode/image.h"
#include "bytecode/verify.h"
#include "compile_helpers.h"
#include "frontend/parser.h"

namespace ilmr {
namespace {

using testing::CompileText;

// The opcodes of block b, in order.
std::vector<OpCode> Ops(const Program& p, uint32_t b) {
  std::vector<OpCode> out;
  for (uint32_t pc = p.blocks[b].entry;;) {
    OpCode op = *DecodeOp(p.code[pc]);
    out.push_back(op);
    if (op == OpCode::End) return out;
    pc += InstrWords(op);
  }
}

using O = OpCode;

TEST(Lower, MainForksOnePlainBlockPerTopLevelBlock) {
  Program p = CompileText("goahead(1)\n\nturn(left)\n\nspeed(0.3)\n");
  ASSERT_EQ(p.blocks[p.main_block].kind, BlockKind::Main);
  EXPECT_EQ(Ops(p, p.main_block), (std::vector<O>{O::Fork, O::Fork, O::Fork, O::End}));
  EXPECT_EQ(p.blocks.size(), 4u);
  for (uint32_t b = 1; b < 4; ++b) EXPECT_EQ(Ops(p, b), (std::vector<O>{O::Start, O::End}));
}

TEST(Lower, OnlyInitHoldsTheCursorAmongCommands) {
  Program p = CompileText("init()\ngoahead(1)\nw = goahead(1)\nwait(w)\nwait(2)\n");
  EXPECT_EQ(Ops(p, 1), (std::vector<O>{O::StartWait, O::Start, O::Start, O::WaitVar, O::PushK,
                                       O::WaitTime, O::End}));
}

TEST(Lower, CallSitesCarryTextPositionBindingAndArguments) {
  Program p = CompileText("// c\nG = Goahead(3)\nwait(G)\n");
  ASSERT_EQ(p.sites.size(), 1u);
  const CallSite& s = p.sites[0];
  EXPECT_EQ(s.command, CommandId::Goahead);
  EXPECT_EQ(p.strings[s.text], "g = goahead(3)");
  EXPECT_EQ(s.pos.line, 2u);
  EXPECT_EQ(s.pos.col, 1u);
  ASSERT_GE(s.binding, 0);
  EXPECT_EQ(p.variables[s.binding], "g");
  ASSERT_EQ(s.args.size(), 1u);
  EXPECT_EQ(s.args[0].kind, SiteArg::Kind::Const);
  EXPECT_EQ(s.args[0].number, 3);
}

TEST(Lower, ArgumentKindsFollowTheChecker) {
  Program p = CompileText("d = sensor(scanner, door)\nwait(d)\ngotoxy(d)\ngotoxy(d.x + 1, 2)\n");
  ASSERT_EQ(p.sites.size(), 3u);
  EXPECT_EQ(p.sites[0].args[0].kind, SiteArg::Kind::Device);
  EXPECT_EQ(p.strings[p.sites[0].args[0].word], "scanner");
  EXPECT_EQ(p.sites[0].args[1].kind, SiteArg::Kind::Word);
  EXPECT_EQ(p.sites[1].args[0].kind, SiteArg::Kind::Variable);
  EXPECT_EQ(p.sites[2].args[0].kind, SiteArg::Kind::Expr);
  EXPECT_EQ(p.sites[2].args[1].kind, SiteArg::Kind::Const);
  // The expression range comes after every block and ends with Ret.
  const uint32_t at = p.sites[2].args[0].index;
  for (const BlockInfo& b : p.blocks) EXPECT_LT(b.entry, at);
  EXPECT_EQ(p.code.back(), uint32_t(O::Ret));
}

TEST(Lower, IfIsAGuardLoopThenItsBody) {
  Program p = CompileText("d = goahead(5)\nif(d > 1)\nturn(left)\nendif\n");
  ASSERT_EQ(p.blocks[2].kind, BlockKind::If);
  EXPECT_EQ(Ops(p, 2), (std::vector<O>{O::LoadV, O::PushK, O::Gt, O::PollF, O::Fork, O::End}));
  // PollF jumps back to the guard's first instruction.
  const uint32_t pollf = p.blocks[2].entry + 3 + 2 + 1;
  EXPECT_EQ(p.code[pollf + 1], p.blocks[2].entry);
}

TEST(Lower, BoundWhileResetsLoopsJoinsAndSetsDone) {
  Program p =
      CompileText("n = 0\nv = while(n < 2)\ng = goahead(1)\nn = n + 1\nendwhile\nwait(v)\n");
  ASSERT_EQ(p.blocks[2].kind, BlockKind::While);
  EXPECT_EQ(p.variables[p.blocks[2].binding], "v");
  EXPECT_EQ(Ops(p, 2), (std::vector<O>{O::Reset, O::LoadV, O::PushK, O::Lt, O::JmpF, O::Fork,
                                       O::Join, O::Jmp, O::SetDone, O::End}));
}

// A body that only computes runs in the while's own fiber: cond; JmpF; body;
// Jmp (no Fork, no Join, no block for the body).
TEST(Lower, WhileBodyOfAssignmentsIsInline) {
  Program p = CompileText("i = 0\nv = while(i < 1000000)\ni = i + 1\nj = i * 2\nendwhile\n");
  ASSERT_EQ(p.blocks.size(), 3u);  // main, the top-level block, the while
  ASSERT_EQ(p.blocks[2].kind, BlockKind::While);
  EXPECT_EQ(Ops(p, 2), (std::vector<O>{O::Reset, O::LoadV, O::PushK, O::Lt, O::JmpF, O::LoadV,
                                       O::PushK, O::Add, O::StoreV, O::LoadV, O::PushK, O::Mul,
                                       O::StoreV, O::Jmp, O::SetDone, O::End}));
  // The jump goes back to the condition, the JmpF past the Jmp.
  const uint32_t e = p.blocks[2].entry;
  const uint32_t jmpf = e + 2 + 3 + 2 + 1;
  const uint32_t jmp = jmpf + 2 + 3 + 2 + 1 + 2 + 3 + 2 + 1 + 2;
  EXPECT_EQ(p.code[jmp + 1], e + 2);
  EXPECT_EQ(p.code[jmpf + 1], jmp + 2);
  // The body's statements keep their lines; the jump back is the while's.
  EXPECT_EQ(PosAt(p, jmpf + 2, {}).line, 3u);
  EXPECT_EQ(PosAt(p, jmp, {}).line, 2u);
  auto v = Verify(p);
  EXPECT_TRUE(v.ok()) << v.error();
}

// Concurrent blocks of such a body run in order in the while's fiber too;
// a check region in it emits nothing and keeps it inline.
TEST(Lower, WhileBodyOfComputingBlocksIsInline) {
  Program p = CompileText(
      "i = 0\nwhile(i < 3)\ni = i + 1\n\nk = i\ncheck\ngoahead(1)\ncheckend\nendwhile\n");
  ASSERT_EQ(p.blocks.size(), 3u);
  std::vector<O> ops = Ops(p, 2);
  EXPECT_EQ(std::count(ops.begin(), ops.end(), O::Fork), 0);
  EXPECT_EQ(std::count(ops.begin(), ops.end(), O::StoreV), 2);
}

// Every kind of statement that needs a block of its own keeps the forked
// shape: inlining any of these would change what the loop does (a command
// runs concurrently and is ended by break, a wait or guard holds only its
// block, a nested while and a skill call are scopes, priority acts on its
// block, stop/cont/clear/break are commands).
TEST(Lower, WhileBodyThatNeedsABlockIsForked) {
  const char* bodies[] = {
      "g = goahead(1)\n",
      "wait(1)\n",
      "d = sensor(scanner, door)\nwait(d)\n",
      "if(i > 1)\nk = 1\nendif\n",
      "m = 0\nwhile(m < 1)\nm = m + 1\nendwhile\n",
      "Takebox\n",
      "o = Takebox\n",
      "break\n",
      "break(while)\n",
      "stop\n",
      "cont\n",
      "clear(k)\n",
      "priority = highest\n",
      "speed(0.3)\n",
  };
  for (const char* body : bodies) {
    SCOPED_TRACE(body);
    Program p = CompileText(std::string("i = 0\nk = 0\nwhile(i < 3)\n") + body +
                            "i = i + 1\nendwhile\nwait(k)\n");
    ASSERT_GT(p.blocks.size(), 3u);
    ASSERT_EQ(p.blocks[2].kind, BlockKind::While);
    std::vector<O> ops = Ops(p, 2);
    EXPECT_EQ(std::count(ops.begin(), ops.end(), O::Fork), 1);
    EXPECT_EQ(std::count(ops.begin(), ops.end(), O::Join), 1);
    EXPECT_EQ(std::count(ops.begin(), ops.end(), O::StoreV), 0);
  }
}

TEST(Lower, ConditionsOnVariables) {
  Program p = CompileText(
      "a = sensor(scanner, door)\nb = sensor(scanner, door)\nif(a)\nstop\nendif\nif(a == "
      "b)\ncont\nendif\n");
  EXPECT_EQ(Ops(p, 2)[0], O::LoadV);
  EXPECT_EQ(p.code[p.blocks[2].entry + 2], uint32_t(Field::Status));
  EXPECT_EQ(Ops(p, 3)[0], O::EqVar);
}

TEST(Lower, CheckRegionsEmitNothing) {
  Program with = CompileText("goahead(1)\ncheck\nturn(left)\ncheckend\n");
  EXPECT_EQ(Ops(with, 1), (std::vector<O>{O::Start, O::End}));
  EXPECT_EQ(with.sites.size(), 1u);
}

TEST(Lower, PriorityFlagsItsBlock) {
  Program p = CompileText(
      "goahead(1)\n\nb = sensor(battery)\nif(b < 20)\npriority = highest\nstop\nendif\n");
  int flagged = 0;
  for (const BlockInfo& b : p.blocks) flagged += b.priority;
  EXPECT_EQ(flagged, 1);
  for (uint32_t b = 0; b < p.blocks.size(); ++b) {
    if (p.blocks[b].priority) {
      EXPECT_EQ(Ops(p, b), (std::vector<O>{O::Priority, O::Stop, O::End}));
    }
  }
}

TEST(Lower, EachSkillIsLoweredOnceAndCalleesFollow) {
  Program p = CompileText("Over = Takebox\nwait(Over)\nTakebox\nGo_Charger\n");
  ASSERT_EQ(p.skills.size(), 2u);
  EXPECT_EQ(p.strings[p.skills[0].name], "takebox");
  EXPECT_EQ(p.blocks[p.skills[0].block].kind, BlockKind::Skill);
  EXPECT_EQ(Ops(p, 1),
            (std::vector<O>{O::CallSkill, O::WaitVar, O::CallSkill, O::CallSkill, O::End}));
  // CallSkill P N V: bound to `over`, then unbound.
  EXPECT_EQ(p.variables[p.code[p.blocks[1].entry + 3]], "over");
  EXPECT_EQ(p.code[p.blocks[1].entry + 9], kNone);
}

// ---- incremental lowering ------------------------------------------------------

struct Live {
  SourceManager sm;
  DiagnosticEngine diags;
  SkillTable skills;
  std::optional<RobotModel> model;
  std::vector<std::unique_ptr<Ast>> asts;
  Program program;

  Live() {
    skills.LoadDir(std::string(ILMR_SOURCE_DIR) + "/stdlib_skills", sm, diags);
    model = LoadRobotModel("moro", sm, diags);
  }
  // Parses and checks `text` as a new file; lowers it whole or appends it.
  void Feed(const std::string& text, std::optional<AppendMode> mode, AppendResult* out = nullptr,
            LowerCache* cache = nullptr) {
    FileId f = sm.Add("line" + std::to_string(asts.size()), text);
    asts.push_back(std::make_unique<Ast>(Parse(sm, f, diags)));
    SkillTable table = skills;
    CheckResult check = Check(*asts.back(), table, *model, sm, diags);
    ASSERT_FALSE(diags.HasErrors()) << FormatText(sm, diags.All().front());
    if (!mode) {
      program = Lower(*asts.back(), table, check, *model, sm);
    } else {
      AppendResult r = LowerAppend(program, *asts.back(), table, check, *model, sm, *mode, cache);
      if (out) *out = r;
    }
    auto v = Verify(program);
    ASSERT_TRUE(v.ok()) << v.error();
  }
};

TEST(LowerAppend, JoinCurrentContinuesTheLastTopLevelBlock) {
  Live live;
  live.Feed("g = goahead(1)\nwait(g)\n", std::nullopt);
  const Program before = live.program;
  AppendResult r;
  live.Feed("turn(left)\n", AppendMode::JoinCurrent, &r);
  const Program& p = live.program;
  // Nothing old moved: the old code is a prefix and old entries are unchanged.
  ASSERT_GE(p.code.size(), before.code.size());
  EXPECT_TRUE(std::equal(before.code.begin(), before.code.end(), p.code.begin()));
  EXPECT_EQ(r.first_code, before.code.size());
  EXPECT_EQ(r.first_block, before.blocks.size());
  EXPECT_EQ(r.continued, 1u);
  EXPECT_EQ(p.blocks[1].next, r.first_block);
  EXPECT_EQ(p.blocks[r.first_block].kind, BlockKind::Plain);
  EXPECT_EQ(Ops(p, r.first_block), (std::vector<O>{O::Start, O::End}));
  EXPECT_EQ(p.sites[r.first_site].command, CommandId::Turn);
  EXPECT_EQ(p.blocks[p.main_block].next, kNone);
  // A second joined line extends the chain at its end.
  live.Feed("speed(0.2)\n", AppendMode::JoinCurrent, &r);
  EXPECT_EQ(r.continued, before.blocks.size());
  auto back = ReadImage(WriteImage(live.program));
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(*back, live.program);
}

TEST(LowerAppend, NewBlockIsForkedThroughTheMainChain) {
  Live live;
  live.Feed("goahead(1)\n", std::nullopt);
  AppendResult r;
  live.Feed("d = sensor(scanner, door)\nwait(d)\n", AppendMode::NewBlock, &r);
  const Program& p = live.program;
  const uint32_t fresh = r.first_block;
  const uint32_t forker = p.blocks[p.main_block].next;
  EXPECT_EQ(r.main_continued, p.main_block);
  ASSERT_NE(forker, kNone);
  EXPECT_EQ(Ops(p, forker), (std::vector<O>{O::Fork, O::End}));
  EXPECT_EQ(p.code[p.blocks[forker].entry + 1], fresh);
  EXPECT_EQ(Ops(p, fresh), (std::vector<O>{O::Start, O::WaitVar, O::End}));
  // The new block is now the current one: a joined line continues it.
  live.Feed("turn(right)\n", AppendMode::JoinCurrent, &r);
  EXPECT_EQ(r.continued, fresh);
  EXPECT_EQ(live.program.blocks[1].next, kNone);
}

TEST(LowerAppend, SkillsAreLoweredOnceAcrossAppends) {
  Live live;
  live.Feed("Takebox\n", std::nullopt);
  ASSERT_EQ(live.program.skills.size(), 1u);
  live.Feed("Takebox\nGo_Charger\n", AppendMode::JoinCurrent);
  EXPECT_EQ(live.program.skills.size(), 2u);
  EXPECT_EQ(live.program.strings[live.program.skills[1].name], "go_charger");
}

TEST(LowerAppend, ACacheGivesTheSameProgram) {
  const std::vector<std::pair<std::string, AppendMode>> lines = {
      {"turn(left)\n", AppendMode::JoinCurrent},
      {"g = goahead(2)\n", AppendMode::NewBlock},
      {"h = turn(right)\nwait(h)\n", AppendMode::JoinCurrent},
      {"Takebox\n", AppendMode::JoinCurrent},
      {"speed(0.3)\n", AppendMode::NewBlock},
      {"a = 1\nb = a + 2\n", AppendMode::JoinCurrent},
      {"Go_Charger\n", AppendMode::NewBlock}};
  Live plain, cached;
  plain.Feed("goahead(1)\n", std::nullopt);
  cached.Feed("goahead(1)\n", std::nullopt);
  LowerCache cache;
  for (const auto& [text, mode] : lines) {
    AppendResult a, b;
    plain.Feed(text, mode, &a);
    cached.Feed(text, mode, &b, &cache);
    EXPECT_EQ(a.continued, b.continued) << text;
    EXPECT_EQ(a.main_continued, b.main_continued) << text;
  }
  EXPECT_EQ(plain.program, cached.program);
}

}  // namespace
}  // namespace ilmr
