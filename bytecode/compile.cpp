// The compile pipeline and the image-file helpers (see compile.h).
#include "bytecode/compile.h"

#include <fmt/format.h>

#include <cctype>
#include <fstream>
#include <iterator>

#include "bytecode/image.h"
#include "bytecode/lower.h"
#include "bytecode/verify.h"
#include "frontend/checker.h"
#include "frontend/lexer_directive.h"
#include "frontend/parser.h"
#include "frontend/skills.h"
#include "grammar/limits.h"
#include "model/robot_model.h"

namespace ilmr {

namespace {

std::optional<RobotModel> LoadModel(const CompileOptions& options, std::string_view task_text,
                                    SourceManager& sm, DiagnosticEngine& diags) {
  std::string robot = options.robot;
  if (robot.empty()) robot = LeadingDirective(task_text, "robot");
  if (robot.empty()) robot = kDefaultRobot;
  return LoadRobotModel(robot, sm, diags);
}

void LoadSkills(const CompileOptions& options, SkillTable& skills, SourceManager& sm,
                DiagnosticEngine& diags) {
  for (const std::string& dir : options.skill_dirs) skills.LoadDir(dir, sm, diags);
}

// The check half of ParseAndCheck, on a tree already parsed.
void CheckParsed(CheckedSource& out, TaskSetup& setup, const CompileOptions& options,
                 SourceManager& sm, DiagnosticEngine& diags) {
  if (out.syntax_errors && !options.check_after_syntax_errors) return;
  out.check = Check(out.ast, setup.skills, setup.model, sm, diags);
  out.checked = true;
}

CheckedSource ParseOnly(FileId file, SourceManager& sm, DiagnosticEngine& diags) {
  CheckedSource out;
  out.file = file;
  const size_t before = diags.ErrorCount();
  out.ast = Parse(sm, file, diags);
  out.syntax_errors = diags.ErrorCount() > before;
  return out;
}

}  // namespace

std::optional<TaskSetup> LoadTaskSetup(const CompileOptions& options, std::string_view task_text,
                                       SourceManager& sm, DiagnosticEngine& diags) {
  std::optional<RobotModel> model = LoadModel(options, task_text, sm, diags);
  if (!model) return std::nullopt;
  TaskSetup setup{std::move(*model), SkillTable{}};
  LoadSkills(options, setup.skills, sm, diags);
  return setup;
}

CheckedSource ParseAndCheck(FileId file, TaskSetup& setup, const CompileOptions& options,
                            SourceManager& sm, DiagnosticEngine& diags) {
  CheckedSource out = ParseOnly(file, sm, diags);
  CheckParsed(out, setup, options, sm, diags);
  return out;
}

Result<Program> LowerVerified(const CheckedSource& source, const TaskSetup& setup,
                              const SourceManager& sm) {
  Program program = Lower(source.ast, setup.skills, source.check, setup.model, sm);
  auto v = Verify(program);
  if (!v) return Error{"internal error: the lowered program fails verification: " + v.error()};
  return program;
}

std::unique_ptr<CompiledTask> CompileTask(FileId file, const CompileOptions& options,
                                          SourceManager& sm, DiagnosticEngine& diags) {
  auto task = std::make_unique<CompiledTask>();
  using F = CompiledTask::Failure;
  auto fail = [&](F f, std::string why) {
    task->failure = f;
    task->error = std::move(why);
    return std::move(task);
  };
  // Model, parse, skills, check: the order the diagnostics come in.
  std::optional<RobotModel> model = LoadModel(options, sm.File(file).Text(), sm, diags);
  task->source = ParseOnly(file, sm, diags);
  if (!model) return fail(F::Robot, "cannot load the robot model");
  task->setup.emplace(TaskSetup{std::move(*model), SkillTable{}});
  LoadSkills(options, task->setup->skills, sm, diags);
  CheckParsed(task->source, *task->setup, options, sm, diags);
  if (diags.HasErrors())
    return fail(F::Errors,
                fmt::format("{} error{}", diags.ErrorCount(), diags.ErrorCount() == 1 ? "" : "s"));
  if (options.stage == Stage::Check) return task;
  Result<Program> p = LowerVerified(task->source, *task->setup, sm);
  if (!p) return fail(F::Internal, p.error());
  task->program = std::move(*p);
  return task;
}

std::unique_ptr<CompiledTask> CompileTaskFile(const std::string& path,
                                              const CompileOptions& options, SourceManager& sm,
                                              DiagnosticEngine& diags) {
  Result<std::string> text = ReadFile(path);
  if (!text) {
    diags.Emit(DiagId::CliIo, {}, path, text.error());
    auto task = std::make_unique<CompiledTask>();
    task->failure = CompiledTask::Failure::Io;
    task->error = text.error();
    return task;
  }
  return CompileTask(sm.Add(path, std::move(*text)), options, sm, diags);
}

Result<Program> CompileSource(FileId file, const CompileOptions& options, SourceManager& sm,
                              DiagnosticEngine& diags) {
  CompileOptions o = options;
  o.stage = Stage::Program;
  auto task = CompileTask(file, o, sm, diags);
  if (!task->ok()) return Error{task->error};
  return std::move(*task->program);
}

Result<Program> CompileFile(const std::string& path, const CompileOptions& options,
                            SourceManager& sm, DiagnosticEngine& diags) {
  Result<std::string> text = ReadFile(path);
  if (!text) return Error{text.error()};
  return CompileSource(sm.Add(path, std::move(*text)), options, sm, diags);
}

Result<bool> WriteImageFile(const Program& program, const std::string& path) {
  std::vector<uint8_t> bytes = WriteImage(program);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) return Error{fmt::format("cannot write `{}`", path)};
  return true;
}

Result<Program> ReadImageFile(const std::string& path) {
  Result<std::string> text = ReadFile(path, limits::kMaxImageBytes);
  if (!text) return Error{fmt::format("cannot read image `{}`: {}", path, text.error())};
  auto bytes = std::span(reinterpret_cast<const uint8_t*>(text->data()), text->size());
  Result<Program> p = ReadImage(bytes);
  if (!p) return Error{fmt::format("invalid program image `{}`: {}", path, p.error())};
  return p;
}

}  // namespace ilmr
