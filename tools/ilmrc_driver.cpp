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

std::string LeadingDirective(std::string_view text, std::string_view key) {
  while (!text.empty()) {
    size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    size_t i = line.find_first_not_of(" \t\r");
    if (i == std::string_view::npos) continue;
    if (line.substr(i, 2) != "//") break;
    std::string body;
    for (char c : line.substr(i + 2))
      body += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    size_t b = body.find_first_not_of(" \t");
    if (b == std::string::npos || body.compare(b, key.size(), key) != 0 ||
        body.compare(b + key.size(), 1, ":") != 0)
      continue;
    std::string value = body.substr(b + key.size() + 1);
    size_t vb = value.find_first_not_of(" \t\r");
    size_t ve = value.find_last_not_of(" \t\r");
    return vb == std::string::npos ? "" : value.substr(vb, ve - vb + 1);
  }
  return "";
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
