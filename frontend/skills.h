// The skill table: every learned subtask (skill) a task may call by name —
// the skill-library files it loads and owns (stdlib_skills/ and user folders)
// and the skills defined inside the task file itself (seed Figure 56's
// TURN1:). Names are case-insensitive and unique across the table; a second
// definition is CheckDuplicateSkill with a note at the first. The checker
// resolves calls against it and writes its findings into the skills' bodies,
// so every definition in the table must stay alive and modifiable while the
// table is used.
//
// Copying a table shares the library files (they are immutable apart from the
// checker's sema fields, which the same model always fills the same way):
// load the library once, copy the table for each task you check.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "frontend/ast.h"
#include "grammar/diagnostics.h"
#include "grammar/source.h"

namespace ilmr {

class SkillTable {
 public:
  // Indexes `def` (not owned: it lives in an Ast the caller keeps, e.g. the
  // task's). Returns its index, or -1 when the name is already taken
  // (CheckDuplicateSkill, with a CheckNoteDefinedHere note at the first).
  int Add(const SkillDef* def, const SourceManager& sm, DiagnosticEngine& diags);
  // Takes ownership of a parsed skill-library file and indexes its skills.
  // Statements outside a skill are ignored with CheckSkillFileHasTask.
  void AddFile(Ast file, const SourceManager& sm, DiagnosticEngine& diags);
  // Parses and adds every `*.ilmr` file of `dir`, sorted by file name. A
  // missing or unreadable folder or file is a CheckSkillLibraryIo diagnostic.
  void LoadDir(const std::string& dir, SourceManager& sm, DiagnosticEngine& diags);

  // Index of the skill named `name` (any case), or -1.
  int Find(std::string_view name) const;
  const SkillDef& At(int i) const { return *skills_.at(static_cast<size_t>(i)); }
  // The checker fills sema fields of the body through this.
  SkillDef& MutableAt(int i) { return *skills_.at(static_cast<size_t>(i)); }
  // True for skills that came from a library file (AddFile/LoadDir).
  bool FromLibrary(int i) const { return library_.at(static_cast<size_t>(i)); }
  size_t size() const { return skills_.size(); }
  std::vector<std::string_view> Names() const;

 private:
  std::vector<std::shared_ptr<Ast>> files_;
  std::vector<SkillDef*> skills_;
  std::vector<bool> library_;
};

}  // namespace ilmr
