// What every ilmrc subcommand shares: finding the robot model of a task (the
// --robot option, else a leading `// robot: NAME` comment, else moro), the
// skill folders (stdlib_skills/ plus --skills DIR...), and parsing and
// checking one task file into a kept Ast.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "frontend/ast.h"
#include "frontend/checker.h"
#include "frontend/skills.h"
#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "hal/robot_model.h"

namespace ilmr::tools {

struct DriverOptions {
  std::string robot;                    // empty: from the file, else moro
  std::vector<std::string> skill_dirs;  // user folders, after the stdlib
  bool stdlib = true;                   // load stdlib_skills/
};

// A task after parse and check: everything the later phases need, alive.
struct CheckedTask {
  FileId file = kNoFile;
  Ast ast;
  SkillTable skills;
  CheckResult result;
  std::optional<RobotModel> model;
  bool io_error = false;  // the file could not be read (exit code 2)
};

// The folder of the bundled data (stdlib_skills/, examples/): $ILMR_DATA_DIR
// when set, else where the sources were at build time.
std::string DataDir();
// LeadingDirective(text, "robot") (frontend/lexer_directive.h).
std::string RobotComment(std::string_view text);

std::unique_ptr<CheckedTask> CheckTaskFile(const std::string& path, const DriverOptions& opts,
                                           SourceManager& sm, DiagnosticEngine& diags);

}  // namespace ilmr::tools
