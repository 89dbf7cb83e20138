// The opcode table: the one expansion of bytecode/opcodes.def. The OpCode
// enum and a constexpr row per opcode (name, operand format, width, stack
// effect, meaning), so the verifier, the disassembler and the VM's dispatch
// loop read the same numbers, and the loop's `pc` steps are compile-time
// constants taken from the table (kWidth<op>).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace ilmr {

// A `pops` column value: the instruction pops as many values as its `N`
// operand says.
inline constexpr int kPopsN = -1;

enum class OpCode : uint8_t {
#define OP(name, operands, pops, pushes, effect, meaning) name,
#include "bytecode/opcodes.def"
  kCount
};

struct OpInfo {
  const char* name;
  const char* operands;  // one letter per operand word
  uint32_t width;        // code words: 1 + operands
  int pops;              // values popped; kPopsN: the `N` operand's value
  int pushes;            // values pushed
  const char* effect;
  const char* meaning;
};

namespace detail {
constexpr uint32_t OperandWords(const char* operands) {
  uint32_t n = 0;
  while (operands[n] != '\0') ++n;
  return n;
}
}  // namespace detail

inline constexpr OpInfo kOpTable[] = {
#define OP(name, operands, pops, pushes, effect, meaning) \
  {#name, operands, 1 + detail::OperandWords(operands), pops, pushes, effect, meaning},
#include "bytecode/opcodes.def"
};
static_assert(std::size(kOpTable) == static_cast<size_t>(OpCode::kCount));

constexpr const OpInfo& Info(OpCode op) {
  return kOpTable[static_cast<size_t>(op)];
}
// Number of code words of an instruction (1 + operands).
constexpr uint32_t InstrWords(OpCode op) {
  return Info(op).width;
}
// The width of `op` as a compile-time constant (the dispatch loop's steps).
template <OpCode op>
inline constexpr uint32_t kWidth = InstrWords(op);

// The opcode of a code word, or nullopt when the word is no opcode.
constexpr std::optional<OpCode> DecodeOp(uint32_t word) {
  if (word >= static_cast<uint32_t>(OpCode::kCount)) return std::nullopt;
  return static_cast<OpCode>(word);
}

// Values an instruction pops and pushes; `pops` is kPopsN when the `N`
// operand says (CallSkill). The verifier's abstract interpretation reads
// this.
struct StackEffect {
  int pops;
  int pushes;
};
constexpr StackEffect Effect(OpCode op) {
  return {Info(op).pops, Info(op).pushes};
}
// The index (0-based, among the operands) of `op`'s operand `letter`, or -1.
constexpr int OperandIndex(OpCode op, char letter) {
  const char* s = Info(op).operands;
  for (int i = 0; s[i] != '\0'; ++i) {
    if (s[i] == letter) return i;
  }
  return -1;
}
// Every kPopsN row has an `N` operand to read the count from.
static_assert([] {
  for (size_t i = 0; i < std::size(kOpTable); ++i) {
    const auto op = static_cast<OpCode>(i);
    if (Info(op).pops == kPopsN && OperandIndex(op, 'N') < 0) return false;
    if (Info(op).pops < kPopsN || Info(op).pushes < 0) return false;
  }
  return true;
}());

}  // namespace ilmr
