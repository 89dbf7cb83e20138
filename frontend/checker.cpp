// The static checker's entry point and statement walk: Check() splits the
// skill table into the task's unit and the library's, and the Checker walks
// each statement, resolving callees and names. Argument matching is in
// checker_args.cpp, the whole-unit checks in checker_unit.cpp.
#include "frontend/checker.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <set>

#include "frontend/checker_impl.h"
#include "frontend/parser.h"
#include "grammar/ascii.h"
#include "grammar/limits.h"

namespace ilmr {
namespace check {

std::string Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return std::string(s);
}

std::string Suggestion(std::string_view word, const std::vector<std::string_view>& candidates) {
  std::string hint = DidYouMean(word, candidates);
  size_t open = hint.find('`');
  size_t close = hint.rfind('`');
  if (open == std::string::npos || close <= open) return {};
  return hint.substr(open + 1, close - open - 1);
}

std::string BacktickList(const std::vector<std::string_view>& items, std::string_view last_sep) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += (i + 1 == items.size()) ? std::string(last_sep) : std::string(", ");
    out += fmt::format("`{}`", items[i]);
  }
  return out;
}

std::vector<std::string_view> Choices(const ParamSpec& p) {
  std::vector<std::string_view> out;
  std::string_view rest = p.choices;
  while (!rest.empty()) {
    size_t bar = rest.find('|');
    out.push_back(rest.substr(0, bar));
    if (bar == std::string_view::npos) break;
    rest.remove_prefix(bar + 1);
  }
  return out;
}

void CollectCalls(Level& level, const SkillTable& skills, std::vector<CallEdge>& out) {
  ForEachStmt(level, [&](Stmt& s, const Block&, size_t) {
    if (s.kind == StmtKind::Command && !FindCommand(s.callee)) {
      int k = skills.Find(s.callee);
      if (k >= 0) out.push_back({k, s.callee_range});
    } else if (s.kind == StmtKind::Assign && s.expr && s.expr->kind == ExprKind::Name) {
      int k = skills.Find(s.expr->name);
      if (k >= 0) out.push_back({k, s.expr->range});
    }
  });
}

Checker::Checker(SkillTable& skills, const RobotModel& model, const SourceManager& sm,
                 DiagnosticEngine& diags)
    : skills_(skills), model_(model), sm_(sm), diags_(diags) {}

void Checker::CheckUnit(const std::vector<UnitPart>& parts, CheckResult* result) {
  CollectAssigned(parts);
  for (const auto& part : parts) {
    skill_ = part.def;
    CheckLevel(*part.level);
  }
  skill_ = nullptr;
  CheckReads(result);
  CheckBreaks();
  CheckRecords();
  CheckUnused();
  if (result) result->variables = assigned_order_;
}

void Checker::CollectAssigned(const std::vector<UnitPart>& parts) {
  for (const auto& part : parts) {
    skill_ = part.def;
    auto add = [&](const std::string& name, SourceRange at) {
      if (name.empty() || IsParam(name)) return;
      if (!assigned_.insert(name).second) return;
      assigned_order_.push_back(name);
      // The variable table has limits::kMaxVariables slots; the first name
      // past them is the error (the verifier would refuse the program).
      if (assigned_order_.size() == limits::kMaxVariables + 1) {
        diags_.Emit(DiagId::CheckTooManyVariables, at, name, limits::kMaxVariables);
      }
    };
    ForEachStmt(*part.level, [&](Stmt& s, const Block&, size_t) {
      add(s.binding, s.binding_range);
      if (s.kind == StmtKind::Assign && !s.binding.empty() && !IsParam(s.binding)) {
        bool skill_call =
            s.expr && s.expr->kind == ExprKind::Name && skills_.Find(s.expr->name) >= 0;
        if (!skill_call) plain_assigns_.push_back({s.binding, s.binding_range});
      }
      // savepos(name[, device]) defines `name` as a pose variable.
      if (s.kind == StmtKind::Command && FindCommand(s.callee) == CommandId::SavePos &&
          !s.args.empty() && s.args[0].key.empty() && s.args[0].value &&
          s.args[0].value->kind == ExprKind::Name) {
        add(s.args[0].value->name, s.args[0].value->range);
      }
    });
  }
  skill_ = nullptr;
}

void Checker::CheckBody(const Stmt& s) {
  if (!s.body) return;
  const Stmt* outer = owner_;
  owner_ = &s;
  CheckLevel(*s.body);
  owner_ = outer;
}

