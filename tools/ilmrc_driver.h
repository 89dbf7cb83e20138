// What every tool shares in front of the compile pipeline
// (bytecode/compile.h): the --robot / --skills / --no-stdlib options, the
// folder of the bundled data, and running one task file through the
// pipeline up to a stage.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bytecode/compile.h"
#include "grammar/diagnostics.h"
#include "grammar/source.h"

namespace ilmr::tools {

struct DriverOptions {
  std::string robot;                    // empty: from the file, else moro
  std::vector<std::string> skill_dirs;  // user folders, after the stdlib
  bool stdlib = true;                   // load stdlib_skills/
};

// The folder of the bundled data (stdlib_skills/, examples/): $ILMR_DATA_DIR
// when set, else where the sources were at build time.
std::string DataDir();
// LeadingDirective(text, "robot") (frontend/lexer_directive.h).
std::string RobotComment(std::string_view text);

// The pipeline's options for these tool options: stdlib_skills/ first, then
// the user's folders.
CompileOptions PipelineOptions(const DriverOptions& opts, Stage stage);

// `path` through the pipeline up to `stage`. Stage::Check also checks a file
// with syntax errors, so `ilmrc check` reports everything at once.
std::unique_ptr<CompiledTask> CompileTaskFile(const std::string& path, const DriverOptions& opts,
                                              Stage stage, SourceManager& sm,
                                              DiagnosticEngine& diags);

}  // namespace ilmr::tools
