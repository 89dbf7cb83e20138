// Fuzz target `model`: ROBO.INI text → ParseRobotModel. Properties: never a
// crash; at most kMaxModelWarnings + 1 warnings (the cap); every known
// parameter ends inside its documented range; and the canonical form
// (FormatRobotModel) parses back to a model with the same fingerprint.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_stack.h"
#include "grammar/limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilmr;
  SourceManager sm;
  DiagnosticEngine diags;
  std::string text(reinterpret_cast<const char*>(data), size);
  RobotModel m = ParseRobotModel(sm, sm.Add("fuzz.ini", std::move(text)), diags);
  // The cap: kMaxModelWarnings warnings, then ModelTooManyWarnings and the
  // ModelFileRejected line (too many problems reject the file, M-03).
  if (diags.All().size() > limits::kMaxModelWarnings + 2) fuzz::Violation("warning cap");
  for (const auto& p : KnownParameters()) {
    const double v = m.*p.field;
    if (!std::isfinite(v) || v < p.min || v > p.max)
      fuzz::Violation(std::string(p.name) + " outside its range");
  }
  if (m.default_speed > m.max_speed) fuzz::Violation("default_speed above max_speed");
  DiagnosticEngine again;
  RobotModel back = ParseRobotModel(sm, sm.Add("canonical.ini", FormatRobotModel(m)), again);
  back.source = m.source;
  if (back.Fingerprint() != m.Fingerprint())
    fuzz::Violation("the canonical form does not parse back to the same model:\n" +
                    FormatRobotModel(m) + "---\n" + FormatRobotModel(back));
  return 0;
}
