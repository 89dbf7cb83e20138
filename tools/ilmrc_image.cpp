// ilmrc compile (check, lower, write an .ilmrb image) and ilmrc disasm (read,
// verify, print). An image is only written for a task without errors.
#include "tools/ilmrc_image.h"

#include <fmt/format.h>

#include <fstream>

#include "bytecode/disasm.h"
#include "bytecode/image.h"
#include "bytecode/lower.h"
#include "grammar/result.h"

namespace ilmr::tools {
namespace {

void PrintDiags(const SourceManager& sm, const DiagnosticEngine& diags) {
  for (const auto& d : diags.All()) fmt::print(stderr, "{}\n", FormatText(sm, d));
}

std::string DefaultOutput(const std::string& file) {
  size_t slash = file.find_last_of('/');
  size_t dot = file.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return file + ".ilmrb";
  return file.substr(0, dot) + ".ilmrb";
}

}  // namespace

int RunCompile(const DriverOptions& opts, const std::string& file, std::string out) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto task = CompileTaskFile(file, opts, Stage::Program, sm, diags);
  PrintDiags(sm, diags);
  using F = CompiledTask::Failure;
  if (task->failure == F::Io || task->failure == F::Robot) return 2;
  if (task->failure == F::Internal) {
    fmt::print(stderr, "ilmrc: {}\n", task->error);
    return 1;
  }
  if (task->failure == F::Errors) {
    fmt::print(stderr, "ilmrc: {} error{}; no image written\n", diags.ErrorCount(),
               diags.ErrorCount() == 1 ? "" : "s");
    return 1;
  }
  const Program& program = *task->program;
  std::vector<uint8_t> bytes = WriteImage(program);
  if (out.empty()) out = DefaultOutput(file);
  std::ofstream os(out, std::ios::binary);
  os.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  os.close();
  if (!os) {
    diags.Clear();
    diags.Emit(DiagId::CliIo, {}, out, "cannot write the file");
    PrintDiags(sm, diags);
    return 2;
  }
  fmt::print(stderr, "ilmrc: wrote {} ({} bytes, {} blocks, {} call sites)\n", out, bytes.size(),
             program.blocks.size(), program.sites.size());
  return 0;
}

int RunDisasm(const std::string& image) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto text = ReadFile(image);
  if (!text) {
    diags.Emit(DiagId::CliIo, {}, image, text.error());
    PrintDiags(sm, diags);
    return 2;
  }
  // The image is not text: it is registered empty, so that its diagnostics
  // still name the file.
  const FileId file = sm.Add(image, "");
  auto bytes = std::span(reinterpret_cast<const uint8_t*>(text->data()), text->size());
  auto program = ReadImage(bytes);
  if (!program) {
    diags.Emit(DiagId::ImageInvalid, {file, 0, 0}, program.error());
    PrintDiags(sm, diags);
    return 1;
  }
  fmt::print("{}", Disassemble(*program));
  return 0;
}

}  // namespace ilmr::tools
