// A lowered ILMR program: code, constant and string pools, the variable
// table, the call-site table (every `[v =] cmd(args)` in the task), the block
// table (every nested block a fiber can run), and the skill table. This is
// what the VM runs and what an .ilmrb image stores; it is self-contained
// (source positions are file/line/col, not pointers into a SourceManager).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bytecode/opcodes.h"
#include "grammar/command_catalog.h"
#include "grammar/enum_names.h"
#include "grammar/fields.h"

namespace ilmr {

// "No index": the one marker for an absent block, variable, string or fiber
// in any uint32_t index (BlockInfo::next, Program::main_block, CallSkill's V
// operand when the call is not bound (ISA change 3), SiteArg::word, the VM's
// fiber links). Signed bindings (BlockInfo/CallSite::binding) use -1; read
// them through a range check (the VM's BoundVar).
inline constexpr uint32_t kNone = UINT32_MAX;

// Variable fields (Field, grammar/fields.h): LoadV's field operand is the
// field's code.
// How a command or construct ended; the `ok` field holds it (0–3, in this
// order).
// clang-format off
#define ILMR_OUTCOMES(X) X(None, "none") X(Done, "done") X(Broken, "broken") X(Failed, "failed")
// clang-format on
enum class Outcome : uint8_t { ILMR_OUTCOMES(ILMR_ENUMERATOR) };
inline constexpr std::string_view kOutcomeNames[] = {ILMR_OUTCOMES(ILMR_ENUM_NAME)};

struct SourcePos {
  uint32_t file = 0;  // index into Program::files
  uint32_t line = 0;
  uint32_t col = 0;
  bool operator==(const SourcePos&) const = default;
};

// One argument of a call site, as the checker resolved it.
struct SiteArg {
  enum class Kind : uint8_t {
    Const,     // number: constant value in `number`
    Expr,      // number: evaluate the code at `index` (ends with Ret) when the command starts
    Variable,  // a whole variable: `index` is the variable
    Local,     // a skill parameter used as a number: `index` is the local slot
    Word,      // keyword / name / object / identifier / text: `index` is a string
    Device,    // a model device: `index` is its id, `word` its name string
  };
  Kind kind = Kind::Const;
  uint8_t param = 0;  // index of the parameter in the matched form
  uint32_t index = 0;
  double number = 0;
  // String index of the argument's name where it has one: the device of a
  // Device, the model identifier a Const was folded from; else kNone.
  // (ISA change 1.)
  uint32_t word = kNone;
  bool operator==(const SiteArg&) const = default;
};

struct CallSite {
  CommandId command = CommandId::kCount;
  uint8_t form = 0;
  int32_t binding = -1;  // variable index or -1
  uint32_t text = 0;     // string index: the statement's source text, lowercase (break matching)
  SourcePos pos;
  std::vector<SiteArg> args;
  bool operator==(const CallSite&) const = default;
};

// Main: the task's top level, forks its blocks. Plain: a block of
// statements. If: guard loop then body. While: a loop. Skill: a skill
// body's top level.
// clang-format off
#define ILMR_BLOCK_KINDS(X) \
  X(Main, "main") X(Plain, "plain") X(If, "if") X(While, "while") X(Skill, "skill")
// clang-format on
enum class BlockKind : uint8_t { ILMR_BLOCK_KINDS(ILMR_ENUMERATOR) };
inline constexpr std::string_view kBlockKindNames[] = {ILMR_BLOCK_KINDS(ILMR_ENUM_NAME)};

struct BlockInfo {
  uint32_t entry = 0;  // code offset
  BlockKind kind = BlockKind::Plain;
  int32_t binding = -1;  // variable bound to a while, or -1
  uint32_t label = 0;    // string index: "while", "if", skill name, ...
  SourcePos pos;
  bool priority = false;  // first statement is `priority = highest`
  // Continuation (ISA change 2, for LowerAppend): when a fiber's cursor
  // reaches this block's final End and `next` is a block index, the cursor
  // continues at blocks[next].entry in the same fiber (same stack, locals,
  // children) instead of passing the end. kNone: none.
  uint32_t next = kNone;
  bool operator==(const BlockInfo&) const = default;
};

struct SkillInfo {
  uint32_t name = 0;  // string index
  uint32_t nparams = 0;
  uint32_t block = 0;  // BlockInfo index of its body (kind Skill)
  bool operator==(const SkillInfo&) const = default;
};

// The line table: the statement that code from `pc` on (up to the next
// entry) was lowered from, so the VM's events and errors name the statement
// that caused them (Lua's lineinfo). Sorted by pc.
struct LineEntry {
  uint32_t pc = 0;
  SourcePos pos;
  bool operator==(const LineEntry&) const = default;
};

struct Program {
  std::vector<uint32_t> code;  // opcode words and operand words
  std::vector<double> constants;
  std::vector<std::string> strings;
  std::vector<std::string> variables;  // lowercase names
  std::vector<std::string> files;
  std::vector<CallSite> sites;
  std::vector<BlockInfo> blocks;
  std::vector<SkillInfo> skills;
  std::vector<LineEntry> lines;
  uint32_t main_block = kNone;
  uint64_t model_fingerprint = 0;
  bool operator==(const Program&) const = default;
};

// The position of the statement the code at `pc` belongs to (the line
// table's last entry at or before pc), or `fallback` when there is none.
SourcePos PosAt(const Program& p, uint32_t pc, SourcePos fallback);
// For the disassembler and messages.
std::string_view BlockKindName(BlockKind k);

}  // namespace ilmr
