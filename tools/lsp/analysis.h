// One analysis of one open document: the document's text run through the
// compile pipeline's parse and check (bytecode/compile.h ParseAndCheck, the
// stage `ilmrc check` runs) against the robot model and skill library the
// workspace chose for it, kept alive for the requests that follow (hover,
// completion, definition…) until the next edit. Besides the AST and the
// diagnostics it holds an index of every name in the document (commands,
// skill calls and definitions, variables, parameter words, model names)
// sorted by position, built by walking the checked tree.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frontend/ast.h"
#include "frontend/checker.h"
#include "frontend/skills.h"
#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "model/robot_model.h"

namespace ilmr::lsp {

enum class OccKind : uint8_t {
  Command,     // an elementary command's name
  SkillCall,   // a skill's name where it is called
  SkillDef,    // a skill header's name
  Unknown,     // a callee the checker could not resolve
  VarDef,      // a variable where a command, skill, `while` or `=` binds it
  VarRead,     // a variable where it is read
  ParamDef,    // a skill parameter in its header
  ParamRead,   // a skill parameter read in the body
  Keyword,     // one of a parameter's words: `left`, `forever`, `on`
  Key,         // the `d` of `d=90`
  Sensor,      // a robot-model device
  Object,      // a robot-model object
  Identifier,  // a robot-model identifier or parameter (`lowbattery`)
  Name,        // a free name: a path, a saved position
  Value,       // a numeric argument as a whole (its names are indexed too)
};

struct Occurrence {
  OccKind kind;
  SourceRange range;                    // in the document's file
  std::string name;                     // lowercase
  const Stmt* stmt = nullptr;           // the statement it is part of
  int arg = -1;                         // index into stmt->args
  const SkillDef* skill_def = nullptr;  // SkillDef/ParamDef/ParamRead: the skill
};

// Where the library's skills come from: one `.ilmr` file and its text (an
// open editor's unsaved text wins over the disk's).
struct LibraryFile {
  std::string path;
  std::string text;
};

struct AnalysisInput {
  std::string path;  // the document's path, or its URI when it has none
  std::string_view text;
  std::optional<RobotModel> model;         // nullopt: the robot could not be loaded
  std::string robot;                       // which robot (name or file) it is
  std::vector<Diagnostic> model_problems;  // loading the robot model; no ranges
  std::vector<LibraryFile> library;        // in load order, the document's own file left out
};

struct Analysis {
  SourceManager sm;
  FileId file = kNoFile;
  std::vector<FileId> library_files;  // FileId -> path through sm
  std::optional<RobotModel> model;
  std::string robot;
  std::vector<Diagnostic> model_problems;  // shown at the `// robot:` line
  SkillTable skills;
  Ast ast;
  CheckResult check;
  bool checked = false;
  DiagnosticEngine diags;
  std::vector<Occurrence> occurrences;  // sorted by range.begin

  // The occurrence covering byte `offset` (its end included, so a cursor just
  // after a name finds it); nullptr when none does.
  const Occurrence* At(uint32_t offset) const;
  // The skill definition (document or library) whose body holds `offset` in
  // the document; nullptr on the task's main level.
  const SkillDef* SkillAt(uint32_t offset) const;
  // The first binding of variable `name` in the document, if any.
  const Occurrence* FirstDef(std::string_view name) const;
  std::string_view Text(SourceRange r) const { return sm.Text(r); }
};

// Parses and checks the input's text through ParseAndCheck (the same as
// `ilmrc check`) and indexes it.
std::unique_ptr<Analysis> Analyze(AnalysisInput input);

}  // namespace ilmr::lsp