namespace {

// The variables an expression reads, in order of first appearance.
void NamesRead(const Expr* e, std::vector<std::string>& out) {
  if (e == nullptr) return;
  if ((e->kind == ExprKind::Name || e->kind == ExprKind::Field) &&
      std::find(out.begin(), out.end(), e->name) == out.end())
    out.push_back(e->name);
  NamesRead(e->lhs.get(), out);
  NamesRead(e->rhs.get(), out);
}

}  // namespace

// A loop body that starts a command (a movement, a sensor, a skill, `wait`)
// yields while that runs; one that only assigns, tests and breaks runs at
// the instruction budget every tick (docs/LANGUAGE.md, "while"). That is a
// computation when the body changes what the condition reads (`i = i + 1`),
// and otherwise a spin: it ends only when another block changes the
// condition, or never. Said at the `while`, as a warning (the run-time
// budget and runaway limit still bound it).
void Checker::CheckBusyLoop(Stmt& s) {
  if (!s.expr) return;
  bool starts = false, breaks = false;
  std::vector<std::string> changed;
  Level empty;
  ForEachStmt(s.body ? *s.body : empty, [&](Stmt& b, const Block&, size_t) {
    if (b.kind == StmtKind::Command) {
      const auto id = FindCommand(b.callee);
      // An unknown callee has its own error; break, stop, cont and clear end at once.
      if (!id || !Spec(*id).ends_at_once) starts = true;
      if (id == CommandId::Break) breaks = true;
    }
    if (!b.binding.empty()) changed.push_back(b.binding);
  });
  if (starts) return;
  const std::optional<double> folded = Fold(s.expr.get());  // a constant condition
  if (folded && *folded == 0) return;                       // never entered
  std::vector<std::string> read;
  NamesRead(s.expr.get(), read);
  std::erase_if(read, [&](const std::string& n) { return !IsKnownVariable(n); });
  for (const std::string& n : read) {
    if (std::find(changed.begin(), changed.end(), n) != changed.end()) return;
  }
  if (read.empty() && !folded) return;  // names the checker already reported
  const SourceRange at = SourceRange::Join(s.opener_range, s.expr->range);
  if (read.empty()) {
    diags_.Emit(DiagId::CheckBusyLoop, at, "its condition cannot change",
                breaks ? "; only a `break` in it ends it" : "; it never ends");
    return;
  }
  std::vector<std::string_view> names(read.begin(), read.end());
  diags_.Emit(
      DiagId::CheckBusyLoop, at,
      fmt::format("does not change {}, which its condition reads", BacktickList(names, " or ")),
      " until another block changes it; `wait` or an `if` guard waits without spinning");
}

void Checker::CheckLevel(Level& level) {
  for (auto& block : level.blocks) {
    for (size_t i = 0; i < block.stmts.size(); ++i) {
      CheckStmt(block.stmts[i], i);
      if (i + 1 < block.stmts.size() && IsBareBreak(block.stmts[i])) {
        diags_.Emit(DiagId::CheckUnreachableAfterBreak, block.stmts[i + 1].range);
      }
    }
  }
}

// `break` alone is the protective stop: it ends every command and block.
bool Checker::IsBareBreak(const Stmt& s) {
  return s.kind == StmtKind::Command && s.args.empty() && s.binding.empty() &&
         FindCommand(s.callee) == CommandId::Break;
}

void Checker::CheckStmt(Stmt& s, size_t index) {
  switch (s.kind) {
    case StmtKind::Command:
      CheckCommand(s);
      break;
    case StmtKind::Assign:
      CheckAssign(s);
      break;
    case StmtKind::If:
    case StmtKind::While:
      CheckExpr(s.expr.get());
      if (s.expr) {
        stmt_texts_.push_back(
            AsciiLower(sm_.Text(SourceRange::Join(s.opener_range, s.expr->range))));
      }
      CheckBody(s);
      if (s.kind == StmtKind::While) CheckBusyLoop(s);
      break;
    case StmtKind::Check:
      CheckBody(s);
      break;
    case StmtKind::Priority:
      if (index != 0) {
        auto& d = diags_.Emit(DiagId::CheckPriorityNotFirst, s.range);
        if (owner_ && owner_->opener_range.Valid()) {
          std::string opener = AsciiLower(sm_.Text(owner_->opener_range));
          d.notes.push_back(
              {owner_->opener_range,
               fmt::format(fmt::runtime(Info(DiagId::CheckNoteOpenedHere).tmpl), opener)});
        }
      }
      break;
    case StmtKind::Error:
      break;
  }
}

