// The tools' front of the compile pipeline (see ilmrc_driver.h).
#include "tools/ilmrc_driver.h"

#include <cstdlib>

#include "frontend/lexer_directive.h"

namespace ilmr::tools {

std::string DataDir() {
  if (const char* env = std::getenv("ILMR_DATA_DIR"); env && *env) return env;
  return ILMR_DATA_DIR;
}

std::string RobotComment(std::string_view text) {
  return LeadingDirective(text, "robot");
}

CompileOptions PipelineOptions(const DriverOptions& opts, Stage stage) {
  CompileOptions o;
  o.robot = opts.robot;
  if (opts.stdlib) o.skill_dirs.push_back(DataDir() + "/stdlib_skills");
  o.skill_dirs.insert(o.skill_dirs.end(), opts.skill_dirs.begin(), opts.skill_dirs.end());
  o.stage = stage;
  o.check_after_syntax_errors = stage == Stage::Check;
  return o;
}

std::unique_ptr<CompiledTask> CompileTaskFile(const std::string& path, const DriverOptions& opts,
                                              Stage stage, SourceManager& sm,
                                              DiagnosticEngine& diags) {
  return ilmr::CompileTaskFile(path, PipelineOptions(opts, stage), sm, diags);
}

}  // namespace ilmr::tools
