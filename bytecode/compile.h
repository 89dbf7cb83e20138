// The one compile pipeline: source text → parse → robot model and skill
// libraries → check → lower → verify. `ilmrc` (check, compile), `ilmr-run`,
// the live interpreter (tools/live) and the language server all go through
// it, so a task means the same thing to each of them:
//   - CompileTask / CompileTaskFile run the whole pipeline on one file, or
//     stop after the check (Stage::Check: `ilmrc check`, the language
//     server), keeping the AST, the skill table, the model and the check
//     result alive for the caller.
//   - LoadTaskSetup, ParseAndCheck and LowerVerified are its stages. The
//     live interpreter loads the setup once and runs every fragment it is
//     fed through ParseAndCheck and then LowerAppend (its incremental
//     lowering), so the checker and lowering it uses are the same.
// Plus image files to and from disk.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bytecode/program.h"
#include "frontend/ast.h"
#include "frontend/checker.h"
#include "frontend/skills.h"
#include "grammar/diagnostics.h"
#include "grammar/result.h"
#include "grammar/source.h"
#include "model/robot_model.h"

namespace ilmr {

// How far the pipeline goes.
enum class Stage : uint8_t {
  Check,    // parse and check: diagnostics, AST and check result; no program
  Program,  // and lower and verify: a Program ready for the VM
};

struct CompileOptions {
  // `--robot NAME|FILE`; empty: the file's `// robot: NAME` comment, else moro.
  std::string robot;
  // Skill folders loaded in order (the tools put stdlib_skills/ first);
  // `--skills DIR` adds one each.
  std::vector<std::string> skill_dirs;
  Stage stage = Stage::Program;
  // Check a file that has syntax errors too (the checker works on the
  // partial tree), so one run reports everything: `ilmrc check` and the
  // language server. Off: syntax errors stop the pipeline before the check.
  bool check_after_syntax_errors = false;
};

// The robot model and the skill table one task (or a live session) is
// checked and lowered against.
struct TaskSetup {
  RobotModel model;
  SkillTable skills;
};

// Loads the model (options.robot, else the `// robot:` directive of
// `task_text`, else moro) and the skill folders. Problems go to `diags`;
// nullopt only when the robot cannot be loaded (ModelUnknownRobot).
std::optional<TaskSetup> LoadTaskSetup(const CompileOptions& options, std::string_view task_text,
                                       SourceManager& sm, DiagnosticEngine& diags);

// A parsed (and, unless syntax errors stopped it, checked) source file.
struct CheckedSource {
  FileId file = kNoFile;
  Ast ast;
  CheckResult check;
  bool syntax_errors = false;  // Parse reported errors
  bool checked = false;        // Check ran
};
// Parse, then Check against `setup` (which gains the file's own skills).
CheckedSource ParseAndCheck(FileId file, TaskSetup& setup, const CompileOptions& options,
                            SourceManager& sm, DiagnosticEngine& diags);

// Lower a source checked without errors, then verify the result. An Error
// here is an internal error (the lowering broke a verifier rule).
Result<Program> LowerVerified(const CheckedSource& source, const TaskSetup& setup,
                              const SourceManager& sm);

// Everything one pipeline run leaves behind.
struct CompiledTask {
  enum class Failure : uint8_t {
    None,      // the requested stage was reached without errors
    Io,        // the file could not be read (CliIo)
    Robot,     // the robot model could not be loaded
    Errors,    // diagnostics with severity error (syntax, model, skills, check)
    Internal,  // the lowered program failed verification (a toolchain bug)
  };
  Failure failure = Failure::None;
  std::string error;  // one line for the user when failure != None
  std::optional<TaskSetup> setup;
  CheckedSource source;
  std::optional<Program> program;  // Stage::Program without failure
  bool ok() const { return failure == Failure::None; }
};

// The pipeline on source text already in `sm` as `file`.
std::unique_ptr<CompiledTask> CompileTask(FileId file, const CompileOptions& options,
                                          SourceManager& sm, DiagnosticEngine& diags);
// The same for a file on disk; an unreadable file is a CliIo diagnostic.
std::unique_ptr<CompiledTask> CompileTaskFile(const std::string& path,
                                              const CompileOptions& options, SourceManager& sm,
                                              DiagnosticEngine& diags);

// Shorthands that only want the Program (tests, ilmrc compile).
Result<Program> CompileFile(const std::string& path, const CompileOptions& options,
                            SourceManager& sm, DiagnosticEngine& diags);
Result<Program> CompileSource(FileId file, const CompileOptions& options, SourceManager& sm,
                              DiagnosticEngine& diags);

// Writes WriteImage(program) to `path`.
Result<bool> WriteImageFile(const Program& program, const std::string& path);
// Reads, parses and verifies an image file; the error names the file.
Result<Program> ReadImageFile(const std::string& path);

}  // namespace ilmr
