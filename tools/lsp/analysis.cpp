// Parse, check and index one document (analysis.h).
#include "tools/lsp/analysis.h"

#include <algorithm>

#include "bytecode/compile.h"
#include "frontend/parser.h"

namespace ilmr::lsp {
namespace {

// Walks a checked tree and records every name in it.
class Indexer {
 public:
  Indexer(Analysis& a) : a_(a) {}

  void Run() {
    Level(a_.ast.main);
    for (const SkillDef& def : a_.ast.skills) {
      skill_ = &def;
      Add(OccKind::SkillDef, def.name_range, def.name, nullptr);
      for (const SkillParam& p : def.params) Add(OccKind::ParamDef, p.range, p.name, nullptr);
      Level(def.body);
    }
    skill_ = nullptr;
    std::stable_sort(
        a_.occurrences.begin(), a_.occurrences.end(),
        [](const Occurrence& x, const Occurrence& y) { return x.range.begin < y.range.begin; });
  }

 private:
  void Add(OccKind kind, SourceRange r, std::string_view name, const Stmt* s, int arg = -1) {
    if (!r.Valid() || r.file != a_.file || name.empty()) return;
    a_.occurrences.push_back({kind, r, std::string(name), s, arg, skill_});
  }

  void Level(const struct Level& level) {
    for (const Block& b : level.blocks) {
      for (const Stmt& s : b.stmts) Statement(s);
    }
  }

  bool IsParam(std::string_view name) const {
    if (!skill_) return false;
    for (const SkillParam& p : skill_->params) {
      if (p.name == name) return true;
    }
    return false;
  }

  OccKind ReadKind(std::string_view name) const {
    if (IsParam(name)) return OccKind::ParamRead;
    const auto& vars = a_.check.variables;
    if (std::find(vars.begin(), vars.end(), name) != vars.end()) return OccKind::VarRead;
    if (a_.check.constants.count(std::string(name))) return OccKind::Identifier;
    return OccKind::VarRead;
  }

  void Expr(const struct Expr* e, const Stmt& s, int arg) {
    if (!e) return;
    switch (e->kind) {
      case ExprKind::Name:
        Add(ReadKind(e->name), e->range, e->name, &s, arg);
        break;
      case ExprKind::Field: {
        SourceRange r{e->range.file, e->range.begin,
                      e->range.begin + static_cast<uint32_t>(e->name.size())};
        Add(ReadKind(e->name), r, e->name, &s, arg);
        break;
      }
      case ExprKind::Unary:
        Expr(e->lhs.get(), s, arg);
        break;
      case ExprKind::Binary:
        Expr(e->lhs.get(), s, arg);
        Expr(e->rhs.get(), s, arg);
        break;
      default:
        break;
    }
  }

  void Binding(const Stmt& s) {
    if (s.binding.empty()) return;
    Add(IsParam(s.binding) ? OccKind::ParamRead : OccKind::VarDef, s.binding_range, s.binding, &s);
  }

  void Callee(const Stmt& s) {
    OccKind k = s.target == CallTarget::Command ? OccKind::Command
                : s.target == CallTarget::Skill ? OccKind::SkillCall
                : FindCommand(s.callee)         ? OccKind::Command
                                                : OccKind::Unknown;
    Add(k, s.callee_range, s.callee, &s);
  }

  void Argument(const Stmt& s, int i) {
    const Arg& a = s.args[static_cast<size_t>(i)];
    if (!a.key.empty()) Add(OccKind::Key, a.key_range, a.key, &s, i);
    SourceRange r = a.value ? a.value->range : a.range;
    switch (a.role) {
      case ArgRole::Variable:
        Add(IsParam(a.word) ? OccKind::ParamRead : OccKind::VarRead, r, a.word, &s, i);
        break;
      case ArgRole::Keyword:
        Add(OccKind::Keyword, r, a.word, &s, i);
        break;
      case ArgRole::Sensor:
        Add(OccKind::Sensor, r, a.word, &s, i);
        break;
      case ArgRole::Object:
        Add(OccKind::Object, r, a.word, &s, i);
        break;
      case ArgRole::Identifier:
        Add(OccKind::Identifier, r, a.word, &s, i);
        break;
      case ArgRole::Name:
        // savepos(name) defines a variable; other free names are paths.
        Add(s.command == CommandId::SavePos && a.param == 0 ? OccKind::VarDef : OccKind::Name, r,
            a.word, &s, i);
        break;
      case ArgRole::Text:
        break;
      default:
        if (a.role == ArgRole::Number) Add(OccKind::Value, r, "value", &s, i);
        Expr(a.value.get(), s, i);
        break;
    }
  }

