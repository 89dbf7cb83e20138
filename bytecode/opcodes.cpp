// The opcode table expanded from opcodes.def: names, operand formats,
// effects and meanings (Info), instruction widths (InstrWords), decoding a
// code word (DecodeOp) and the stack effect the verifier interprets (Effect).
#include <algorithm>
#include <cstring>
#include <iterator>

#include "bytecode/program.h"

namespace ilmr {
namespace {

constexpr OpInfo kOps[] = {
#define OP(name, operands, effect, meaning) {#name, operands, effect, meaning},
#include "bytecode/opcodes.def"
};
static_assert(std::size(kOps) == static_cast<size_t>(OpCode::kCount));

constexpr uint32_t Width(const char* operands) {
  uint32_t n = 1;
  while (operands[n - 1] != '\0') ++n;
  return n;
}

constexpr uint32_t kWidths[] = {
#define OP(name, operands, effect, meaning) Width(operands),
#include "bytecode/opcodes.def"
};

}  // namespace

const OpInfo& Info(OpCode op) {
  return kOps[static_cast<size_t>(op)];
}

uint32_t InstrWords(OpCode op) {
  return kWidths[static_cast<size_t>(op)];
}

std::optional<OpCode> DecodeOp(uint32_t word) {
  if (word >= static_cast<uint32_t>(OpCode::kCount)) return std::nullopt;
  return static_cast<OpCode>(word);
}

StackEffect Effect(OpCode op) {
  switch (op) {
    case OpCode::PushK:
    case OpCode::LoadV:
    case OpCode::LoadL:
    case OpCode::EqVar:
    case OpCode::NeVar:
      return {0, 1};
    case OpCode::StoreV:
    case OpCode::Pop:
    case OpCode::Ret:
    case OpCode::JmpF:
    case OpCode::PollF:
    case OpCode::WaitTime:
      return {1, 0};
    case OpCode::Neg:
      return {1, 1};
    case OpCode::Add:
    case OpCode::Sub:
    case OpCode::Mul:
    case OpCode::Div:
    case OpCode::Lt:
    case OpCode::Le:
    case OpCode::Gt:
    case OpCode::Ge:
    case OpCode::Eq:
    case OpCode::Ne:
      return {2, 1};
    case OpCode::CallSkill:
      return {-1, 0};
    case OpCode::Jmp:
    case OpCode::End:
    case OpCode::Fork:
    case OpCode::Join:
    case OpCode::WaitVar:
    case OpCode::SetDone:
    case OpCode::Reset:
    case OpCode::Start:
    case OpCode::StartWait:
    case OpCode::Clear:
    case OpCode::Break:
    case OpCode::BreakName:
    case OpCode::Stop:
    case OpCode::Cont:
    case OpCode::Priority:
    case OpCode::kCount:
      return {0, 0};
  }
  return {0, 0};
}

const char* BlockKindName(BlockKind k) {
  switch (k) {
    case BlockKind::Main:
      return "main";
    case BlockKind::Plain:
      return "plain";
    case BlockKind::If:
      return "if";
    case BlockKind::While:
      return "while";
    case BlockKind::Skill:
      return "skill";
  }
  return "?";
}

SourcePos PosAt(const Program& p, uint32_t pc, SourcePos fallback) {
  auto it = std::upper_bound(p.lines.begin(), p.lines.end(), pc,
                             [](uint32_t v, const LineEntry& e) { return v < e.pc; });
  if (it == p.lines.begin()) return fallback;
  return std::prev(it)->pos;
}

}  // namespace ilmr
