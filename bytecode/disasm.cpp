// The disassembler (see disasm.h). Every index is range-checked before use,
// so it also prints programs the verifier would reject.
#include "bytecode/disasm.h"

#include <fmt/format.h>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace ilmr {
namespace {

// The spelling of field code `f`, or "?" (a malformed program's operand).
std::string_view FieldSpelling(uint32_t f) {
  const FieldInfo* row = FieldRow(f);
  return row ? row->name : "?";
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c >= 0x7f) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

class Disassembler {
 public:
  explicit Disassembler(const Program& p) : p_(p) {}
  std::string Run();

 private:
  std::string Str(uint32_t i) const {
    return i < p_.strings.size() ? p_.strings[i] : fmt::format("?{}", i);
  }
  std::string Var(uint32_t i) const {
    return i < p_.variables.size() ? p_.variables[i] : fmt::format("?v{}", i);
  }
  std::string Pos(const SourcePos& pos) const {
    if (p_.files.size() > 1) return fmt::format("@f{}:{}:{}", pos.file, pos.line, pos.col);
    return fmt::format("@{}:{}", pos.line, pos.col);
  }
  std::string Arg(const CallSite& site, const SiteArg& a) const;
  std::string Site(uint32_t s) const;
  std::string Operand(OpCode op, char kind, uint32_t v, const uint32_t* words) const;
  void Tables();
  void Code();

