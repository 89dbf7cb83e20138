// Fuzz target `compile`: source text → parse → check → lower → verify, the
// path of `ilmrc compile`. The first byte picks the robot model. Properties:
// never a crash; a task that compiles without errors verifies, and its image
// reads back as the same program (the checker, lowering, verifier and image
// format agree).
#include <cstddef>
#include <cstdint>
#include <string>

#include "bytecode/compile.h"
#include "bytecode/image.h"
#include "bytecode/verify.h"
#include "fuzz_stack.h"
#include "grammar/limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilmr;
  if (size == 0) return 0;
  const char* robots[] = {"moro", "workpartner", "diffdrive"};
  SourceManager sm;
  DiagnosticEngine diags;
  CompileOptions opts;
  opts.robot = robots[data[0] % 3];
  std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  auto p = CompileSource(sm.Add("fuzz.ilmr", std::move(text)), opts, sm, diags);
  if (diags.All().size() > limits::kMaxDiagnostics + 1) fuzz::Violation("diagnostic cap");
  if (!p) {
    if (!diags.HasErrors() && p.error().find("unknown robot") == std::string::npos)
      fuzz::Violation("compile failed without a diagnostic: " + p.error());
    return 0;
  }
  if (diags.HasErrors()) fuzz::Violation("a program despite errors");
  if (auto v = Verify(*p); !v) fuzz::Violation("lowered program fails Verify: " + v.error());
  auto back = ReadImage(WriteImage(*p));
  if (!back) fuzz::Violation("image of a compiled task refused: " + back.error());
  if (!(*back == *p)) fuzz::Violation("image round trip changed the program");
  return 0;
}
