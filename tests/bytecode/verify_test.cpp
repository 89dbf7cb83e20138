// The verifier accepts a well-formed program and rejects each kind of
// malformation with a message that says what is wrong.
#include "bytecode/verify.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "grammar/limits.h"
#include "sample_program.h"

namespace ilmr {
namespace {

using ::testing::HasSubstr;

std::string Reject(const std::function<void(Program&)>& mutate) {
  Program p = testing::SampleProgram();
  mutate(p);
  auto r = Verify(p);
  return r.ok() ? std::string("<accepted>") : r.error();
}

// Offset of the first instruction `op` in block `b`.
uint32_t Find(const Program& p, uint32_t b, OpCode op) {
  for (uint32_t pc = p.blocks[b].entry;; pc += InstrWords(*DecodeOp(p.code[pc]))) {
    if (*DecodeOp(p.code[pc]) == op) return pc;
  }
}

TEST(Verify, AcceptsTheSample) {
  auto r = Verify(testing::SampleProgram());
  EXPECT_TRUE(r.ok()) << r.error();
}

TEST(Verify, RejectsUnknownOpcode) {
  EXPECT_THAT(Reject([](Program& p) { p.code[p.blocks[1].entry] = 200; }),
              HasSubstr("unknown opcode 200"));
}

TEST(Verify, RejectsTruncatedInstruction) {
  // Drop the last word of the expression region: `Ret` becomes the end and
  // `Mul`... the region then lacks its Ret.
  EXPECT_THAT(Reject([](Program& p) { p.code.back() = uint32_t(OpCode::PushK); }),
              HasSubstr("truncated"));
}

TEST(Verify, RejectsOperandsOutOfRange) {
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 1, OpCode::PushK) + 1] = 99; }),
              HasSubstr("constant 99"));
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 2, OpCode::Reset) + 1] = 7; }),
              HasSubstr("variable 7"));
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 2, OpCode::LoadV) + 2] = 9; }),
              HasSubstr("field 9"));
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 1, OpCode::Start) + 1] = 5; }),
              HasSubstr("call site 5"));
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 0, OpCode::Fork) + 1] = 50; }),
              HasSubstr("block 50"));
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 1, OpCode::CallSkill) + 1] = 3; }),
              HasSubstr("skill 3"));
}

TEST(Verify, RejectsJumpOutsideItsBlockOrOffBoundary) {
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 2, OpCode::Jmp) + 1] = 0; }),
              HasSubstr("outside the block"));
  EXPECT_THAT(
      Reject([](Program& p) { p.code[Find(p, 2, OpCode::JmpF) + 1] = p.blocks[2].entry + 1; }),
      HasSubstr("not an instruction"));
}

TEST(Verify, RejectsBlockNotEndingInEnd) {
  EXPECT_THAT(Reject([](Program& p) { p.code[p.blocks[1].entry - 1] = uint32_t(OpCode::Pop); }),
              HasSubstr("does not end in `End` or `Jmp`"));
}

TEST(Verify, RejectsRetOutsideExpressions) {
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 3, OpCode::End)] = uint32_t(OpCode::Ret); }),
              HasSubstr("`Ret` outside an argument expression"));
}

TEST(Verify, RejectsStackUnderflowAndImbalance) {
  EXPECT_THAT(
      Reject([](Program& p) { p.code[Find(p, 4, OpCode::PushK)] = uint32_t(OpCode::LoadL); }),
      HasSubstr("`LoadL` slot"));
  EXPECT_THAT(Reject([](Program& p) {
                uint32_t at = Find(p, 1, OpCode::PushK);
                p.code[at] = p.code[at + 1] = uint32_t(OpCode::Stop);
              }),
              HasSubstr("`WaitTime` needs 1 values on the stack, has 0"));
  EXPECT_THAT(
      Reject([](Program& p) { p.code[Find(p, 4, OpCode::StoreV)] = uint32_t(OpCode::Clear); }),
      HasSubstr("`End` with 1 values left"));
}

