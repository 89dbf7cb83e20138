// Parse and check of one task file for the ilmrc subcommands.
#include "tools/ilmrc_driver.h"

#include <cctype>
#include <cstdlib>

#include "frontend/parser.h"
#include "grammar/result.h"

namespace ilmr::tools {

std::string DataDir() {
  if (const char* env = std::getenv("ILMR_DATA_DIR"); env && *env) return env;
  return ILMR_DATA_DIR;
}

std::string RobotComment(std::string_view text) {
  while (!text.empty()) {
    size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    size_t i = line.find_first_not_of(" \t\r");
    if (i == std::string_view::npos || line.substr(i, 2) != "//") break;
    std::string lower;
    for (char c : line.substr(i + 2))
      lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    size_t at = lower.find_first_not_of(" \t");
    if (at != std::string::npos && lower.compare(at, 6, "robot:") == 0) {
      std::string name = lower.substr(at + 6);
      size_t b = name.find_first_not_of(" \t\r");
      size_t e = name.find_last_not_of(" \t\r");
      return b == std::string::npos ? "" : name.substr(b, e - b + 1);
    }
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
  return "";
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