void Checker::CheckCommand(Stmt& s) {
  if (s.callee.empty()) return;
  if (auto id = FindCommand(s.callee)) {
    const CommandSpec& spec = Spec(*id);
    if (*id != CommandId::Break) stmt_texts_.push_back(AsciiLower(sm_.Text(s.range)));
    if (spec.statement) {
      diags_.Emit(DiagId::CheckNoMatchingForm, s.callee_range, spec.name,
                  fmt::format("`{}`", spec.forms[0].syntax));
      return;
    }
    s.target = CallTarget::Command;
    s.command = *id;
    MatchCommandArgs(s, spec);
    if (!s.binding.empty() && spec.ends_at_once) {
      diags_.Emit(DiagId::CheckNotBindable, s.binding_range, spec.name);
    }
    return;
  }
  stmt_texts_.push_back(AsciiLower(sm_.Text(s.range)));
  int k = skills_.Find(s.callee);
  if (k >= 0) {
    CheckSkillCall(s, k);
    return;
  }
  CheckUnknownCallee(s);
}

void Checker::CheckUnknownCallee(const Stmt& s) {
  std::vector<std::string_view> names;
  for (const auto& c : Catalog()) {
    if (!c.statement) names.push_back(c.name);
  }
  for (auto n : skills_.Names()) names.push_back(n);
  std::string hint = DidYouMean(s.callee, names);
  auto& d = diags_.Emit(DiagId::CheckUnknownCommand, s.callee_range, s.callee, hint);
  std::string fix = Suggestion(s.callee, names);
  if (!fix.empty()) d.fixit = FixIt{s.callee_range, fix};
}

void Checker::CheckSkillCall(Stmt& s, int skill) {
  s.target = CallTarget::Skill;
  s.skill = skill;
  const SkillDef& def = skills_.At(skill);
  if (s.args.size() != def.params.size()) {
    auto& d = diags_.Emit(DiagId::CheckSkillArgCount, s.callee_range, def.name, def.params.size(),
                          s.args.size());
    d.notes.push_back(
        {def.name_range,
         fmt::format(fmt::runtime(Info(DiagId::CheckNoteDefinedHere).tmpl), def.name)});
  }
  for (size_t i = 0; i < s.args.size(); ++i) {
    Arg& a = s.args[i];
    a.param = static_cast<int>(i);
    if (!a.key.empty()) {
      a.param = -1;
      for (size_t j = 0; j < def.params.size(); ++j) {
        if (def.params[j].name == a.key) a.param = static_cast<int>(j);
      }
      if (a.param < 0) {
        std::vector<std::string_view> names;
        for (const auto& p : def.params) names.push_back(p.name);
        diags_.Emit(DiagId::CheckUnknownNamedArg, a.key_range, a.key, def.name,
                    names.empty() ? std::string("none") : BacktickList(names, " or "));
      }
    }
    if (!a.value) {
      diags_.Emit(DiagId::CheckArgKind, a.range, i + 1, def.name, "a number or a variable",
                  ArgText(a));
      continue;
    }
    if (a.value->kind == ExprKind::Name &&
        (IsKnownVariable(a.value->name) || !ModelConstant(model_, a.value->name))) {
      a.role = ArgRole::Variable;
      a.word = a.value->name;
      ReadName(a.word, a.value->range, ReadKind::Whole);
      continue;
    }
    a.role = ArgRole::Number;
    CheckExpr(a.value.get());
    if (auto v = Fold(a.value.get())) {
      a.is_const = true;
      a.const_value = *v;
    }
  }
}

void Checker::CheckAssign(Stmt& s) {
  if (s.expr && s.expr->kind == ExprKind::Name) {
    int k = skills_.Find(s.expr->name);
    if (k >= 0) {
      s.target = CallTarget::Skill;
      s.skill = k;
      s.assign_is_skill_call = true;
      const SkillDef& def = skills_.At(k);
      if (!def.params.empty()) {
        diags_.Emit(DiagId::CheckSkillArgCount, s.expr->range, def.name, def.params.size(), 0);
      }
      return;
    }
    ReadName(s.expr->name, s.expr->range, ReadKind::AssignValue);
    return;
  }
  CheckExpr(s.expr.get());
}