TEST(Verify, RejectsLocalsOutsideSkillsAndBeyondParams) {
  EXPECT_THAT(Reject([](Program& p) {
                p.sites[0].args.push_back({SiteArg::Kind::Local, 0, 0, 0});
              }),
              HasSubstr("skill parameter used outside a skill"));
  EXPECT_THAT(Reject([](Program& p) { p.sites[1].args[0].index = 1; }),
              HasSubstr("local 1 but the skill has 1"));
}

TEST(Verify, RejectsCallSitesTheCatalogDoesNotKnow) {
  EXPECT_THAT(Reject([](Program& p) { p.sites[0].command = CommandId::kCount; }),
              HasSubstr("unknown command"));
  EXPECT_THAT(Reject([](Program& p) { p.sites[1].form = 7; }), HasSubstr("form 7 is out of range"));
  EXPECT_THAT(Reject([](Program& p) { p.sites[1].args[1].param = 9; }),
              HasSubstr("parameter 9 is out of range"));
  EXPECT_THAT(Reject([](Program& p) { p.sites[0].binding = 4; }), HasSubstr("bound variable 4"));
}

TEST(Verify, RejectsNonFiniteConstants) {
  EXPECT_THAT(Reject([](Program& p) { p.constants[1] = std::nan(""); }),
              HasSubstr("constant 1 is not a finite"));
  EXPECT_THAT(Reject([](Program& p) { p.sites[1].args[1].number = INFINITY; }),
              HasSubstr("not a finite"));
}

TEST(Verify, RejectsBadMainBlockAndBlockTree) {
  EXPECT_THAT(Reject([](Program& p) { p.main_block = 40; }),
              HasSubstr("main block 40 is out of range"));
  EXPECT_THAT(Reject([](Program& p) { p.main_block = 1; }), HasSubstr("kind main"));
  // b3 forked twice: from b1 and (now) from b0.
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 0, OpCode::Fork) + 1] = 3; }),
              HasSubstr("parents"));
  EXPECT_THAT(Reject([](Program& p) { p.blocks[2].next = 5; }), HasSubstr("not a plain block"));
}

TEST(Verify, RejectsWrongSkillArgumentCountAndRecursion) {
  EXPECT_THAT(Reject([](Program& p) { p.code[Find(p, 1, OpCode::CallSkill) + 2] = 0; }),
              HasSubstr("passes 0 arguments, skill 0 takes 1"));
  Program p;
  p.files = {"r.ilmr"};
  p.strings = {"main", "r"};
  p.code = {uint32_t(OpCode::End), uint32_t(OpCode::CallSkill), 0, 0, kNone, uint32_t(OpCode::End)};
  p.blocks = {BlockInfo{0, BlockKind::Main, -1, 0, {}, false},
              BlockInfo{1, BlockKind::Skill, -1, 1, {}, false}};
  p.skills = {SkillInfo{1, 0, 1}};
  p.main_block = 0;
  auto r = Verify(p);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("recursively"));
}

TEST(Verify, RejectsExpressionThatIsABlockEntry) {
  EXPECT_THAT(Reject([](Program& p) { p.sites[0].args[0].index = p.blocks[1].entry; }),
              HasSubstr("is the entry of block 1"));
}

}  // namespace
}  // namespace ilmr

namespace ilmr {
namespace {

// main: PushK 0 ×n; Pop ×n; End
Program DeepStack(uint32_t n) {
  Program p;
  p.files = {"deep.ilmr"};
  p.strings = {"main"};
  p.constants = {0};
  for (uint32_t i = 0; i < n; ++i) p.code.insert(p.code.end(), {uint32_t(OpCode::PushK), 0});
  for (uint32_t i = 0; i < n; ++i) p.code.push_back(uint32_t(OpCode::Pop));
  p.code.push_back(uint32_t(OpCode::End));
  p.blocks = {BlockInfo{0, BlockKind::Main, -1, 0, {}, false}};
  p.main_block = 0;
  return p;
}

TEST(Verify, StackDepthAtTheLimitAndOnePast) {
  EXPECT_TRUE(Verify(DeepStack(limits::kMaxStackDepth)).ok());
  auto r = Verify(DeepStack(limits::kMaxStackDepth + 1));
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error(), ::testing::HasSubstr("stack depth exceeds 512"));
}

}  // namespace
}  // namespace ilmr
