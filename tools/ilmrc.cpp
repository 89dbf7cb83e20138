// ilmrc: lint, inspect and compile ILMR task files.
//   ilmrc check   [--robot NAME|FILE] [--skills DIR]... [--format text|json] FILE...
//   ilmrc ast     FILE
//   ilmrc compile [--robot NAME|FILE] [--skills DIR]... FILE -o OUT.ilmrb
//   ilmrc disasm  FILE.ilmrb
// Exit status: 0 no errors, 1 errors in the input, 2 usage or I/O errors.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "frontend/ast_dump.h"
#include "frontend/parser.h"
#include "grammar/result.h"
#include "model/robot_model.h"
#include "tools/cli_checks.h"
#include "tools/ilmrc_driver.h"
#include "tools/ilmrc_image.h"

namespace ilmr::tools {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitErrors = 1;
constexpr int kExitUsage = 2;

enum class Format { Text, Json };

void AddTaskOptions(CLI::App* cmd, DriverOptions& opts) {
  cmd->add_option("--robot", opts.robot,
                  "robot model: a bundled name (" + tools::NameList(BundledRobotNames()) +
                      ") or a ROBO.INI file; default: the task's `// robot: NAME` comment, else " +
                      std::string(kDefaultRobot));
  // One folder per --skills, so `--skills DIR FILE` leaves FILE a task.
  cmd->add_option("--skills", opts.skill_dirs,
                  "a folder of skill files (*.ilmr) to load after stdlib_skills/; repeatable")
      ->allow_extra_args(false);
  cmd->add_flag("!--no-stdlib", opts.stdlib, "do not load the bundled skills of stdlib_skills/");
}

void Print(const SourceManager& sm, const DiagnosticEngine& diags, Format format) {
  if (format == Format::Text) {
    for (const auto& d : diags.All()) fmt::print("{}\n", FormatText(sm, d));
    return;
  }
  fmt::print("{}\n", FormatJsonArray(sm, diags.All()));
}

int RunCheck(const DriverOptions& opts, const std::vector<std::string>& files, Format format) {
  SourceManager sm;
  DiagnosticEngine diags;
  bool io_error = false;
  for (const auto& path : files) {
    auto task = CompileTaskFile(path, opts, ilmr::Stage::Check, sm, diags);
    using F = CompiledTask::Failure;
    io_error = io_error || task->failure == F::Io || task->failure == F::Robot;
  }
  Print(sm, diags, format);
  fmt::print(stderr, "ilmrc: checked {} file{}: {} error{}, {} warning{}\n", files.size(),
             files.size() == 1 ? "" : "s", diags.ErrorCount(), diags.ErrorCount() == 1 ? "" : "s",
             diags.WarningCount(), diags.WarningCount() == 1 ? "" : "s");
  if (io_error) return kExitUsage;
  return diags.HasErrors() ? kExitErrors : kExitOk;
}

int RunAst(const std::string& path) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto text = ReadFile(path);
  if (!text) {
    diags.Emit(DiagId::CliIo, {}, path, text.error());
    Print(sm, diags, Format::Text);
    return kExitUsage;
  }
  FileId file = sm.Add(path, std::move(*text));
  Ast ast = Parse(sm, file, diags);
  fmt::print("{}", DumpAst(sm, ast));
  for (const auto& d : diags.All()) fmt::print(stderr, "{}\n", FormatText(sm, d));
  return diags.HasErrors() ? kExitErrors : kExitOk;
}

}  // namespace
}  // namespace ilmr::tools

namespace {

int Main(int argc, char** argv) {
  using namespace ilmr::tools;
  CLI::App app{
      "ilmrc: check, inspect and compile ILMR task files (Intermediate Language for Mobile "
      "Robots).\nDiagnostics print as `file:line:col: error|warning|note: message [Id]`.\n"
      "Exit status: 0 no errors, 1 errors in the input, 2 usage or I/O errors."};
  app.set_version_flag("--version", "ilmrc 0.1.0");
  app.require_subcommand(1);

  DriverOptions opts;
  std::vector<std::string> files;
  std::string format_name = "text";
  auto* check = app.add_subcommand("check",
                                   "check task files against the grammar, the command "
                                   "catalog and the robot model; nothing runs");
  AddTaskOptions(check, opts);
  check
      ->add_option("--format", format_name,
                   "output form: text (one line per diagnostic) or json "
                   "(an array of objects)")
      ->check(CLI::IsMember({"text", "json"}));
  check->add_option("FILE", files, "task files")->required();

  std::string ast_file;
  auto* ast = app.add_subcommand("ast", "print the syntax tree of a task file");
  ast->add_option("FILE", ast_file, "task file")->required();

  std::string compile_file, out_file;
  auto* compile =
      app.add_subcommand("compile", "check a task and write its program image (.ilmrb)");
  AddTaskOptions(compile, opts);
  compile->add_option("FILE", compile_file, "task file")->required();
  compile->add_option("-o,--output", out_file, "image to write (default: FILE with .ilmrb)");

  std::string image_file;
  auto* disasm = app.add_subcommand("disasm", "verify a program image and print its disassembly");
  disasm->add_option("FILE", image_file, ".ilmrb image")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (*check) return RunCheck(opts, files, format_name == "json" ? Format::Json : Format::Text);
  if (*ast) return RunAst(ast_file);
  if (*compile) return RunCompile(opts, compile_file, out_file);
  if (*disasm) return RunDisasm(image_file);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  return ilmr::tools::RunGuarded("ilmrc", Main, argc, argv);
}