  const Program& p_;
  std::string out_;
  std::map<uint32_t, std::string> headers_;  // region start -> heading
  std::map<uint32_t, uint32_t> labels_;      // jump target -> label number
};

std::string Disassembler::Arg(const CallSite& site, const SiteArg& a) const {
  std::string key;
  if (site.command < CommandId::kCount) {
    const CommandSpec& spec = Spec(site.command);
    if (site.form < spec.forms.size() && a.param < spec.forms[site.form].params.size()) {
      const ParamSpec& ps = spec.forms[site.form].params[a.param];
      if (!ps.key.empty()) key = fmt::format("{}=", ps.key);
    }
  }
  switch (a.kind) {
    case SiteArg::Kind::Const:
      if (a.word != kNone) return fmt::format("{}{}({})", key, Str(a.word), a.number);
      return fmt::format("{}{}", key, a.number);
    case SiteArg::Kind::Expr:
      return fmt::format("{}<expr {}>", key, a.index);
    case SiteArg::Kind::Variable:
      return key + Var(a.index);
    case SiteArg::Kind::Local:
      return fmt::format("{}$param{}", key, a.index);
    case SiteArg::Kind::Word:
      return key + Quote(Str(a.index));
    case SiteArg::Kind::Device:
      return fmt::format("{}device {}#{}", key, a.word == kNone ? "?" : Str(a.word), a.index);
  }
  return key + "?";
}

std::string Disassembler::Site(uint32_t s) const {
  if (s >= p_.sites.size()) return fmt::format("?s{}", s);
  const CallSite& site = p_.sites[s];
  std::string name = site.command < CommandId::kCount ? std::string(Spec(site.command).name) : "?";
  std::string args;
  for (const SiteArg& a : site.args) args += (args.empty() ? "" : ", ") + Arg(site, a);
  std::string bind = site.binding >= 0 ? fmt::format(" -> {}", Var(uint32_t(site.binding))) : "";
  return fmt::format("s{} {}({}) {}{}", s, name, args, Pos(site.pos), bind);
}

std::string Disassembler::Operand(OpCode op, char kind, uint32_t v, const uint32_t* words) const {
  switch (kind) {
    case 'K':
      return v < p_.constants.size() ? fmt::format("{}", p_.constants[v]) : fmt::format("?k{}", v);
    case 'V':
      if (op == OpCode::CallSkill && v == kNone) return "-";
      if (op == OpCode::LoadV) return fmt::format("{}.{}", Var(v), FieldSpelling(words[1]));
      return Var(v);
    case 'F':
      return "";  // printed with its LoadV variable
    case 'S':
      return Site(v);
    case 'L':
      return fmt::format("$param{}", v);
    case 'B':
      return fmt::format("b{}", v);
    case 'J': {
      auto it = labels_.find(v);
      return it != labels_.end() ? fmt::format(".L{}", it->second) : fmt::format("?{}", v);
    }
    case 'T':
      return v < p_.strings.size() ? Quote(p_.strings[v]) : fmt::format("?t{}", v);
    case 'N':
      return fmt::format("{}", v);
    case 'P':
      return v < p_.skills.size() ? fmt::format("{}", Str(p_.skills[v].name))
                                  : fmt::format("?p{}", v);
  }
  return "?";
}

void Disassembler::Tables() {
  out_ += fmt::format("program model={:016x} main=b{}\n", p_.model_fingerprint, p_.main_block);
  out_ += "files\n";
  for (size_t i = 0; i < p_.files.size(); ++i) out_ += fmt::format("  f{} {}\n", i, p_.files[i]);
  out_ += "variables\n";
  for (size_t i = 0; i < p_.variables.size(); ++i)
    out_ += fmt::format("  v{} {}\n", i, p_.variables[i]);
  out_ += "skills\n";
  for (size_t i = 0; i < p_.skills.size(); ++i) {
    const SkillInfo& k = p_.skills[i];
    out_ += fmt::format("  p{} {} params={} block=b{}\n", i, Str(k.name), k.nparams, k.block);
  }
  out_ += "blocks\n";
  for (size_t i = 0; i < p_.blocks.size(); ++i) {
    const BlockInfo& b = p_.blocks[i];
    std::string extra;
    if (b.binding >= 0) extra += " bind=" + Var(uint32_t(b.binding));
    if (b.priority) extra += " priority";
    if (b.next != kNone) extra += fmt::format(" next=b{}", b.next);
    out_ += fmt::format("  b{} {} {} {} entry={}{}\n", i, BlockKindName(b.kind),
                        Quote(Str(b.label)), Pos(b.pos), b.entry, extra);
  }
}

void Disassembler::Code() {
  for (size_t i = 0; i < p_.blocks.size(); ++i) {
    headers_[p_.blocks[i].entry] += fmt::format("b{} ({}):", i, BlockKindName(p_.blocks[i].kind));
  }
  for (size_t s = 0; s < p_.sites.size(); ++s) {
    for (size_t a = 0; a < p_.sites[s].args.size(); ++a) {
      if (p_.sites[s].args[a].kind == SiteArg::Kind::Expr) {
        headers_[p_.sites[s].args[a].index] +=
            fmt::format("expr {} (s{} arg {}):", p_.sites[s].args[a].index, s, a);
      }
    }
  }
  // Pass 1 finds jump targets; pass 2 prints.
  std::set<uint32_t> targets;
  const auto size = static_cast<uint32_t>(p_.code.size());
  for (uint32_t pc = 0; pc < size;) {
    auto op = DecodeOp(p_.code[pc]);
    if (!op || pc + InstrWords(*op) > size) break;
    const char* ops = Info(*op).operands;
    for (uint32_t k = 0; ops[k] != '\0'; ++k) {
      if (ops[k] == 'J') targets.insert(p_.code[pc + 1 + k]);
    }
    pc += InstrWords(*op);
  }
  for (uint32_t t : targets) labels_.emplace(t, static_cast<uint32_t>(labels_.size()));
  out_ += "code\n";
  for (uint32_t pc = 0; pc < size;) {
    if (auto h = headers_.find(pc); h != headers_.end()) out_ += h->second + "\n";
    if (auto l = labels_.find(pc); l != labels_.end()) out_ += fmt::format(".L{}:\n", l->second);
    auto op = DecodeOp(p_.code[pc]);
    if (!op || pc + InstrWords(*op) > size) {
      out_ += fmt::format("  {:5}  .word {}\n", pc, p_.code[pc]);
      ++pc;
      continue;
    }
    std::string operands;
    const char* ops = Info(*op).operands;
    for (uint32_t k = 0; ops[k] != '\0'; ++k) {
      std::string o = Operand(*op, ops[k], p_.code[pc + 1 + k], &p_.code[pc + 1 + k]);
      if (!o.empty()) operands += (operands.empty() ? "" : " ") + o;
    }
    if (operands.empty()) {
      out_ += fmt::format("  {:5}  {}\n", pc, Info(*op).name);
    } else {
      out_ += fmt::format("  {:5}  {:<10}{}\n", pc, Info(*op).name, operands);
    }
    pc += InstrWords(*op);
  }
}

std::string Disassembler::Run() {
  Tables();
  Code();
  return out_;
}

}  // namespace

std::string Disassemble(const Program& program) {
  return Disassembler(program).Run();
}

}  // namespace ilmr
