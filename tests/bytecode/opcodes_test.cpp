// The opcode table expanded from opcodes.def: one row per OpCode, widths
// from the operand strings, decoding and stack effects consistent with it.
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

#include "bytecode/program.h"

namespace ilmr {
namespace {

TEST(Opcodes, EveryOpcodeHasARowWithNameAndWidth) {
  std::set<std::string> names;
  for (uint32_t i = 0; i < uint32_t(OpCode::kCount); ++i) {
    auto op = DecodeOp(i);
    ASSERT_TRUE(op.has_value());
    const OpInfo& info = Info(*op);
    EXPECT_TRUE(names.insert(info.name).second) << info.name;
    EXPECT_EQ(InstrWords(*op), 1 + std::strlen(info.operands)) << info.name;
    EXPECT_GT(std::strlen(info.meaning), 0u) << info.name;
  }
  EXPECT_STREQ(Info(OpCode::CallSkill).operands, "PNV");
  EXPECT_EQ(InstrWords(OpCode::CallSkill), 4u);
  EXPECT_EQ(InstrWords(OpCode::End), 1u);
}

TEST(Opcodes, WordsPastTheTableAreNoOpcode) {
  EXPECT_FALSE(DecodeOp(uint32_t(OpCode::kCount)).has_value());
  EXPECT_FALSE(DecodeOp(0xffffffffu).has_value());
}

TEST(Opcodes, StackEffectsMatchTheEffectColumn) {
  EXPECT_EQ(Effect(OpCode::PushK).pushes, 1);
  EXPECT_EQ(Effect(OpCode::Add).pops, 2);
  EXPECT_EQ(Effect(OpCode::Add).pushes, 1);
  EXPECT_EQ(Effect(OpCode::StoreV).pops, 1);
  EXPECT_EQ(Effect(OpCode::CallSkill).pops, -1);
  EXPECT_EQ(Effect(OpCode::PollF).pops, 1);
  // Every row whose effect pops something says `pop`.
  for (uint32_t i = 0; i < uint32_t(OpCode::kCount); ++i) {
    OpCode op = *DecodeOp(i);
    const bool says_pop = std::string(Info(op).effect).find("pop") != std::string::npos;
    EXPECT_EQ(says_pop, Effect(op).pops != 0) << Info(op).name;
  }
}

}  // namespace
}  // namespace ilmr
