// Which variables a program reads (reads.h).
#include "bytecode/reads.h"

#include "bytecode/opcodes.h"

namespace ilmr {

std::vector<uint32_t> VariablesReadIn(const Program& p, uint32_t begin, uint32_t end) {
  std::vector<uint32_t> out;
  if (end > p.code.size()) end = static_cast<uint32_t>(p.code.size());
  for (uint32_t pc = begin; pc < end;) {
    const auto op = DecodeOp(p.code[pc]);
    if (!op || pc + InstrWords(*op) > end) break;
    switch (*op) {
      case OpCode::LoadV:
      case OpCode::WaitVar:
        out.push_back(p.code[pc + 1]);
        break;
      case OpCode::EqVar:
      case OpCode::NeVar:
        out.push_back(p.code[pc + 1]);
        out.push_back(p.code[pc + 2]);
        break;
      default:
        break;
    }
    pc += InstrWords(*op);
  }
  return out;
}

std::vector<uint32_t> GuardReads(const Program& p, uint32_t block) {
  if (block >= p.blocks.size() || p.blocks[block].kind != BlockKind::If) return {};
  const uint32_t entry = p.blocks[block].entry;
  for (uint32_t pc = entry; pc < p.code.size();) {
    const auto op = DecodeOp(p.code[pc]);
    if (!op || pc + InstrWords(*op) > p.code.size()) break;
    if (*op == OpCode::PollF) return VariablesReadIn(p, entry, pc);
    if (*op == OpCode::End) break;
    pc += InstrWords(*op);
  }
  return {};
}

std::vector<bool> VariablesRead(const Program& p) {
  std::vector<bool> read(p.variables.size(), false);
  auto mark = [&](uint32_t v) {
    if (v < read.size()) read[v] = true;
  };
  for (uint32_t v : VariablesReadIn(p, 0, static_cast<uint32_t>(p.code.size()))) mark(v);
  for (const CallSite& s : p.sites) {
    for (const SiteArg& a : s.args) {
      if (a.kind == SiteArg::Kind::Variable) mark(a.index);
    }
  }
  return read;
}

}  // namespace ilmr
