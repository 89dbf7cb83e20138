// DumpAst (see ast_dump.h): one small printer per node kind.
#include "frontend/ast_dump.h"

#include <fmt/format.h>

namespace ilmr {
namespace {

class Dumper {
 public:
  explicit Dumper(const SourceManager& sm) : sm_(sm) {}
  std::string Take() { return std::move(out_); }

  void AstNode(const Ast& ast);

 private:
  void Line(int depth, std::string_view what, SourceRange at, const std::string& detail = {});
  void LevelNode(int depth, const Level& level);
  void StmtNode(int depth, const Stmt& s);
  void ArgNode(int depth, const Arg& a);
  void ExprNode(int depth, const Expr* e);
  static std::string Bound(const Stmt& s);

  const SourceManager& sm_;
  std::string out_;
};

void Dumper::Line(int depth, std::string_view what, SourceRange at, const std::string& detail) {
  out_.append(static_cast<size_t>(depth) * 2, ' ');
  out_ += what;
  if (at.Valid()) {
    LineCol lc = sm_.Begin(at);
    out_ += fmt::format(" {}:{}", lc.line, lc.col);
  }
  if (!detail.empty()) out_ += " " + detail;
  out_ += '\n';
}

void Dumper::AstNode(const Ast& ast) {
  Line(0, "main", {});
  LevelNode(1, ast.main);
  for (const auto& skill : ast.skills) {
    std::string params;
    for (const auto& p : skill.params) params += (params.empty() ? "" : ", ") + p.name;
    Line(0, "skill", skill.name_range, fmt::format("{}({})", skill.name, params));
    LevelNode(1, skill.body);
  }
}

void Dumper::LevelNode(int depth, const Level& level) {
  for (const auto& block : level.blocks) {
    Line(depth, "block", block.range);
    for (const auto& s : block.stmts) StmtNode(depth + 1, s);
  }
}

std::string Dumper::Bound(const Stmt& s) {
  return s.binding.empty() ? std::string() : s.binding + " = ";
}

void Dumper::StmtNode(int depth, const Stmt& s) {
  switch (s.kind) {
    case StmtKind::Command:
      Line(depth, "command", s.range,
           Bound(s) + s.callee + (s.has_parens ? fmt::format(" (args {})", s.args.size()) : ""));
      for (const auto& a : s.args) ArgNode(depth + 1, a);
      return;
    case StmtKind::Assign:
      Line(depth, "assign", s.range, s.binding);
      ExprNode(depth + 1, s.expr.get());
      return;
    case StmtKind::If:
    case StmtKind::While:
    case StmtKind::Check: {
      std::string_view kind = s.kind == StmtKind::If      ? "if"
                              : s.kind == StmtKind::While ? "while"
                                                          : "check";
      std::string detail = s.binding.empty() ? std::string() : s.binding + " =";
      if (!s.closer_range.Valid()) detail += detail.empty() ? "(unclosed)" : " (unclosed)";
      Line(depth, kind, s.range, detail);
      if (s.expr) ExprNode(depth + 1, s.expr.get());
      if (s.body) LevelNode(depth + 1, *s.body);
      return;
    }
    case StmtKind::Priority:
      Line(depth, "priority", s.range, "highest");
      return;
    case StmtKind::Error:
      Line(depth, "error", s.range);
      return;
  }
}

void Dumper::ArgNode(int depth, const Arg& a) {
  if (!a.value) {
    Line(depth, "arg", a.range, fmt::format("text \"{}\"", a.text));
    return;
  }
  Line(depth, "arg", a.range, a.key.empty() ? std::string() : a.key + "=");
  ExprNode(depth + 1, a.value.get());
}

void Dumper::ExprNode(int depth, const Expr* e) {
  if (!e) {
    Line(depth, "null", {});
    return;
  }
  switch (e->kind) {
    case ExprKind::Number:
      Line(depth, "number", e->range, fmt::format("{}", e->number));
      return;
    case ExprKind::Name:
      Line(depth, "name", e->range, e->name);
      return;
    case ExprKind::Field:
      Line(depth, "field", e->range, e->name + "." + e->field);
      return;
    case ExprKind::Unary:
      Line(depth, "unary", e->range, "-");
      ExprNode(depth + 1, e->lhs.get());
      return;
    case ExprKind::Binary:
      Line(depth, "binary", e->range, std::string(BinOpSpelling(e->op)));
      ExprNode(depth + 1, e->lhs.get());
      ExprNode(depth + 1, e->rhs.get());
      return;
    case ExprKind::Error:
      Line(depth, "error", e->range);
      return;
  }
}

}  // namespace

std::string DumpAst(const SourceManager& sm, const Ast& ast) {
  Dumper d(sm);
  d.AstNode(ast);
  return d.Take();
}

}  // namespace ilmr
