// A tiny assembler for VM tests: builds Programs by hand in the shape the
// lowering produces (bytecode/README.md): one contiguous code range per
// block, nested blocks forked by their parent, if = guard loop (PollF) then
// body, while = cond, JmpF out, Fork body, Join, Jmp back. Each block is
// assembled into its own buffer with block-local jump targets; Finish()
// lays the blocks out one after another and relocates the jumps.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bytecode/program.h"

namespace ilmr::test {

class Asm {
 public:
  using Emitter = std::function<void(Asm&, uint32_t)>;
  static constexpr uint32_t kNone = UINT32_MAX;

  Asm() {
    p_.files.push_back("test.ilmr");
    main_ = NewBlock(BlockKind::Main, "main", 1);
    p_.main_block = main_;
  }
  uint32_t Main() const { return main_; }

  uint32_t Var(const std::string& name) {
    for (uint32_t i = 0; i < p_.variables.size(); ++i)
      if (p_.variables[i] == name) return i;
    p_.variables.push_back(name);
    return static_cast<uint32_t>(p_.variables.size() - 1);
  }
  uint32_t K(double v) {
    p_.constants.push_back(v);
    return static_cast<uint32_t>(p_.constants.size() - 1);
  }
  uint32_t Str(const std::string& s) {
    for (uint32_t i = 0; i < p_.strings.size(); ++i)
      if (p_.strings[i] == s) return i;
    p_.strings.push_back(s);
    return static_cast<uint32_t>(p_.strings.size() - 1);
  }

  uint32_t NewBlock(BlockKind kind, const std::string& label, uint32_t line, int32_t binding = -1,
                    bool priority = false) {
    BlockInfo b;
    b.kind = kind;
    b.label = Str(label);
    b.pos = {0, line, 1};
    b.binding = binding;
    b.priority = priority;
    p_.blocks.push_back(b);
    bufs_.emplace_back();
    return static_cast<uint32_t>(p_.blocks.size() - 1);
  }

  // ---- raw emission ----
  uint32_t Here(uint32_t b) const { return static_cast<uint32_t>(bufs_[b].code.size()); }
  Asm& Op(uint32_t b, OpCode op, std::vector<uint32_t> operands = {}) {
    bufs_[b].code.push_back(static_cast<uint32_t>(op));
    for (uint32_t w : operands) bufs_[b].code.push_back(w);
    return *this;
  }
  // A jump to a block-local target; returns the operand's position for Patch.
  uint32_t Jump(uint32_t b, OpCode op, uint32_t local_target) {
    bufs_[b].code.push_back(static_cast<uint32_t>(op));
    bufs_[b].relocs.push_back(Here(b));
    bufs_[b].code.push_back(local_target);
    return Here(b) - 1;
  }
  void Patch(uint32_t b, uint32_t operand_pos, uint32_t local_target) {
    bufs_[b].code[operand_pos] = local_target;
  }

  // ---- statements ----
  uint32_t Site(CommandId id, const std::string& binding, const std::string& text, uint32_t line,
                std::vector<SiteArg> args = {}) {
    CallSite s;
    s.command = id;
    s.binding = binding.empty() ? -1 : static_cast<int32_t>(Var(binding));
    s.text = Str(text);
    s.pos = {0, line, 1};
    s.args = std::move(args);
    p_.sites.push_back(std::move(s));
    return static_cast<uint32_t>(p_.sites.size() - 1);
  }
  Asm& Cmd(uint32_t b, CommandId id, uint32_t line, const std::string& binding = "",
           std::vector<SiteArg> args = {}, const std::string& text = "") {
    std::string t = text.empty() ? std::string(Spec(id).name) + "()" : text;
    return Op(b, OpCode::Start, {Site(id, binding, t, line, std::move(args))});
  }
  Asm& Init(uint32_t b, uint32_t line) {
    return Op(b, OpCode::StartWait, {Site(CommandId::Init, "", "init()", line)});
  }
  Asm& Assign(uint32_t b, const std::string& v, double value) {
    Op(b, OpCode::PushK, {K(value)});
    return Op(b, OpCode::StoreV, {Var(v)});
  }
  // v = v + delta
  Asm& AddTo(uint32_t b, const std::string& v, double delta) {
    Op(b, OpCode::LoadV, {Var(v), static_cast<uint32_t>(Field::Value)});
    Op(b, OpCode::PushK, {K(delta)});
    Op(b, OpCode::Add);
    return Op(b, OpCode::StoreV, {Var(v)});
  }
  Asm& WaitT(uint32_t b, double seconds) {
    Op(b, OpCode::PushK, {K(seconds)});
    return Op(b, OpCode::WaitTime);
  }
  Asm& WaitV(uint32_t b, const std::string& v) { return Op(b, OpCode::WaitVar, {Var(v)}); }
  Asm& End(uint32_t b) { return Op(b, OpCode::End); }
  Asm& Fork(uint32_t parent, uint32_t child) { return Op(parent, OpCode::Fork, {child}); }

  // Conditions: push 1 or 0.
  Emitter VarTrue(const std::string& v) {
    return [this, v](Asm& a, uint32_t b) {
      a.Op(b, OpCode::LoadV, {Var(v), static_cast<uint32_t>(Field::Status)});
    };
  }
  Emitter Compare(const std::string& v, OpCode cmp, double k, Field field = Field::Value) {
    return [this, v, cmp, k, field](Asm& a, uint32_t b) {
      a.Op(b, OpCode::LoadV, {Var(v), static_cast<uint32_t>(field)});
      a.Op(b, OpCode::PushK, {K(k)});
      a.Op(b, cmp);
    };
  }

