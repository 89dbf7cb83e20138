// Whole-file conveniences for the CLI (`ilmrc compile`, `ilmrc disasm`) and
// the tests: source file to verified Program (parse, load the robot model and
// skill libraries, check, lower, verify), and image files to and from disk.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bytecode/program.h"
#include "grammar/diagnostics.h"
#include "grammar/result.h"
#include "grammar/source.h"

namespace ilmr {

struct CompileOptions {
  // `--robot NAME|FILE`; empty: the file's `// robot: NAME` comment, else moro.
  std::string robot;
  // `--skills DIR`, in order; each is loaded into the skill table.
  std::vector<std::string> skill_dirs;
};

// Compiles `path`. Diagnostics (parse, model, check) go to `diags`; on any
// error the result is an Error saying how many there were.
Result<Program> CompileFile(const std::string& path, const CompileOptions& options,
                            SourceManager& sm, DiagnosticEngine& diags);
// The same for source text already in `sm` as `file`.
Result<Program> CompileSource(FileId file, const CompileOptions& options, SourceManager& sm,
                              DiagnosticEngine& diags);

// Writes WriteImage(program) to `path`.
Result<bool> WriteImageFile(const Program& program, const std::string& path);
// Reads, parses and verifies an image file; the error names the file.
Result<Program> ReadImageFile(const std::string& path);

}  // namespace ilmr