void Checker::CheckExpr(const Expr* e) {
  if (e == nullptr) return;
  switch (e->kind) {
    case ExprKind::Number:
    case ExprKind::Error:
      break;
    case ExprKind::Name:
      ReadName(e->name, e->range, ReadKind::Value);
      break;
    case ExprKind::Field:
      CheckField(*e);
      ReadName(e->name, e->range, ReadKind::Whole);
      break;
    case ExprKind::Unary:
      CheckExpr(e->lhs.get());
      break;
    case ExprKind::Binary:
      CheckExpr(e->lhs.get());
      CheckExpr(e->rhs.get());
      if (e->op == BinOp::Div) {
        auto divisor = Fold(e->rhs.get());
        if (divisor && *divisor == 0) diags_.Emit(DiagId::CheckDivisionByZero, e->rhs->range);
      }
      // Finite operands, infinite result: reported once, where it happens.
      if (auto v = Fold(e); v && !std::isfinite(*v)) {
        auto a = Fold(e->lhs.get()), b = Fold(e->rhs.get());
        if (a && b && std::isfinite(*a) && std::isfinite(*b))
          diags_.Emit(DiagId::CheckConstantOverflow, e->range);
      }
      break;
  }
}

void Checker::CheckField(const Expr& e) {
  auto fields = VariableFields();
  if (std::find(fields.begin(), fields.end(), e.field) != fields.end()) return;
  std::vector<std::string_view> names(fields.begin(), fields.end());
  diags_.Emit(DiagId::CheckUnknownField, e.range, e.field, BacktickList(names, " and "));
}

void Checker::ReadName(const std::string& name, SourceRange range, ReadKind kind) {
  if (name.empty()) return;
  mentioned_.insert(name);
  if (IsParam(name)) return;
  reads_.push_back({name, range, kind});
}

bool Checker::IsParam(std::string_view name) const {
  if (skill_ == nullptr) return false;
  for (const auto& p : skill_->params) {
    if (p.name == name) return true;
  }
  return false;
}

bool Checker::IsKnownVariable(std::string_view name) const {
  return IsParam(name) || assigned_.count(std::string(name)) > 0;
}

std::optional<double> Checker::Fold(const Expr* e) const {
  if (e == nullptr) return std::nullopt;
  switch (e->kind) {
    case ExprKind::Number:
      return e->number;
    case ExprKind::Name:
      if (IsKnownVariable(e->name)) return std::nullopt;
      return ModelConstant(model_, e->name);
    case ExprKind::Unary: {
      auto v = Fold(e->lhs.get());
      if (!v) return std::nullopt;
      return -*v;
    }
    case ExprKind::Binary: {
      auto a = Fold(e->lhs.get());
      auto b = Fold(e->rhs.get());
      if (!a || !b) return std::nullopt;
      switch (e->op) {
        case BinOp::Add:
          return *a + *b;
        case BinOp::Sub:
          return *a - *b;
        case BinOp::Mul:
          return *a * *b;
        case BinOp::Div:
          if (*b == 0) return std::nullopt;
          return *a / *b;
        // Comparisons of constants are 1 or 0, as the VM computes them.
        case BinOp::Lt:
          return *a < *b ? 1.0 : 0.0;
        case BinOp::Le:
          return *a <= *b ? 1.0 : 0.0;
        case BinOp::Gt:
          return *a > *b ? 1.0 : 0.0;
        case BinOp::Ge:
          return *a >= *b ? 1.0 : 0.0;
        case BinOp::Eq:
          return *a == *b ? 1.0 : 0.0;
        case BinOp::Ne:
          return *a != *b ? 1.0 : 0.0;
      }
      return std::nullopt;
    }
    default:
      return std::nullopt;
  }
}

// The unit of the task: its main level, its own skills and every library
// skill they reach.
std::vector<bool> Reachable(const SkillTable& skills, const std::vector<CallEdge>& roots,
                            const std::vector<std::vector<CallEdge>>& edges) {
  std::vector<bool> seen(skills.size(), false);
  std::vector<int> stack;
  for (const auto& e : roots) stack.push_back(e.callee);
  while (!stack.empty()) {
    int k = stack.back();
    stack.pop_back();
    if (seen[static_cast<size_t>(k)]) continue;
    seen[static_cast<size_t>(k)] = true;
    for (const auto& e : edges[static_cast<size_t>(k)]) stack.push_back(e.callee);
  }
  return seen;
}

// Skills reachable from `roots`, callees before their callers.
std::vector<int> PostOrder(const std::vector<CallEdge>& roots,
                           const std::vector<std::vector<CallEdge>>& edges) {
  std::vector<int> out;
  std::vector<bool> seen(edges.size(), false);
  std::function<void(int)> visit = [&](int k) {
    if (seen[static_cast<size_t>(k)]) return;
    seen[static_cast<size_t>(k)] = true;
    for (const auto& e : edges[static_cast<size_t>(k)]) visit(e.callee);
    out.push_back(k);
  };
  for (const auto& r : roots) visit(r.callee);
  return out;
}

