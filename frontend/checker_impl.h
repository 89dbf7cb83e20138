// Internals of the static checker shared by its source files: the Checker
// class that walks one *unit* (a task's main level plus the skills it may
// run, or the library skills no task reaches), the argument matcher's
// intermediate results, and small helpers. Not part of the frontend's API.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "frontend/checker.h"

namespace ilmr::check {

// A diagnostic decided while matching a form, emitted only if that form wins.
struct PendingDiag {
  DiagId id = DiagId::kCount;
  SourceRange range;
  std::string message;
  std::optional<FixIt> fixit;
};

template <typename... Args>
PendingDiag Pending(DiagId id, SourceRange range, const Args&... args) {
  return {id, range, fmt::format(fmt::runtime(Info(id).tmpl), args...), std::nullopt};
}

enum class FitKind : uint8_t { No, Clean, Soft };

// How one argument fits one parameter.
struct ArgFit {
  FitKind kind = FitKind::No;
  ArgRole role = ArgRole::Unresolved;
  std::string word;
  int device = -1;
  double ident_value = 0;
  int weight = 0;  // Soft: how bad (see Checker::Fit)
  bool number_from_name = false;
  std::optional<PendingDiag> diag;  // Soft fits that are errors of their own
};

struct ArgPlan {
  int param = -1;
  ArgFit fit;
};

// The result of matching a call's arguments to one form.
struct FormMatch {
  bool failed = false;
  size_t placed = 0;  // arguments placed before the failure
  PendingDiag failure;
  std::vector<ArgPlan> plan;
  std::vector<bool> used;
  int weight = 0;
  int numbers_from_names = 0;
};

enum class ReadKind : uint8_t {
  Value,        // in an expression: a variable's value or a model constant
  Whole,        // a variable as a whole (gotoxy(door), door.x, clear(v))
  Wait,         // wait(v)
  AssignValue,  // `v = w`: w may have been meant as a skill
};

struct Read {
  std::string name;
  SourceRange range;
  ReadKind kind;
};

struct CallEdge {
  int callee;
  SourceRange range;
};

// One skill body to check, or the task's main level (def == nullptr).
struct UnitPart {
  Level* level = nullptr;
  SkillDef* def = nullptr;
};

std::string Trim(std::string_view s);
// The name DidYouMean would suggest, or empty.
std::string Suggestion(std::string_view word, const std::vector<std::string_view>& candidates);
std::string BacktickList(const std::vector<std::string_view>& items, std::string_view last_sep);
std::vector<std::string_view> Choices(const ParamSpec& p);
// Calls `fn(stmt, block, index)` for every statement of `level`, nested ones included.
template <typename Fn>
void ForEachStmt(Level& level, Fn&& fn) {
  for (auto& block : level.blocks) {
    for (size_t i = 0; i < block.stmts.size(); ++i) {
      Stmt& s = block.stmts[i];
      fn(s, block, i);
      if (s.body) ForEachStmt(*s.body, fn);
    }
  }
}
// The skills a statement calls, by the syntax alone (a non-catalog callee or
// `v = name` where name is a skill).
void CollectCalls(Level& level, const SkillTable& skills, std::vector<CallEdge>& out);

class Checker {
 public:
  Checker(SkillTable& skills, const RobotModel& model, const SourceManager& sm,
          DiagnosticEngine& diags);
  // Checks every part (the main level first when there is one) as one unit:
  // they share variables. Fills `result->variables` and `constants`.
  void CheckUnit(const std::vector<UnitPart>& parts, CheckResult* result);

 private:
  // Pre-pass: names bound or assigned anywhere in the unit.
  void CollectAssigned(const std::vector<UnitPart>& parts);
  void CheckLevel(Level& level);
  static bool IsBareBreak(const Stmt& s);
  // Checks the nested level of an if/while/check, noting it as the owner.
  void CheckBody(const Stmt& s);
  // BAD-INPUTS S-11: a `while` that starts no command, never waits and does
  // not change what its condition reads (CheckBusyLoop).
  void CheckBusyLoop(Stmt& s);
  void CheckStmt(Stmt& s, size_t index);
  void CheckCommand(Stmt& s);
  void CheckAssign(Stmt& s);
  void CheckSkillCall(Stmt& s, int skill);
  void CheckUnknownCallee(const Stmt& s);
  void CheckExpr(const Expr* e);
  void CheckField(const Expr& e);
  void ReadName(const std::string& name, SourceRange range, ReadKind kind);
  std::optional<double> Fold(const Expr* e) const;
  bool IsParam(std::string_view name) const;
  bool IsKnownVariable(std::string_view name) const;

  // Argument matching (checker_args.cpp).
  void MatchCommandArgs(Stmt& s, const CommandSpec& spec);
  FormMatch MatchForm(const FormSpec& form, const std::vector<Arg>& args) const;
  FormMatch MatchFrom(const FormSpec& form, const std::vector<Arg>& args, size_t ai, size_t pi,
                      size_t rep, FormMatch m) const;
  bool PlaceKeyed(const FormSpec& form, const Arg& a, size_t ai, FormMatch& m) const;
  void Finish(const FormSpec& form, const std::vector<Arg>& args, size_t rep, FormMatch& m) const;
  ArgFit Fit(const ParamSpec& p, const Arg& a) const;
  std::optional<ArgFit> FitWord(const ParamSpec& p, const std::string& w, SourceRange r) const;
  std::optional<ArgFit> NearMiss(const ParamSpec& p, const std::string& w, SourceRange r) const;
  void ReportFailure(const Stmt& s, const CommandSpec& spec, const std::vector<FormMatch>& all,
                     size_t best);
  void ApplyPlan(Stmt& s, const CommandSpec& spec, const FormMatch& m);
  void CheckArgValue(const Stmt& s, const CommandSpec& spec, const ParamSpec& p, Arg& a);
  void CheckRange(const Stmt& s, const CommandSpec& spec, const ParamSpec& p, const Arg& a);
  std::string ArgText(const Arg& a) const;

  // Whole-unit checks after the walk (checker_unit.cpp).
  void CheckReads(CheckResult* result);
  void CheckBreaks();
  void CheckRecords();
  void CheckUnused();
  void Emit(const PendingDiag& p);

  SkillTable& skills_;
  const RobotModel& model_;
  const SourceManager& sm_;
  DiagnosticEngine& diags_;

  const SkillDef* skill_ = nullptr;  // the skill whose body is being checked
  const Stmt* owner_ = nullptr;      // the if/while/check whose body is being checked
  std::string_view cmd_name_;        // the command whose arguments are being matched
  SourceRange cmd_range_;            // ... and where its name stands
  std::set<std::string> assigned_;
  std::vector<std::string> assigned_order_;
  std::vector<std::pair<std::string, SourceRange>> plain_assigns_;
  std::vector<Read> reads_;
  std::set<std::string> mentioned_;  // every name read or used as a word
  std::vector<std::string> stmt_texts_;
  std::vector<std::pair<std::string, SourceRange>> breaks_;
  std::vector<SourceRange> records_open_;
  std::vector<SourceRange> records_close_;
};

// Reports every call cycle among the skills at the call that closes it.
// Only cycles through a skill marked in `relevant` are reported.
void CheckRecursion(const SkillTable& skills, const std::vector<std::vector<CallEdge>>& edges,
                    const std::vector<bool>& relevant, DiagnosticEngine& diags);

}  // namespace ilmr::check
