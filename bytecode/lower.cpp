// The lowering (see lower.h and bytecode/README.md). A Lowerer appends to a
// Program: it allocates a block index when a Fork needs one, queues the
// block's body, and emits queued bodies one after another (breadth first),
// so every block is one contiguous code range; argument expressions are
// queued too and emitted after the blocks, each ending with Ret.
#include "bytecode/lower.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <deque>
#include <map>
#include <string>
#include <unordered_map>

#include "grammar/ascii.h"

namespace ilmr {
namespace {

OpCode BinaryOp(BinOp op) {
  switch (op) {
    case BinOp::Add:
      return OpCode::Add;
    case BinOp::Sub:
      return OpCode::Sub;
    case BinOp::Mul:
      return OpCode::Mul;
    case BinOp::Div:
      return OpCode::Div;
    case BinOp::Lt:
      return OpCode::Lt;
    case BinOp::Le:
      return OpCode::Le;
    case BinOp::Gt:
      return OpCode::Gt;
    case BinOp::Ge:
      return OpCode::Ge;
    case BinOp::Eq:
      return OpCode::Eq;
    case BinOp::Ne:
      return OpCode::Ne;
  }
  return OpCode::Add;
}

// What a name in an expression means where it stands.
struct NameRef {
  enum Kind { Local, Variable, Constant } kind;
  uint32_t index = 0;
  double value = 0;
};

class Lowerer {
 public:
  Lowerer(Program& p, LowerCache& cache, const SkillTable& skills, const CheckResult& check,
          const RobotModel& model, const SourceManager& sm);

  // Block bodies a Lowerer can queue.
  struct Work {
    enum What { Level, Plain, If, While, Forks } what;
    uint32_t block = 0;
    const ilmr::Level* level = nullptr;
    const ilmr::Block* stmts = nullptr;
    const Stmt* stmt = nullptr;
    const SkillDef* skill = nullptr;  // whose parameters are locals here
    std::vector<uint32_t> forks;
  };
  uint32_t NewBlock(BlockKind kind, std::string_view label, SourceRange where, int32_t binding);
  void Queue(Work w) { work_.push_back(std::move(w)); }
  // Emits every queued body, then every queued argument expression.
  void Drain();
  uint32_t QueuePlain(const Block& b, const SkillDef* skill);

 private:
  struct PendingExpr {
    uint32_t site;
    size_t arg;
    const Expr* expr;
    const SkillDef* skill;
  };
  void Emit(OpCode op) { p_.code.push_back(static_cast<uint32_t>(op)); }
  void Emit(OpCode op, uint32_t a) {
    Emit(op);
    p_.code.push_back(a);
  }
  void Emit(OpCode op, uint32_t a, uint32_t b) {
    Emit(op, a);
    p_.code.push_back(b);
  }
  void Emit(OpCode op, uint32_t a, uint32_t b, uint32_t c) {
    Emit(op, a, b);
    p_.code.push_back(c);
  }
  uint32_t Here() const { return static_cast<uint32_t>(p_.code.size()); }

  void EmitWork(const Work& w);
  // A line-table entry: the code from here on belongs to the statement at r.
  void MarkLine(SourceRange r);
  void MarkPos(SourcePos pos);
  void EmitForksOfLevel(const ilmr::Level& level, const SkillDef* skill);
  void EmitStmt(const Stmt& s, uint32_t block, const SkillDef* skill);
  void EmitCommand(const Stmt& s, const SkillDef* skill);
  void EmitSkillCall(const Stmt& s, const SkillDef* skill);
  void EmitIf(const Work& w);
  void EmitWhile(const Work& w);
  void EmitValue(const Expr& e, const SkillDef* skill);
  void EmitCond(const Expr& e, const SkillDef* skill);
  uint32_t MakeSite(const Stmt& s, const SkillDef* skill);
  SiteArg MakeArg(const Arg& a, uint32_t site, size_t index, const SkillDef* skill);