// Skill calls nest at run time as deep as the longest call chain from the
// task's main level; past limits::kMaxSkillDepth the VM would fail the task,
// so the checker says so first, at the call in the task that starts the
// chain. Needs the call graph free of cycles (CheckRecursion found none).
void CheckSkillDepth(const SkillTable& skills, const std::vector<CallEdge>& main_roots,
                     const std::vector<std::vector<CallEdge>>& edges, const CheckResult& result,
                     DiagnosticEngine& diags) {
  std::vector<size_t> depth(edges.size(), 0);
  for (int k : result.skills_used) {  // callees before their callers
    size_t d = 0;
    for (const CallEdge& e : edges[static_cast<size_t>(k)])
      d = std::max(d, depth[static_cast<size_t>(e.callee)]);
    depth[static_cast<size_t>(k)] = d + 1;
  }
  std::set<int> reported;
  for (const CallEdge& r : main_roots) {
    const size_t d = depth[static_cast<size_t>(r.callee)];
    if (d <= static_cast<size_t>(limits::kMaxSkillDepth) || !reported.insert(r.callee).second)
      continue;
    diags.Emit(DiagId::CheckSkillTooDeep, r.range, skills.At(r.callee).name, d,
               limits::kMaxSkillDepth);
  }
}

}  // namespace check

std::optional<double> ModelConstant(const RobotModel& model, std::string_view name) {
  std::string key = AsciiLower(name);
  if (auto v = model.FindIdentifier(key)) return v;
  if (auto v = model.FindParameter(key)) return v;
  for (const auto& [pname, value] : model.parameters) {
    std::string bare;
    for (char c : pname) {
      if (c != '_') bare += c;
    }
    if (bare == key) return value;
  }
  if (key == "lowbattery") return model.low_battery;
  return std::nullopt;
}

CheckResult Check(Ast& task, SkillTable& skills, const RobotModel& model, const SourceManager& sm,
                  DiagnosticEngine& diags) {
  using namespace check;
  CheckResult result;
  std::vector<SkillDef*> own;
  for (auto& def : task.skills) {
    int k = skills.Add(&def, sm, diags);
    if (k >= 0) result.task_skills.push_back(k);
    own.push_back(&def);
  }
  std::vector<std::vector<CallEdge>> edges(skills.size());
  for (size_t k = 0; k < skills.size(); ++k) {
    CollectCalls(skills.MutableAt(static_cast<int>(k)).body, skills, edges[k]);
  }
  std::vector<CallEdge> roots;
  CollectCalls(task.main, skills, roots);
  for (int k : result.task_skills) roots.push_back({k, {}});
  std::vector<bool> in_task = Reachable(skills, roots, edges);
  std::vector<CallEdge> main_roots;
  CollectCalls(task.main, skills, main_roots);
  result.skills_used = PostOrder(main_roots, edges);

  std::vector<UnitPart> task_unit{{&task.main, nullptr}};
  for (SkillDef* def : own) task_unit.push_back({&def->body, def});
  for (size_t k = 0; k < skills.size(); ++k) {
    SkillDef& def = skills.MutableAt(static_cast<int>(k));
    bool is_own = std::find(own.begin(), own.end(), &def) != own.end();
    if (!is_own && in_task[k]) task_unit.push_back({&def.body, &def});
  }
  Checker(skills, model, sm, diags).CheckUnit(task_unit, &result);
  std::vector<bool> relevant = in_task;
  const size_t errors = diags.ErrorCount();
  CheckRecursion(skills, edges, relevant, diags);
  if (diags.ErrorCount() == errors) CheckSkillDepth(skills, main_roots, edges, result, diags);
  return result;
}

void CheckLibrary(SkillTable& skills, const RobotModel& model, const SourceManager& sm,
                  DiagnosticEngine& diags) {
  using namespace check;
  std::vector<std::vector<CallEdge>> edges(skills.size());
  std::vector<UnitPart> unit;
  for (size_t k = 0; k < skills.size(); ++k) {
    SkillDef& def = skills.MutableAt(static_cast<int>(k));
    CollectCalls(def.body, skills, edges[k]);
    unit.push_back({&def.body, &def});
  }
  Checker(skills, model, sm, diags).CheckUnit(unit, nullptr);
  CheckRecursion(skills, edges, std::vector<bool>(skills.size(), true), diags);
}

}  // namespace ilmr
