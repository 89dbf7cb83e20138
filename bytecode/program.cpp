// What bytecode/program.h declares beyond its structs: block kinds' names
// and the line-table lookup. (The opcode table is constexpr, opcodes.h.)
#include "bytecode/program.h"

#include <algorithm>
#include <iterator>

namespace ilmr {

std::string_view BlockKindName(BlockKind k) {
  return NameIn(kBlockKindNames, k);
}

SourcePos PosAt(const Program& p, uint32_t pc, SourcePos fallback) {
  auto it = std::upper_bound(p.lines.begin(), p.lines.end(), pc,
                             [](uint32_t v, const LineEntry& e) { return v < e.pc; });
  if (it == p.lines.begin()) return fallback;
  return std::prev(it)->pos;
}

}  // namespace ilmr
