// Parse and check of one task file for the ilmrc subcommands.
#include "tools/ilmrc_driver.h"

#include <cctype>
#include <cstdlib>

#include "frontend/lexer_directive.h"
#include "frontend/parser.h"
#include "grammar/result.h"

namespace ilmr::tools {

std::string DataDir() {
  if (const char* env = std::getenv("ILMR_DATA_DIR"); env && *env) return env;
  return ILMR_DATA_DIR;
}

std::string RobotComment(std::string_view text) {
  return LeadingDirective(text, "robot");
}

std::unique_ptr<CheckedTask> CheckTaskFile(const std::string& path, const DriverOptions& opts,
                                           SourceManager& sm, DiagnosticEngine& diags) {
  auto task = std::make_unique<CheckedTask>();
  auto text = ReadFile(path);
  if (!text) {
    diags.Emit(DiagId::CliIo, {}, path, text.error());
    task->io_error = true;
    return task;
  }
  std::string robot = opts.robot.empty() ? RobotComment(*text) : opts.robot;
  if (robot.empty()) robot = "moro";
  task->file = sm.Add(path, std::move(*text));
  task->model = LoadRobotModel(robot, sm, diags);
  task->ast = Parse(sm, task->file, diags);
  if (!task->model) return task;
  if (opts.stdlib) task->skills.LoadDir(DataDir() + "/stdlib_skills", sm, diags);
  for (const auto& dir : opts.skill_dirs) task->skills.LoadDir(dir, sm, diags);
  task->result = Check(task->ast, task->skills, *task->model, sm, diags);
  return task;
}

}  // namespace ilmr::tools