  NameRef Resolve(const std::string& name, const SkillDef* skill);
  uint32_t Var(const std::string& name);
  uint32_t Str(std::string_view s);
  uint32_t Const(double v);
  uint32_t Skill(int table_index);
  SourcePos Pos(SourceRange r);

  Program& p_;
  const SkillTable& skills_;
  const CheckResult& check_;
  const RobotModel& model_;
  const SourceManager& sm_;
  std::deque<Work> work_;
  std::vector<PendingExpr> exprs_;
  std::unordered_map<std::string, uint32_t>& vars_;
  std::unordered_map<std::string, uint32_t>& strs_;
  std::unordered_map<std::string, uint32_t>& files_;
  std::unordered_map<std::string, uint32_t>& skill_names_;
  std::unordered_map<uint64_t, uint32_t>& consts_;
};

// Brings the cache's maps up to the Program's pools (entries appended since).
void Sync(const Program& p, LowerCache& c) {
  for (; c.synced_variables < p.variables.size(); ++c.synced_variables) {
    c.variables.emplace(p.variables[c.synced_variables], c.synced_variables);
  }
  for (; c.synced_strings < p.strings.size(); ++c.synced_strings) {
    c.strings.emplace(p.strings[c.synced_strings], c.synced_strings);
  }
  for (; c.synced_files < p.files.size(); ++c.synced_files) {
    c.files.emplace(p.files[c.synced_files], c.synced_files);
  }
  for (; c.synced_constants < p.constants.size(); ++c.synced_constants) {
    c.constants.emplace(std::bit_cast<uint64_t>(p.constants[c.synced_constants]),
                        c.synced_constants);
  }
  for (; c.synced_skills < p.skills.size(); ++c.synced_skills) {
    c.skills.emplace(p.strings[p.skills[c.synced_skills].name], c.synced_skills);
  }
}

Lowerer::Lowerer(Program& p, LowerCache& cache, const SkillTable& skills, const CheckResult& check,
                 const RobotModel& model, const SourceManager& sm)
    : p_(p),
      skills_(skills),
      check_(check),
      model_(model),
      sm_(sm),
      vars_(cache.variables),
      strs_(cache.strings),
      files_(cache.files),
      skill_names_(cache.skills),
      consts_(cache.constants) {
  Sync(p, cache);
  for (const std::string& v : check.variables) Var(v);
}

uint32_t Lowerer::Var(const std::string& name) {
  auto [it, fresh] = vars_.emplace(name, static_cast<uint32_t>(p_.variables.size()));
  if (fresh) p_.variables.push_back(name);
  return it->second;
}

uint32_t Lowerer::Str(std::string_view s) {
  auto [it, fresh] = strs_.emplace(std::string(s), static_cast<uint32_t>(p_.strings.size()));
  if (fresh) p_.strings.emplace_back(s);
  return it->second;
}

uint32_t Lowerer::Const(double v) {
  auto [it, fresh] =
      consts_.emplace(std::bit_cast<uint64_t>(v), static_cast<uint32_t>(p_.constants.size()));
  if (fresh) p_.constants.push_back(v);
  return it->second;
}

SourcePos Lowerer::Pos(SourceRange r) {
  if (!r.Valid() || r.file >= sm_.FileCount()) {
    auto [it, fresh] = files_.emplace("<unknown>", static_cast<uint32_t>(p_.files.size()));
    if (fresh) p_.files.emplace_back("<unknown>");
    return {it->second, 0, 0};
  }
  const std::string& name = sm_.File(r.file).Name();
  auto [it, fresh] = files_.emplace(name, static_cast<uint32_t>(p_.files.size()));
  if (fresh) p_.files.push_back(name);
  LineCol lc = sm_.Begin(r);
  return {it->second, lc.line, lc.col};
}

uint32_t Lowerer::NewBlock(BlockKind kind, std::string_view label, SourceRange where,
                           int32_t binding) {
  BlockInfo b;
  b.kind = kind;
  b.label = Str(label);
  b.pos = Pos(where);
  b.binding = binding;
  p_.blocks.push_back(b);
  return static_cast<uint32_t>(p_.blocks.size() - 1);
}

uint32_t Lowerer::QueuePlain(const Block& b, const SkillDef* skill) {
  uint32_t idx = NewBlock(BlockKind::Plain, "block", b.range, -1);
  Queue({Work::Plain, idx, nullptr, &b, nullptr, skill, {}});
  return idx;
}

// A skill is lowered once: its Skill block forks the blocks of its body.
uint32_t Lowerer::Skill(int table_index) {
  const SkillDef& def = skills_.At(table_index);
  auto it = skill_names_.find(def.name);
  if (it != skill_names_.end()) return it->second;
  const uint32_t idx = static_cast<uint32_t>(p_.skills.size());
  skill_names_.emplace(def.name, idx);
  SkillInfo info;
  info.name = Str(def.name);
  info.nparams = static_cast<uint32_t>(def.params.size());
  info.block = NewBlock(BlockKind::Skill, def.name, def.name_range, -1);
  p_.skills.push_back(info);
  Queue({Work::Level, info.block, &def.body, nullptr, nullptr, &def, {}});
  return idx;
}

NameRef Lowerer::Resolve(const std::string& name, const SkillDef* skill) {
  if (skill != nullptr) {
    for (size_t i = 0; i < skill->params.size(); ++i) {
      if (skill->params[i].name == name) return {NameRef::Local, static_cast<uint32_t>(i), 0};
    }
  }
  if (auto it = vars_.find(name); it != vars_.end()) return {NameRef::Variable, it->second, 0};
  if (auto it = check_.constants.find(name); it != check_.constants.end()) {
    return {NameRef::Constant, 0, it->second};
  }
  if (auto v = ModelConstant(model_, name)) return {NameRef::Constant, 0, *v};
  return {NameRef::Variable, Var(name), 0};
}

void Lowerer::EmitValue(const Expr& e, const SkillDef* skill) {
  switch (e.kind) {
    case ExprKind::Number:
      Emit(OpCode::PushK, Const(e.number));
      return;
    case ExprKind::Name:
    case ExprKind::Field: {
      NameRef r = Resolve(e.name, skill);
      if (r.kind == NameRef::Local) return Emit(OpCode::LoadL, r.index);
      if (r.kind == NameRef::Constant) return Emit(OpCode::PushK, Const(r.value));
      Field f =
          e.kind == ExprKind::Field ? FieldByName(e.field).value_or(Field::Value) : Field::Value;
      return Emit(OpCode::LoadV, r.index, static_cast<uint32_t>(f));
    }
    case ExprKind::Unary:
      EmitValue(*e.lhs, skill);
      return Emit(OpCode::Neg);
    case ExprKind::Binary:
      EmitValue(*e.lhs, skill);
      EmitValue(*e.rhs, skill);
      return Emit(BinaryOp(e.op));
    case ExprKind::Error:
      Emit(OpCode::PushK, Const(0));
      return;
  }
}

// Conditions: a lone variable is true when its status is 1 and its command
// did not end broken or failed (`Ok=Turn(right)` then `If(Ok)`: a turn that
// failed must not look like one done; docs/LANGUAGE.md, "Expressions and
// conditions"): status · (ok < broken), with ok 0 (a value assigned, a
// forever search's reading) or 1 (done) counting as well. `a == b` on two
// variables is EqVar (poses within tolerance); everything else is a number.
void Lowerer::EmitCond(const Expr& e, const SkillDef* skill) {
  if (e.kind == ExprKind::Name) {
    NameRef r = Resolve(e.name, skill);
    if (r.kind != NameRef::Variable) return EmitValue(e, skill);
    Emit(OpCode::LoadV, r.index, uint32_t(Field::Status));
    Emit(OpCode::LoadV, r.index, uint32_t(Field::Ok));
    Emit(OpCode::PushK, Const(static_cast<double>(Outcome::Broken)));
    Emit(OpCode::Lt);
    return Emit(OpCode::Mul);
  }
  if (e.kind == ExprKind::Binary && (e.op == BinOp::Eq || e.op == BinOp::Ne) &&
      e.lhs->kind == ExprKind::Name && e.rhs->kind == ExprKind::Name) {
    NameRef a = Resolve(e.lhs->name, skill);
    NameRef b = Resolve(e.rhs->name, skill);
    if (a.kind == NameRef::Variable && b.kind == NameRef::Variable) {
      return Emit(e.op == BinOp::Eq ? OpCode::EqVar : OpCode::NeVar, a.index, b.index);
    }
  }
  EmitValue(e, skill);
}

SiteArg Lowerer::MakeArg(const Arg& a, uint32_t site, size_t index, const SkillDef* skill) {
  SiteArg out;
  out.param = static_cast<uint8_t>(std::max(a.param, 0));
  auto word = [&](std::string_view w) {
    out.kind = SiteArg::Kind::Word;
    out.index = Str(w);
  };
  switch (a.role) {
    case ArgRole::Number:
    case ArgRole::Unresolved:
      if (a.is_const) {
        out.kind = SiteArg::Kind::Const;
        out.number = a.const_value;
      } else if (a.value && a.value->kind == ExprKind::Number) {
        out.kind = SiteArg::Kind::Const;
        out.number = a.value->number;
      } else if (a.value && a.value->kind == ExprKind::Name &&
                 Resolve(a.value->name, skill).kind == NameRef::Local) {
        out.kind = SiteArg::Kind::Local;
        out.index = Resolve(a.value->name, skill).index;
      } else if (a.value) {
        out.kind = SiteArg::Kind::Expr;
        exprs_.push_back({site, index, a.value.get(), skill});
      } else {
        word(a.text);
      }
      break;
    case ArgRole::Variable: {
      const std::string& name = a.word.empty() && a.value ? a.value->name : a.word;
      NameRef r = Resolve(name, skill);
      out.kind = r.kind == NameRef::Local ? SiteArg::Kind::Local : SiteArg::Kind::Variable;
      out.index = r.kind == NameRef::Constant ? Var(name) : r.index;
      break;
    }
    case ArgRole::Identifier:
      out.kind = SiteArg::Kind::Const;
      out.number = a.const_value;
      out.word = Str(a.word);
      break;
    case ArgRole::Sensor:
      out.kind = SiteArg::Kind::Device;
      out.index = static_cast<uint32_t>(a.device_id);
      out.word = Str(a.word);
      break;
    case ArgRole::Keyword:
    case ArgRole::Object:
    case ArgRole::Name:
      word(a.word);
      break;
    case ArgRole::Text:
      word(a.text);
      break;
  }
  return out;
}

uint32_t Lowerer::MakeSite(const Stmt& s, const SkillDef* skill) {
  const uint32_t idx = static_cast<uint32_t>(p_.sites.size());
  CallSite site;
  site.command = s.command;
  site.form = static_cast<uint8_t>(std::max(s.form, 0));
  site.binding = s.binding.empty() ? -1 : static_cast<int32_t>(Var(s.binding));
  site.text = Str(AsciiLower(sm_.Text(s.range)));
  site.pos = Pos(s.range);
  p_.sites.push_back(std::move(site));
  std::vector<SiteArg> args;
  for (size_t i = 0; i < s.args.size(); ++i) args.push_back(MakeArg(s.args[i], idx, i, skill));
  p_.sites[idx].args = std::move(args);
  return idx;
}

void Lowerer::EmitSkillCall(const Stmt& s, const SkillDef* skill) {
  std::vector<const Arg*> args;
  for (const Arg& a : s.args) args.push_back(&a);
  std::stable_sort(args.begin(), args.end(),
                   [](const Arg* a, const Arg* b) { return a->param < b->param; });
  for (const Arg* a : args) {
    if (a->is_const) {
      Emit(OpCode::PushK, Const(a->const_value));
    } else if (a->value) {
      EmitValue(*a->value, skill);
    } else {
      Emit(OpCode::PushK, Const(0));
    }
  }
  const uint32_t bound = s.binding.empty() ? kNone : Var(s.binding);
  Emit(OpCode::CallSkill, Skill(s.skill), static_cast<uint32_t>(args.size()), bound);
}

void Lowerer::EmitCommand(const Stmt& s, const SkillDef* skill) {
  if (s.target == CallTarget::Skill) return EmitSkillCall(s, skill);
  const Arg* first = s.args.empty() ? nullptr : &s.args[0];
  switch (s.command) {
    case CommandId::Wait:
      if (first != nullptr && first->role == ArgRole::Variable) {
        return Emit(OpCode::WaitVar, Var(first->word.empty() ? first->value->name : first->word));
      }
      if (first == nullptr) {
        Emit(OpCode::PushK, Const(0));
      } else if (first->is_const) {
        Emit(OpCode::PushK, Const(first->const_value));
      } else {
        EmitValue(*first->value, skill);
      }
      return Emit(OpCode::WaitTime);
    case CommandId::Break:
      if (first == nullptr) return Emit(OpCode::Break);
      return Emit(OpCode::BreakName, Str(first->text.empty() ? first->word : first->text));
    case CommandId::Stop:
      return Emit(OpCode::Stop);
    case CommandId::Cont:
      return Emit(OpCode::Cont);
    case CommandId::Clear:
      return Emit(OpCode::Clear, Var(first == nullptr       ? std::string("?")
                                     : !first->word.empty() ? first->word
                                                            : first->value->name));
    default:
      break;
  }
  const uint32_t site = MakeSite(s, skill);
  Emit(Spec(s.command).blocks_cursor ? OpCode::StartWait : OpCode::Start, site);
}

void Lowerer::MarkLine(SourceRange r) {
  MarkPos(Pos(r));
}

void Lowerer::MarkPos(SourcePos pos) {
  if (!p_.lines.empty() && p_.lines.back().pos == pos) return;
  if (!p_.lines.empty() && p_.lines.back().pc == Here()) {
    p_.lines.back().pos = pos;
    return;
  }
  p_.lines.push_back({Here(), pos});
}

void Lowerer::EmitStmt(const Stmt& s, uint32_t block, const SkillDef* skill) {
  MarkLine(s.range);
  switch (s.kind) {
    case StmtKind::Command:
      return EmitCommand(s, skill);
    case StmtKind::Assign:
      if (s.assign_is_skill_call) {
        return Emit(OpCode::CallSkill, Skill(s.skill), 0, Var(s.binding));
      }
      EmitValue(*s.expr, skill);
      return Emit(OpCode::StoreV, Var(s.binding));
    case StmtKind::If: {
      uint32_t b = NewBlock(BlockKind::If, "if", s.range, -1);
      Queue({Work::If, b, nullptr, nullptr, &s, skill, {}});
      return Emit(OpCode::Fork, b);
    }
    case StmtKind::While: {
      int32_t bound = s.binding.empty() ? -1 : static_cast<int32_t>(Var(s.binding));
      uint32_t b = NewBlock(BlockKind::While, "while", s.range, bound);
      Queue({Work::While, b, nullptr, nullptr, &s, skill, {}});
      return Emit(OpCode::Fork, b);
    }
    case StmtKind::Priority:
      p_.blocks[block].priority = true;
      return Emit(OpCode::Priority);
    case StmtKind::Check:
    case StmtKind::Error:
      return;
  }
}

void Lowerer::EmitForksOfLevel(const ilmr::Level& level, const SkillDef* skill) {
  for (const Block& b : level.blocks) Emit(OpCode::Fork, QueuePlain(b, skill));
}

// if(cond) body endif:  L: <cond> PollF L; Fork body…; End
void Lowerer::EmitIf(const Work& w) {
  const uint32_t head = Here();
  EmitCond(*w.stmt->expr, w.skill);
  Emit(OpCode::PollF, head);
  if (w.stmt->body) EmitForksOfLevel(*w.stmt->body, w.skill);
  Emit(OpCode::End);
}

// A while body that only computes: every statement of every block is an
// assignment of an expression (or emits nothing: a check region, an error).
// No command (break, stop, clear and wait are commands too), no guard, no
// nested while, no skill call, no `priority`: nothing in it can wait, start
// anything, be ended by name or end a scope, so running it in the while's own
// fiber behaves as forking it (its blocks run one after another, in order,
// in the same pass) without a fiber per iteration.
bool InlineBody(const ilmr::Level& level) {
  for (const Block& b : level.blocks) {
    for (const Stmt& s : b.stmts) {
      switch (s.kind) {
        case StmtKind::Assign:
          if (s.assign_is_skill_call || s.expr == nullptr) return false;
          break;
        case StmtKind::Check:
        case StmtKind::Error:
          break;
        default:
          return false;
      }
    }
  }
  return true;
}

// [v =] while(cond) body endwhile:
//   Reset v; L: <cond> JmpF X; Fork body…; Join; Jmp L; X: SetDone v; End
// and, for a body that only computes (InlineBody), the body in place:
//   Reset v; L: <cond> JmpF X; body…; Jmp L; X: SetDone v; End
void Lowerer::EmitWhile(const Work& w) {
  const int32_t bound = p_.blocks[w.block].binding;
  if (bound >= 0) Emit(OpCode::Reset, static_cast<uint32_t>(bound));
  const uint32_t head = Here();
  EmitCond(*w.stmt->expr, w.skill);
  Emit(OpCode::JmpF, 0);
  const uint32_t patch = Here() - 1;
  if (w.stmt->body && InlineBody(*w.stmt->body)) {
    for (const Block& b : w.stmt->body->blocks) {
      for (const Stmt& s : b.stmts) EmitStmt(s, w.block, w.skill);
    }
    // The jump back is the condition's statement (a stall or error there
    // names the while, not the body's last line).
    MarkLine(w.stmt->range);
  } else {
    if (w.stmt->body) EmitForksOfLevel(*w.stmt->body, w.skill);
    Emit(OpCode::Join);
  }
  Emit(OpCode::Jmp, head);
  p_.code[patch] = Here();
  if (bound >= 0) Emit(OpCode::SetDone, static_cast<uint32_t>(bound));
  Emit(OpCode::End);
}

void Lowerer::EmitWork(const Work& w) {
  p_.blocks[w.block].entry = Here();
  // An if's or while's condition is its statement; other blocks start at
  // their first line.
  if (w.stmt != nullptr) {
    MarkLine(w.stmt->range);
  } else {
    MarkPos(p_.blocks[w.block].pos);
  }
  switch (w.what) {
    case Work::Level:
      EmitForksOfLevel(*w.level, w.skill);
      break;
    case Work::Plain:
      for (const Stmt& s : w.stmts->stmts) EmitStmt(s, w.block, w.skill);
      break;
    case Work::If:
      return EmitIf(w);
    case Work::While:
      return EmitWhile(w);
    case Work::Forks:
      for (uint32_t b : w.forks) Emit(OpCode::Fork, b);
      break;
  }
  Emit(OpCode::End);
}

void Lowerer::Drain() {
  while (!work_.empty()) {
    Work w = std::move(work_.front());
    work_.pop_front();
    EmitWork(w);
  }
  for (const PendingExpr& e : exprs_) {
    p_.sites[e.site].args[e.arg].index = Here();
    MarkPos(p_.sites[e.site].pos);
    EmitValue(*e.expr, e.skill);
    Emit(OpCode::Ret);
  }
  exprs_.clear();
}

// The end of a block's continuation chain.
uint32_t ChainTail(const Program& p, uint32_t b) {
  for (size_t steps = 0; p.blocks[b].next != kNone && steps < p.blocks.size(); ++steps) {
    b = p.blocks[b].next;
  }
  return b;
}

// The top-level block the main chain forked last, or kNone.
uint32_t CurrentTopBlock(const Program& p) {
  uint32_t current = kNone;
  uint32_t b = p.main_block;
  for (size_t steps = 0; b != kNone && steps <= p.blocks.size(); ++steps) {
    uint32_t end = static_cast<uint32_t>(p.code.size());
    for (const BlockInfo& other : p.blocks) {
      if (other.entry > p.blocks[b].entry && other.entry < end) end = other.entry;
    }
    for (uint32_t pc = p.blocks[b].entry; pc < end;) {
      auto op = DecodeOp(p.code[pc]);
      if (!op) break;
      if (*op == OpCode::Fork) current = p.code[pc + 1];
      if (*op == OpCode::End) break;
      pc += InstrWords(*op);
    }
    b = p.blocks[b].next;
  }
  return current;
}

}  // namespace

Program Lower(const Ast& task, const SkillTable& skills, const CheckResult& check,
              const RobotModel& model, const SourceManager& sm) {
  Program p;
  p.model_fingerprint = model.Fingerprint();
  LowerCache cache;
  Lowerer l(p, cache, skills, check, model, sm);
  SourceRange where{task.file, 0, 0};
  if (!task.main.blocks.empty()) where = task.main.blocks.front().range;
  p.main_block = l.NewBlock(BlockKind::Main, "main", where, -1);
  l.Queue({Lowerer::Work::Level, p.main_block, &task.main, nullptr, nullptr, nullptr, {}});
  l.Drain();
  return p;
}

AppendResult LowerAppend(Program& p, const Ast& fragment, const SkillTable& skills,
                         const CheckResult& check, const RobotModel& model, const SourceManager& sm,
                         AppendMode mode, LowerCache* cache) {
  LowerCache local;
  LowerCache& c = cache != nullptr ? *cache : local;
  if (!c.located) {
    c.current = CurrentTopBlock(p);
    c.current_tail = c.current == kNone ? kNone : ChainTail(p, c.current);
    c.main_tail = ChainTail(p, p.main_block);
    c.located = true;
  }
  AppendResult r;
  r.first_block = static_cast<uint32_t>(p.blocks.size());
  r.first_site = static_cast<uint32_t>(p.sites.size());
  r.first_code = static_cast<uint32_t>(p.code.size());
  Lowerer l(p, c, skills, check, model, sm);
  std::vector<uint32_t> fresh;
  for (size_t i = 0; i < fragment.main.blocks.size(); ++i) {
    const Block& b = fragment.main.blocks[i];
    const uint32_t idx = l.QueuePlain(b, nullptr);
    if (i == 0 && mode == AppendMode::JoinCurrent && c.current != kNone) {
      r.continued = ChainTail(p, c.current_tail);
      p.blocks[r.continued].next = idx;
      c.current_tail = idx;
    } else {
      fresh.push_back(idx);
    }
  }
  if (!fresh.empty()) {
    SourceRange where = fragment.main.blocks.back().range;
    uint32_t forker = l.NewBlock(BlockKind::Plain, "main", where, -1);
    l.Queue({Lowerer::Work::Forks, forker, nullptr, nullptr, nullptr, nullptr, fresh});
    r.main_continued = ChainTail(p, c.main_tail);
    p.blocks[r.main_continued].next = forker;
    c.main_tail = forker;
    c.current = c.current_tail = fresh.back();
  }
  l.Drain();
  Sync(p, c);
  return r;
}

}  // namespace ilmr
