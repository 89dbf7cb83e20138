// The bytecode verifier (see verify.h). The code is partitioned into
// *regions*: one per block (from its entry to the next region start) and one
// per argument expression (ExprRef) a call site names. Each region is decoded
// linearly, every operand is range-checked against the pools and against the
// region's owner (main or a skill: locals exist only in skills), and a small
// abstract interpretation gives every instruction one known stack depth.
#include "bytecode/verify.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "grammar/limits.h"

namespace ilmr {
namespace {

constexpr int kNoOwner = -1;  // a region of the task itself (no locals)

struct Region {
  uint32_t begin = 0;
  uint32_t end = 0;
  int block = -1;  // block index, or -1 for an argument expression
  int owner = kNoOwner;
  bool owner_known = false;
};

class Verifier {
 public:
  explicit Verifier(const Program& p) : p_(p) {}
  std::optional<std::string> Run();

 private:
  std::optional<std::string> CheckPools() const;
  std::optional<std::string> CheckPos(const SourcePos& pos, const std::string& what) const;
  std::optional<std::string> CheckBlocksAndSkills() const;
  std::optional<std::string> BuildRegions();
  std::optional<std::string> DecodeRegion(Region& r);
  std::optional<std::string> CheckOperand(const Region& r, uint32_t at, OpCode op, char kind,
                                          uint32_t value);
  std::optional<std::string> AssignOwners();
  std::optional<std::string> CheckSkillRecursion() const;
  std::optional<std::string> CheckSites();
  std::optional<std::string> CheckStack(const Region& r) const;
  std::string Where(const Region& r, uint32_t at) const;
  Region* RegionAt(uint32_t start);