  void Statement(const Stmt& s) {
    switch (s.kind) {
      case StmtKind::Command:
        Binding(s);
        Callee(s);
        for (size_t i = 0; i < s.args.size(); ++i) Argument(s, static_cast<int>(i));
        break;
      case StmtKind::Assign:
        Binding(s);
        if (s.assign_is_skill_call && s.expr) {
          Add(OccKind::SkillCall, s.expr->range, s.expr->name, &s);
        } else {
          Expr(s.expr.get(), s, -1);
        }
        break;
      case StmtKind::If:
      case StmtKind::While:
        Binding(s);
        Expr(s.expr.get(), s, -1);
        if (s.body) Level(*s.body);
        break;
      case StmtKind::Check:
        if (s.body) Level(*s.body);
        break;
      default:
        break;
    }
  }

  Analysis& a_;
  const SkillDef* skill_ = nullptr;
};

}  // namespace

const Occurrence* Analysis::At(uint32_t offset) const {
  auto it = std::upper_bound(occurrences.begin(), occurrences.end(), offset,
                             [](uint32_t o, const Occurrence& x) { return o < x.range.begin; });
  // The last occurrence starting at or before offset; names do not nest.
  while (it != occurrences.begin()) {
    --it;
    if (offset <= it->range.end) return &*it;
    if (it->range.end + 64 < offset) break;
  }
  return nullptr;
}

const SkillDef* Analysis::SkillAt(uint32_t offset) const {
  for (const SkillDef& def : ast.skills) {
    if (offset >= def.range.begin && offset <= def.range.end) return &def;
  }
  return nullptr;
}

const Occurrence* Analysis::FirstDef(std::string_view name) const {
  for (const Occurrence& o : occurrences) {
    if (o.kind == OccKind::VarDef && o.name == name) return &o;
  }
  return nullptr;
}

std::unique_ptr<Analysis> Analyze(AnalysisInput input) {
  auto a = std::make_unique<Analysis>();
  a->robot = input.robot;
  a->model = std::move(input.model);
  a->model_problems = std::move(input.model_problems);
  DiagnosticEngine library_diags;
  for (LibraryFile& f : input.library) {
    FileId id = a->sm.Add(f.path, std::move(f.text));
    a->library_files.push_back(id);
    a->skills.AddFile(Parse(a->sm, id, library_diags), a->sm, library_diags);
  }
  // Problems inside library files are that file's business (shown when it is
  // open); duplicates with the task's own skills are reported by Check.
  a->file = a->sm.Add(input.path, std::string(input.text));
  if (!a->model) {
    a->ast = Parse(a->sm, a->file, a->diags);
  } else {
    // The compile pipeline's parse-and-check stage, as `ilmrc check` runs it:
    // a file with syntax errors is checked too, so one pass reports all.
    TaskSetup setup{std::move(*a->model), std::move(a->skills)};
    CompileOptions options;
    options.stage = Stage::Check;
    options.check_after_syntax_errors = true;
    CheckedSource source = ParseAndCheck(a->file, setup, options, a->sm, a->diags);
    // Moving keeps the skill table's pointers into the AST's skills valid.
    a->model = std::move(setup.model);
    a->skills = std::move(setup.skills);
    a->ast = std::move(source.ast);
    a->check = std::move(source.check);
    a->checked = source.checked;
  }
  Indexer(*a).Run();
  return a;
}

}  // namespace ilmr::lsp
