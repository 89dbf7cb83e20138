// CompileFile and the image-file helpers (see compile.h).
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
#include "hal/robot_model.h"

namespace ilmr {

Result<Program> CompileSource(FileId file, const CompileOptions& options, SourceManager& sm,
                              DiagnosticEngine& diags) {
  std::string robot = options.robot;
  if (robot.empty()) robot = LeadingDirective(sm.File(file).Text(), "robot");
  if (robot.empty()) robot = "moro";
  std::optional<RobotModel> model = LoadRobotModel(robot, sm, diags);
  if (!model) return Error{fmt::format("unknown robot `{}`", robot)};
  Ast task = Parse(sm, file, diags);
  SkillTable skills;
  for (const std::string& dir : options.skill_dirs) skills.LoadDir(dir, sm, diags);
  if (diags.HasErrors()) return Error{fmt::format("{} errors", diags.ErrorCount())};
  CheckResult check = Check(task, skills, *model, sm, diags);
  if (diags.HasErrors()) return Error{fmt::format("{} errors", diags.ErrorCount())};
  Program program = Lower(task, skills, check, *model, sm);
  auto v = Verify(program);
  if (!v) return Error{"internal error: the lowered program fails verification: " + v.error()};
  return program;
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
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{fmt::format("cannot read image `{}`: cannot open the file", path)};
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || static_cast<size_t>(size) > limits::kMaxImageBytes) {
    return Error{fmt::format("invalid program image `{}`: larger than {} bytes", path,
                             limits::kMaxImageBytes)};
  }
  in.seekg(0);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  in.read(reinterpret_cast<char*>(bytes.data()), size);
  if (!in) return Error{fmt::format("cannot read image `{}`: read failed", path)};
  Result<Program> p = ReadImage(bytes);
  if (!p) return Error{fmt::format("invalid program image `{}`: {}", path, p.error())};
  return p;
}

}  // namespace ilmr
