// What bytecode/program.h declares beyond its structs: block kinds' names
// and the line-table lookup. (The opcode table is constexpr, opcodes.h.)
#include "bytecode/program.h"

#include <algorithm>
#include <iterator>

namespace ilmr {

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
