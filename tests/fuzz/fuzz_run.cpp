// Fuzz target `run`: source text → compile → run on the simulator for a
// bounded virtual time (400 ticks), the path of `ilmr-run TASK`. The first
// byte picks the robot model and the world. Properties: never a crash or
// hang; no non-finite or out-of-limits drive command reaches the HAL.
#include <cstddef>
#include <cstdint>
#include <string>

#include "bytecode/compile.h"
#include "fuzz_stack.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilmr;
  if (size == 0 || size > 4096) return 0;
  const char* robots[] = {"moro", "workpartner", "diffdrive"};
  SourceManager sm;
  DiagnosticEngine diags;
  CompileOptions opts;
  opts.robot = robots[data[0] % 3];
  std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  auto p = CompileSource(sm.Add("fuzz.ilmr", std::move(text)), opts, sm, diags);
  if (!p) return 0;
  fuzz::RunBounded(*p, fuzz::Model(data[0] % 3), fuzz::World(data[0] / 3), 400);
  return 0;
}
