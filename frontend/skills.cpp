// The skill table (see skills.h): indexing skill definitions by name and
// loading skill-library folders through the parser.
#include "frontend/skills.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

#include "frontend/parser.h"
#include "grammar/ascii.h"
#include "grammar/files.h"
#include "grammar/result.h"

namespace ilmr {
namespace {

std::string Where(const SourceManager& sm, SourceRange r) {
  if (!r.Valid() || r.file >= sm.FileCount()) return "an unknown place";
  LineCol lc = sm.Begin(r);
  return fmt::format("{}:{}", sm.File(r.file).Name(), lc.line);
}

}  // namespace

int SkillTable::Add(const SkillDef* def, const SourceManager& sm, DiagnosticEngine& diags) {
  if (def == nullptr || def->name.empty()) return -1;
  if (FindCommand(def->name)) {
    diags.Emit(DiagId::CheckSkillNamedLikeCommand, def->name_range, def->name);
  }
  int first = Find(def->name);
  if (first >= 0) {
    const SkillDef& old = At(first);
    auto& d = diags.Emit(DiagId::CheckDuplicateSkill, def->name_range, def->name,
                         Where(sm, old.name_range));
    d.notes.push_back(
        {old.name_range,
         fmt::format(fmt::runtime(Info(DiagId::CheckNoteDefinedHere).tmpl), old.name)});
    return -1;
  }
  // The table records where a definition lives; the checker annotates it
  // (sema fields only), which is why the pointer is kept modifiable.
  skills_.push_back(const_cast<SkillDef*>(def));
  library_.push_back(false);
  return static_cast<int>(skills_.size()) - 1;
}

void SkillTable::AddFile(Ast file, const SourceManager& sm, DiagnosticEngine& diags) {
  auto owned = std::make_shared<Ast>(std::move(file));
  for (const auto& block : owned->main.blocks) {
    if (block.stmts.empty()) continue;
    std::string name = owned->file < sm.FileCount() ? sm.File(owned->file).Name() : "?";
    diags.Emit(DiagId::CheckSkillFileHasTask, block.stmts.front().range, name);
    break;
  }
  files_.push_back(owned);
  for (auto& skill : owned->skills) {
    if (Add(&skill, sm, diags) >= 0) library_.back() = true;
  }
}

void SkillTable::LoadDir(const std::string& dir, SourceManager& sm, DiagnosticEngine& diags) {
  auto files = FilesIn(dir, ".ilmr");
  if (!files) {
    diags.Emit(DiagId::CheckSkillLibraryIo, SourceRange{}, dir, files.error());
    return;
  }
  for (const auto& path : *files) {
    auto text = ReadFile(path);
    if (!text) {
      diags.Emit(DiagId::CheckSkillLibraryIo, SourceRange{}, path, text.error());
      continue;
    }
    FileId id = sm.Add(path, std::move(*text));
    AddFile(Parse(sm, id, diags), sm, diags);
  }
}

int SkillTable::Find(std::string_view name) const {
  std::string key = AsciiLower(name);
  for (size_t i = 0; i < skills_.size(); ++i) {
    if (skills_[i]->name == key) return static_cast<int>(i);
  }
  return -1;
}

std::vector<std::string_view> SkillTable::Names() const {
  std::vector<std::string_view> out;
  out.reserve(skills_.size());
  for (const auto* s : skills_) out.push_back(s->name);
  return out;
}

}  // namespace ilmr
