// The checks that need the whole unit (a task with the skills it runs): a
// variable read but never assigned, a wait nothing can end, a break that
// matches nothing, record(close) before any record, assigned variables never
// read, and recursion among skills.
#include <algorithm>
#include <functional>

#include "frontend/checker_impl.h"
#include "grammar/ascii.h"

namespace ilmr::check {
namespace {

std::vector<std::string_view> ModelNames(const RobotModel& model) {
  std::vector<std::string_view> names;
  for (const auto& [n, v] : model.identifiers) names.push_back(n);
  for (const auto& [n, v] : model.parameters) names.push_back(n);
  return names;
}

}  // namespace

void Checker::CheckReads(CheckResult* result) {
  std::vector<std::string_view> candidates(assigned_order_.begin(), assigned_order_.end());
  for (auto n : ModelNames(model_)) candidates.push_back(n);
  std::set<std::pair<std::string, bool>> reported;
  for (const Read& r : reads_) {
    if (assigned_.count(r.name)) continue;
    bool value = r.kind == ReadKind::Value || r.kind == ReadKind::AssignValue;
    if (value) {
      if (auto c = ModelConstant(model_, r.name)) {
        if (result) result->constants[r.name] = *c;
        continue;
      }
    }
    bool wait = r.kind == ReadKind::Wait;
    if (!reported.insert({r.name, wait}).second) continue;
    if (wait) {
      diags_.Emit(DiagId::CheckWaitNeverBound, r.range, r.name);
      continue;
    }
    std::string skill = Suggestion(r.name, skills_.Names());
    if (r.kind == ReadKind::AssignValue && !skill.empty()) {
      auto& d = diags_.Emit(DiagId::CheckUnknownSkill, r.range, r.name,
                            fmt::format("; did you mean `{}`?", skill));
      d.fixit = FixIt{r.range, skill};
      continue;
    }
    auto& d = diags_.Emit(DiagId::CheckVariableNeverAssigned, r.range, r.name,
                          DidYouMean(r.name, candidates));
    std::string fix = Suggestion(r.name, candidates);
    if (!fix.empty()) d.fixit = FixIt{r.range, fix};
  }
}

void Checker::CheckBreaks() {
  for (const auto& [text, range] : breaks_) {
    std::string t = AsciiLower(text);
    if (t.empty() || t == "while" || t == "if" || FindCommand(t) || assigned_.count(t) ||
        skills_.Find(t) >= 0) {
      mentioned_.insert(t);
      continue;
    }
    bool found = std::any_of(stmt_texts_.begin(), stmt_texts_.end(),
                             [&](const std::string& s) { return s.find(t) != std::string::npos; });
    if (!found) diags_.Emit(DiagId::CheckBreakMatchesNothing, range, text);
  }
}

void Checker::CheckRecords() {
  for (const SourceRange& close : records_close_) {
    bool open = std::any_of(records_open_.begin(), records_open_.end(), [&](const SourceRange& r) {
      return r.file == close.file && r.begin < close.begin;
    });
    if (!open) diags_.Emit(DiagId::CheckRecordCloseNotOpen, close);
  }
}

void Checker::CheckUnused() {
  std::set<std::string> warned;
  for (const auto& [name, range] : plain_assigns_) {
    if (mentioned_.count(name) || !warned.insert(name).second) continue;
    diags_.Emit(DiagId::CheckUnusedVariable, range, name);
  }
}

void CheckRecursion(const SkillTable& skills, const std::vector<std::vector<CallEdge>>& edges,
                    const std::vector<bool>& relevant, DiagnosticEngine& diags) {
  enum class Mark : uint8_t { New, Active, Done };
  std::vector<Mark> mark(edges.size(), Mark::New);
  std::vector<int> path;
  std::function<void(int)> visit = [&](int k) {
    mark[static_cast<size_t>(k)] = Mark::Active;
    path.push_back(k);
    for (const CallEdge& e : edges[static_cast<size_t>(k)]) {
      Mark m = mark[static_cast<size_t>(e.callee)];
      if (m == Mark::Done) continue;
      if (m == Mark::New) {
        visit(e.callee);
        continue;
      }
      // A call back into a skill on the path closes a cycle.
      auto start = std::find(path.begin(), path.end(), e.callee);
      std::string cycle;
      for (auto it = start; it != path.end(); ++it)
        cycle += fmt::format("`{}` → ", skills.At(*it).name);
      cycle += fmt::format("`{}`", skills.At(e.callee).name);
      const SkillDef& def = skills.At(e.callee);
      auto& d = diags.Emit(DiagId::CheckRecursiveSkill, e.range, def.name, cycle);
      d.notes.push_back(
          {def.name_range,
           fmt::format(fmt::runtime(Info(DiagId::CheckNoteDefinedHere).tmpl), def.name)});
    }
    path.pop_back();
    mark[static_cast<size_t>(k)] = Mark::Done;
  };
  for (size_t k = 0; k < edges.size(); ++k) {
    if (mark[k] == Mark::New && relevant[k]) visit(static_cast<int>(k));
  }
}

}  // namespace ilmr::check