  const Program& p_;
  std::vector<Region> regions_;
  std::map<uint32_t, size_t> region_of_start_;
  // Decoded facts, per block region: forks, started sites, skill calls.
  std::vector<std::vector<uint32_t>> forks_;   // by block
  std::vector<std::vector<uint32_t>> starts_;  // by block
  std::vector<std::vector<uint32_t>> calls_;   // by block: skill indices
  std::vector<int> block_owner_;
  std::vector<int> site_owner_;
};

std::string Verifier::Where(const Region& r, uint32_t at) const {
  if (r.block >= 0) {
    return fmt::format("block {} ({}) code {}", r.block, BlockKindName(p_.blocks[r.block].kind),
                       at);
  }
  return fmt::format("argument expression at code {}", at);
}

Region* Verifier::RegionAt(uint32_t start) {
  auto it = region_of_start_.find(start);
  return it == region_of_start_.end() ? nullptr : &regions_[it->second];
}

std::optional<std::string> Verifier::CheckPos(const SourcePos& pos, const std::string& what) const {
  if (pos.file >= p_.files.size()) {
    return fmt::format("{}: source file index {} is out of range (the image has {} files)", what,
                       pos.file, p_.files.size());
  }
  return std::nullopt;
}

std::optional<std::string> Verifier::CheckPools() const {
  for (size_t i = 0; i < p_.constants.size(); ++i) {
    if (!std::isfinite(p_.constants[i])) {
      return fmt::format("constant {} is not a finite number", i);
    }
  }
  std::set<std::string> names;
  for (size_t i = 0; i < p_.variables.size(); ++i) {
    if (p_.variables[i].empty()) return fmt::format("variable {} has an empty name", i);
    if (!names.insert(p_.variables[i]).second) {
      return fmt::format("variable `{}` is defined twice", p_.variables[i]);
    }
  }
  if (p_.variables.size() > limits::kMaxVariables) {
    return fmt::format("{} variables; the limit is {}", p_.variables.size(), limits::kMaxVariables);
  }
  for (size_t i = 0; i < p_.lines.size(); ++i) {
    const LineEntry& l = p_.lines[i];
    if (l.pc >= p_.code.size()) {
      return fmt::format("line table entry {}: code {} is outside the code (size {})", i, l.pc,
                         p_.code.size());
    }
    if (i > 0 && l.pc <= p_.lines[i - 1].pc) {
      return fmt::format("line table entry {}: code {} does not follow code {}", i, l.pc,
                         p_.lines[i - 1].pc);
    }
    if (auto e = CheckPos(l.pos, fmt::format("line table entry {}", i))) return e;
  }
  return std::nullopt;
}

std::optional<std::string> Verifier::CheckBlocksAndSkills() const {
  if (p_.main_block >= p_.blocks.size()) {
    return fmt::format("main block {} is out of range (the image has {} blocks)", p_.main_block,
                       p_.blocks.size());
  }
  std::vector<int> skill_of_block(p_.blocks.size(), -1);
  for (size_t i = 0; i < p_.skills.size(); ++i) {
    const SkillInfo& s = p_.skills[i];
    if (s.name >= p_.strings.size()) return fmt::format("skill {}: name string out of range", i);
    if (s.nparams > limits::kMaxArguments) {
      return fmt::format("skill {}: {} parameters; the limit is {}", i, s.nparams,
                         limits::kMaxArguments);
    }
    if (s.block >= p_.blocks.size() || p_.blocks[s.block].kind != BlockKind::Skill) {
      return fmt::format("skill {}: block {} is not a skill block", i, s.block);
    }
    if (skill_of_block[s.block] >= 0) {
      return fmt::format("skills {} and {} share block {}", skill_of_block[s.block], i, s.block);
    }
    skill_of_block[s.block] = static_cast<int>(i);
  }
  for (size_t i = 0; i < p_.blocks.size(); ++i) {
    const BlockInfo& b = p_.blocks[i];
    const std::string what = fmt::format("block {}", i);
    if (b.kind > BlockKind::Skill) return what + ": unknown block kind";
    if ((b.kind == BlockKind::Main) != (i == p_.main_block)) {
      return what + ": only the main block may be (and must be) of kind main";
    }
    if (b.kind == BlockKind::Skill && skill_of_block[i] < 0) {
      return what + ": skill block that no skill names";
    }
    if (b.binding < -1 ||
        (b.binding >= 0 && static_cast<size_t>(b.binding) >= p_.variables.size())) {
      return fmt::format("{}: bound variable {} is out of range", what, b.binding);
    }
    if (b.label >= p_.strings.size()) return what + ": label string out of range";
    if (b.next != kNone && b.next >= p_.blocks.size()) {
      return fmt::format("{}: continuation block {} is out of range", what, b.next);
    }
    if (b.next != kNone && p_.blocks[b.next].kind != BlockKind::Plain) {
      return fmt::format("{}: continuation block {} is not a plain block", what, b.next);
    }
    if (auto e = CheckPos(b.pos, what)) return e;
  }
  return std::nullopt;
}

std::optional<std::string> Verifier::BuildRegions() {
  const auto size = static_cast<uint32_t>(p_.code.size());
  std::map<uint32_t, int> starts;  // offset -> block index or -1 (expression)
  for (size_t i = 0; i < p_.blocks.size(); ++i) {
    uint32_t e = p_.blocks[i].entry;
    if (e >= size)
      return fmt::format("block {}: entry {} is outside the code (size {})", i, e, size);
    auto [it, fresh] = starts.emplace(e, static_cast<int>(i));
    if (!fresh) return fmt::format("blocks {} and {} share entry {}", it->second, i, e);
  }
  for (size_t s = 0; s < p_.sites.size(); ++s) {
    for (const SiteArg& a : p_.sites[s].args) {
      if (a.kind != SiteArg::Kind::Expr) continue;
      if (a.index >= size) {
        return fmt::format("call site {}: expression at {} is outside the code (size {})", s,
                           a.index, size);
      }
      auto [it, fresh] = starts.emplace(a.index, -1);
      if (!fresh && it->second >= 0) {
        return fmt::format("call site {}: expression at {} is the entry of block {}", s, a.index,
                           it->second);
      }
    }
  }
  if (size > 0 && (starts.empty() || starts.begin()->first != 0)) {
    return std::string("code 0 belongs to no block or expression");
  }
  for (auto it = starts.begin(); it != starts.end(); ++it) {
    auto next = std::next(it);
    Region r;
    r.begin = it->first;
    r.end = next == starts.end() ? size : next->first;
    r.block = it->second;
    region_of_start_[r.begin] = regions_.size();
    regions_.push_back(r);
  }
  return std::nullopt;
}

std::optional<std::string> Verifier::CheckOperand(const Region& r, uint32_t at, OpCode op,
                                                  char kind, uint32_t v) {
  auto bad = [&](const char* what, size_t count) {
    return fmt::format("{}: `{}` {} {} is out of range (0…{})", Where(r, at), Info(op).name, what,
                       v, count == 0 ? std::string("none") : std::to_string(count - 1));
  };
  switch (kind) {
    case 'K':
      if (v >= p_.constants.size()) return bad("constant", p_.constants.size());
      break;
    case 'V':
      if (op == OpCode::CallSkill && v == kNone) break;
      if (v >= p_.variables.size()) return bad("variable", p_.variables.size());
      break;
    case 'F':
      if (v >= static_cast<uint32_t>(Field::kCount)) return bad("field", size_t(Field::kCount));
      break;
    case 'S':
      if (v >= p_.sites.size()) return bad("call site", p_.sites.size());
      break;
    case 'B':
      if (v >= p_.blocks.size()) return bad("block", p_.blocks.size());
      break;
    case 'T':
      if (v >= p_.strings.size()) return bad("string", p_.strings.size());
      break;
    case 'P':
      if (v >= p_.skills.size()) return bad("skill", p_.skills.size());
      break;
    case 'J':
      if (v < r.begin || v >= r.end) {
        return fmt::format("{}: `{}` target {} is outside the {}'s code {}…{}", Where(r, at),
                           Info(op).name, v, r.block >= 0 ? "block" : "expression", r.begin,
                           r.end - 1);
      }
      break;
    case 'L':  // checked against the owner once owners are known
    case 'N':
      if (v > limits::kMaxStackDepth) return bad("count", limits::kMaxStackDepth + 1);
      break;
    default:
      return fmt::format("{}: `{}` has an unknown operand format", Where(r, at), Info(op).name);
  }
  return std::nullopt;
}

bool IsValueOp(OpCode op) {
  return op <= OpCode::Ret;
}

std::optional<std::string> Verifier::DecodeRegion(Region& r) {
  uint32_t pc = r.begin;
  OpCode last = OpCode::End;
  while (pc < r.end) {
    auto op = DecodeOp(p_.code[pc]);
    if (!op) return fmt::format("{}: unknown opcode {}", Where(r, pc), p_.code[pc]);
    uint32_t width = InstrWords(*op);
    if (pc + width > r.end) {
      return fmt::format("{}: `{}` is truncated (needs {} words, {} left)", Where(r, pc),
                         Info(*op).name, width, r.end - pc);
    }
    const bool in_expr = r.block < 0;
    if (in_expr && !IsValueOp(*op)) {
      return fmt::format("{}: `{}` is not allowed in an argument expression", Where(r, pc),
                         Info(*op).name);
    }
    if (!in_expr && *op == OpCode::Ret) {
      return fmt::format("{}: `Ret` outside an argument expression", Where(r, pc));
    }
    const char* fmt_ops = Info(*op).operands;
    for (uint32_t i = 0; fmt_ops[i] != '\0'; ++i) {
      if (auto e = CheckOperand(r, pc, *op, fmt_ops[i], p_.code[pc + 1 + i])) return e;
    }
    if (!in_expr && width > 1) {
      const uint32_t a = p_.code[pc + 1];
      if (*op == OpCode::Fork) forks_[r.block].push_back(a);
      if (*op == OpCode::Start || *op == OpCode::StartWait) starts_[r.block].push_back(a);
      if (*op == OpCode::CallSkill) calls_[r.block].push_back(a);
    }
    last = *op;
    pc += width;
  }
  if (r.block >= 0 && last != OpCode::End && last != OpCode::Jmp) {
    return fmt::format("block {} ({}) does not end in `End` or `Jmp`", r.block,
                       BlockKindName(p_.blocks[r.block].kind));
  }
  if (r.block < 0 && last != OpCode::Ret) {
    return fmt::format("argument expression at code {} does not end in `Ret`", r.begin);
  }
  return std::nullopt;
}

// Every block but main and the skill blocks has exactly one parent (a Fork or
// a continuation link); owners flow from main (no locals) and each skill.
std::optional<std::string> Verifier::AssignOwners() {
  const size_t n = p_.blocks.size();
  std::vector<std::vector<uint32_t>> children(n);
  std::vector<int> parents(n, 0);
  for (size_t b = 0; b < n; ++b) {
    for (uint32_t c : forks_[b]) {
      BlockKind k = p_.blocks[c].kind;
      if (k == BlockKind::Main || k == BlockKind::Skill) {
        return fmt::format("block {}: `Fork` of block {}, which is a {} block", b, c,
                           BlockKindName(k));
      }
      children[b].push_back(c);
      ++parents[c];
    }
    if (p_.blocks[b].next != kNone) {
      children[b].push_back(p_.blocks[b].next);
      ++parents[p_.blocks[b].next];
    }
  }
  block_owner_.assign(n, kNoOwner - 1);
  std::vector<uint32_t> work;
  auto root = [&](uint32_t b, int owner) {
    if (parents[b] != 0) return fmt::format("block {} is a root but is also forked", b);
    block_owner_[b] = owner;
    work.push_back(b);
    return std::string();
  };
  if (auto e = root(p_.main_block, kNoOwner); !e.empty()) return e;
  for (size_t s = 0; s < p_.skills.size(); ++s) {
    if (auto e = root(p_.skills[s].block, static_cast<int>(s)); !e.empty()) return e;
  }
  while (!work.empty()) {
    uint32_t b = work.back();
    work.pop_back();
    for (uint32_t c : children[b]) {
      if (parents[c] != 1)
        return fmt::format("block {} has {} parents; blocks form a tree", c, parents[c]);
      block_owner_[c] = block_owner_[b];
      work.push_back(c);
    }
  }
  for (size_t b = 0; b < n; ++b) {
    if (block_owner_[b] < kNoOwner) {
      return fmt::format("block {} is not reachable from the main block or a skill", b);
    }
  }
  return std::nullopt;
}

std::optional<std::string> Verifier::CheckSkillRecursion() const {
  const size_t n = p_.skills.size();
  std::vector<std::set<uint32_t>> calls(n);
  for (size_t b = 0; b < p_.blocks.size(); ++b) {
    if (block_owner_[b] < 0) continue;
    for (uint32_t s : calls_[b]) calls[block_owner_[b]].insert(s);
  }
  // Kahn's algorithm: a skill call graph with a cycle leaves nodes behind.
  std::vector<int> indeg(n, 0);
  for (size_t s = 0; s < n; ++s) {
    for (uint32_t t : calls[s]) ++indeg[t];
  }
  std::vector<size_t> ready;
  for (size_t s = 0; s < n; ++s) {
    if (indeg[s] == 0) ready.push_back(s);
  }
  size_t seen = 0;
  while (!ready.empty()) {
    size_t s = ready.back();
    ready.pop_back();
    ++seen;
    for (uint32_t t : calls[s]) {
      if (--indeg[t] == 0) ready.push_back(t);
    }
  }
  if (seen != n) return std::string("skills call each other recursively");
  return std::nullopt;
}

std::optional<std::string> CheckSiteArg(const Program& p, size_t s, const SiteArg& a,
                                        const FormSpec& form, int owner) {
  const std::string what = fmt::format("call site {} ({})", s, Spec(p.sites[s].command).name);
  if (a.kind > SiteArg::Kind::Device) return what + ": unknown argument kind";
  if (a.word != kNone && a.word >= p.strings.size()) {
    return what + ": argument name string out of range";
  }
  if (a.param >= form.params.size()) {
    return fmt::format("{}: parameter {} is out of range for form `{}`", what, a.param,
                       form.syntax);
  }
  switch (a.kind) {
    case SiteArg::Kind::Const:
      if (!std::isfinite(a.number)) return what + ": argument constant is not a finite number";
      break;
    case SiteArg::Kind::Expr:
      break;  // a region start by construction
    case SiteArg::Kind::Variable:
      if (a.index >= p.variables.size()) return what + ": argument variable out of range";
      break;
    case SiteArg::Kind::Local:
      if (owner < 0) return what + ": skill parameter used outside a skill";
      if (a.index >= p.skills[owner].nparams) {
        return fmt::format("{}: local {} but the skill has {} parameters", what, a.index,
                           p.skills[owner].nparams);
      }
      break;
    case SiteArg::Kind::Word:
      if (a.index >= p.strings.size()) return what + ": argument string out of range";
      break;
    case SiteArg::Kind::Device:
      if (a.word == kNone) return what + ": device argument without its name";
      break;
  }
  return std::nullopt;
}

std::optional<std::string> Verifier::CheckSites() {
  site_owner_.assign(p_.sites.size(), kNoOwner - 1);
  for (size_t b = 0; b < p_.blocks.size(); ++b) {
    for (uint32_t s : starts_[b]) {
      if (site_owner_[s] >= kNoOwner) return fmt::format("call site {} is started twice", s);
      site_owner_[s] = block_owner_[b];
    }
  }
  for (size_t s = 0; s < p_.sites.size(); ++s) {
    const CallSite& site = p_.sites[s];
    const int owner = std::max(site_owner_[s], kNoOwner);
    if (site.command >= CommandId::kCount) return fmt::format("call site {}: unknown command", s);
    const CommandSpec& spec = Spec(site.command);
    if (site.form >= spec.forms.size()) {
      return fmt::format("call site {} ({}): form {} is out of range", s, spec.name, site.form);
    }
    if (site.binding < -1 ||
        (site.binding >= 0 && static_cast<size_t>(site.binding) >= p_.variables.size())) {
      return fmt::format("call site {}: bound variable {} is out of range", s, site.binding);
    }
    if (site.text >= p_.strings.size()) return fmt::format("call site {}: text out of range", s);
    if (site.args.size() > limits::kMaxArguments) {
      return fmt::format("call site {}: {} arguments; the limit is {}", s, site.args.size(),
                         limits::kMaxArguments);
    }
    if (auto e = CheckPos(site.pos, fmt::format("call site {}", s))) return e;
    for (const SiteArg& a : site.args) {
      if (auto e = CheckSiteArg(p_, s, a, spec.forms[site.form], owner)) return e;
      if (a.kind != SiteArg::Kind::Expr) continue;
      Region* r = RegionAt(a.index);
      if (r->owner_known && r->owner != owner) {
        return fmt::format("expression at code {} is shared by a skill and the task", a.index);
      }
      r->owner = owner;
      r->owner_known = true;
    }
  }
  return std::nullopt;
}

// Abstract interpretation: one depth per instruction, the same on every path.
std::optional<std::string> Verifier::CheckStack(const Region& r) const {
  const uint32_t len = r.end - r.begin;
  std::vector<int> depth(len, -1);
  std::vector<bool> boundary(len, false);
  for (uint32_t pc = r.begin; pc < r.end; pc += InstrWords(*DecodeOp(p_.code[pc]))) {
    boundary[pc - r.begin] = true;
  }
  std::vector<uint32_t> work{r.begin};
  depth[0] = 0;
  auto flow = [&](uint32_t from, uint32_t to, int d) -> std::optional<std::string> {
    if (to >= r.end || !boundary[to - r.begin]) {
      return fmt::format("{}: jump target {} is not an instruction of this code", Where(r, from),
                         to);
    }
    int& slot = depth[to - r.begin];
    if (slot == -1) {
      slot = d;
      work.push_back(to);
    } else if (slot != d) {
      return fmt::format("{}: stack depth {} here but {} on another path to {}", Where(r, from), d,
                         slot, to);
    }
    return std::nullopt;
  };
  while (!work.empty()) {
    const uint32_t pc = work.back();
    work.pop_back();
    const OpCode op = *DecodeOp(p_.code[pc]);
    const int d = depth[pc - r.begin];
    const StackEffect eff = Effect(op);
    const int pops =
        eff.pops == kPopsN ? static_cast<int>(p_.code[pc + 1 + OperandIndex(op, 'N')]) : eff.pops;
    if (pops > d) {
      return fmt::format("{}: `{}` needs {} values on the stack, has {}", Where(r, pc),
                         Info(op).name, pops, d);
    }
    const int nd = d - pops + eff.pushes;
    if (nd > static_cast<int>(limits::kMaxStackDepth)) {
      return fmt::format("{}: stack depth exceeds {}", Where(r, pc), limits::kMaxStackDepth);
    }
    const uint32_t next = pc + InstrWords(op);
    std::optional<std::string> e;
    switch (op) {
      case OpCode::End:
        if (d != 0) e = fmt::format("{}: `End` with {} values left on the stack", Where(r, pc), d);
        break;
      case OpCode::Ret:
        if (nd != 0)
          e = fmt::format("{}: `Ret` with {} values left on the stack", Where(r, pc), nd);
        break;
      case OpCode::Jmp:
        e = flow(pc, p_.code[pc + 1], nd);
        break;
      case OpCode::JmpF:
      case OpCode::PollF:
        e = flow(pc, p_.code[pc + 1], nd);
        if (!e) e = flow(pc, next, nd);
        break;
      default:
        e = flow(pc, next, nd);
        break;
    }
    if (e) return e;
  }
  return std::nullopt;
}

std::optional<std::string> Verifier::Run() {
  if (auto e = CheckPools()) return e;
  if (auto e = CheckBlocksAndSkills()) return e;
  if (auto e = BuildRegions()) return e;
  forks_.assign(p_.blocks.size(), {});
  starts_.assign(p_.blocks.size(), {});
  calls_.assign(p_.blocks.size(), {});
  for (Region& r : regions_) {
    if (auto e = DecodeRegion(r)) return e;
  }
  if (auto e = AssignOwners()) return e;
  if (auto e = CheckSkillRecursion()) return e;
  if (auto e = CheckSites()) return e;
  for (Region& r : regions_) {
    if (r.block >= 0) {
      r.owner = block_owner_[r.block];
    } else if (!r.owner_known) {
      r.owner = kNoOwner;
    }
    const int nlocals = r.owner >= 0 ? static_cast<int>(p_.skills[r.owner].nparams) : 0;
    for (uint32_t pc = r.begin; pc < r.end;) {
      const OpCode op = *DecodeOp(p_.code[pc]);
      const uint32_t a = pc + 1 < r.end ? p_.code[pc + 1] : 0;
      if (op == OpCode::LoadL && a >= static_cast<uint32_t>(nlocals)) {
        return fmt::format("{}: `LoadL` slot {} but {} parameters here", Where(r, pc), a, nlocals);
      }
      if (op == OpCode::CallSkill && p_.code[pc + 2] != p_.skills[a].nparams) {
        return fmt::format("{}: `CallSkill` passes {} arguments, skill {} takes {}", Where(r, pc),
                           p_.code[pc + 2], a, p_.skills[a].nparams);
      }
      pc += InstrWords(op);
    }
    if (auto e = CheckStack(r)) return e;
  }
  return std::nullopt;
}

}  // namespace

Result<Verified> Verify(const Program& program) {
  Verifier v(program);
  if (auto e = v.Run()) return Error{*e};
  return Verified{};
}

}  // namespace ilmr