  // `if(cond)`: forks an If block (L: cond; PollF L; Fork body; End) and
  // returns the body block: the caller emits its statements and End.
  uint32_t If(uint32_t parent, uint32_t line, const Emitter& cond) {
    uint32_t b = NewBlock(BlockKind::If, "if", line);
    uint32_t body = NewBlock(BlockKind::Plain, "body", line + 1);
    Fork(parent, b);
    uint32_t top = Here(b);
    cond(*this, b);
    Jump(b, OpCode::PollF, top);
    Fork(b, body);
    End(b);
    return body;
  }
  // `[v =] while(cond)`: forks a While block whose body is a Plain block
  // forked and joined per iteration; returns the body block (emit its
  // statements and End). The while block itself is complete.
  uint32_t While(uint32_t parent, uint32_t line, const Emitter& cond,
                 const std::string& binding = "") {
    int32_t v = binding.empty() ? -1 : static_cast<int32_t>(Var(binding));
    uint32_t w = NewBlock(BlockKind::While, "while", line, v);
    uint32_t body = NewBlock(BlockKind::Plain, "body", line + 1);
    if (v >= 0) Op(parent, OpCode::Reset, {static_cast<uint32_t>(v)});
    Fork(parent, w);
    uint32_t top = Here(w);
    cond(*this, w);
    uint32_t out = Jump(w, OpCode::JmpF, 0);
    Fork(w, body);
    Op(w, OpCode::Join);
    Jump(w, OpCode::Jmp, top);
    Patch(w, out, Here(w));
    if (v >= 0) Op(w, OpCode::SetDone, {static_cast<uint32_t>(v)});
    End(w);
    return body;
  }
  // A top-level block of the task (split by an empty line).
  uint32_t TopBlock(uint32_t line) {
    uint32_t b = NewBlock(BlockKind::Plain, "block", line);
    Fork(main_, b);
    return b;
  }
  uint32_t Skill(const std::string& name, uint32_t nparams, uint32_t line) {
    uint32_t b = NewBlock(BlockKind::Skill, name, line);
    p_.skills.push_back({Str(name), nparams, b});
    return b;
  }
  Asm& CallSkill(uint32_t b, uint32_t skill, std::vector<double> args,
                 const std::string& binding = "") {
    for (double a : args) Op(b, OpCode::PushK, {K(a)});
    uint32_t v = binding.empty() ? UINT32_MAX : Var(binding);
    return Op(b, OpCode::CallSkill, {skill, static_cast<uint32_t>(args.size()), v});
  }
  Asm& BreakName(uint32_t b, const std::string& name) {
    return Op(b, OpCode::BreakName, {Str(name)});
  }
  // An argument expression (ends with Ret): returns its code offset once
  // Finish() has laid it out, through `ExprArg`.
  SiteArg ExprArg(uint8_t param, const Emitter& e) {
    uint32_t b = NewBlock(BlockKind::Plain, "expr", 0);
    e(*this, b);
    Op(b, OpCode::Ret);
    expr_blocks_.push_back(b);
    SiteArg a;
    a.kind = SiteArg::Kind::Expr;
    a.param = param;
    a.index = b;  // block index until Finish() turns it into a code offset
    pending_expr_args_.push_back(static_cast<uint32_t>(p_.sites.size()));
    return a;
  }
  static SiteArg Num(uint8_t param, double v) {
    SiteArg a;
    a.kind = SiteArg::Kind::Const;
    a.param = param;
    a.number = v;
    return a;
  }
  SiteArg VarArg(uint8_t param, const std::string& v) {
    SiteArg a;
    a.kind = SiteArg::Kind::Variable;
    a.param = param;
    a.index = Var(v);
    return a;
  }
  SiteArg WordArg(uint8_t param, const std::string& w) {
    SiteArg a;
    a.kind = SiteArg::Kind::Word;
    a.param = param;
    a.index = Str(w);
    return a;
  }

  Program Finish() {
    if (bufs_[main_].code.empty() || bufs_[main_].code.back() != static_cast<uint32_t>(OpCode::End))
      End(main_);
    for (uint32_t b = 0; b < bufs_.size(); ++b) {
      uint32_t base = static_cast<uint32_t>(p_.code.size());
      p_.blocks[b].entry = base;
      for (uint32_t r : bufs_[b].relocs) bufs_[b].code[r] += base;
      p_.code.insert(p_.code.end(), bufs_[b].code.begin(), bufs_[b].code.end());
    }
    for (auto& s : p_.sites)
      for (auto& a : s.args)
        if (a.kind == SiteArg::Kind::Expr) a.index = p_.blocks[a.index].entry;
    return p_;
  }

 private:
  struct Buf {
    std::vector<uint32_t> code;
    std::vector<uint32_t> relocs;
  };
  Program p_;
  std::vector<Buf> bufs_;
  std::vector<uint32_t> expr_blocks_;
  std::vector<uint32_t> pending_expr_args_;
  uint32_t main_ = 0;
};

}  // namespace ilmr::test
