// The opcode table expanded from opcodes.def: one row per OpCode, widths
// from the operand strings, decoding and stack effects consistent with it,
// and the dispatch loop reading the table rather than a second list.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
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

size_t Count(const std::string& text, const std::string& word) {
  size_t n = 0;
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

TEST(Opcodes, StackEffectsComeFromThePopsAndPushesColumns) {
  EXPECT_EQ(Effect(OpCode::PushK).pushes, 1);
  EXPECT_EQ(Effect(OpCode::Add).pops, 2);
  EXPECT_EQ(Effect(OpCode::Add).pushes, 1);
  EXPECT_EQ(Effect(OpCode::StoreV).pops, 1);
  EXPECT_EQ(Effect(OpCode::CallSkill).pops, kPopsN);
  EXPECT_EQ(OperandIndex(OpCode::CallSkill, 'N'), 1);
  EXPECT_EQ(Effect(OpCode::PollF).pops, 1);
}

// The prose effect column says `pop` once per popped value (`pop b values`
// for a kPopsN row) and `push` once per pushed value: a row whose numbers
// and words disagree fails here.
TEST(Opcodes, EffectWordsAgreeWithTheNumbers) {
  for (uint32_t i = 0; i < uint32_t(OpCode::kCount); ++i) {
    const OpCode op = *DecodeOp(i);
    const OpInfo& info = Info(op);
    const std::string effect = info.effect;
    if (info.pops == kPopsN) {
      EXPECT_EQ(Count(effect, "pop b values"), 1u) << info.name;
    } else {
      EXPECT_EQ(Count(effect, "pop"), size_t(info.pops)) << info.name << ": " << effect;
    }
    EXPECT_EQ(Count(effect, "push"), size_t(info.pushes)) << info.name << ": " << effect;
  }
}

std::string ReadSource(const std::string& rel) {
  std::ifstream in(std::string(ILMR_SOURCE_DIR) + "/" + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The dispatch loop has a case for every opcode and no `default:` (so
// -Wswitch names a missing one), and steps `pc` by the table's widths, not
// by literals.
TEST(Opcodes, DispatchLoopCoversTheTableAndStepsByItsWidths) {
  const std::string src = ReadSource("vm/dispatch.cpp");
  ASSERT_FALSE(src.empty());
  EXPECT_EQ(src.find("default:"), std::string::npos);
  EXPECT_FALSE(std::regex_search(src, std::regex(R"(pc\s*(\+=|-)\s*[0-9])")))
      << "a literal pc step in vm/dispatch.cpp";
  for (uint32_t i = 0; i < uint32_t(OpCode::kCount); ++i) {
    const std::string label = std::string("case OpCode::") + Info(*DecodeOp(i)).name + ":";
    EXPECT_NE(src.find(label), std::string::npos) << label;
  }
  EXPECT_EQ(src.find("opcodes.def"), std::string::npos) << "a second expansion of the table";
}

}  // namespace
}  // namespace ilmr
