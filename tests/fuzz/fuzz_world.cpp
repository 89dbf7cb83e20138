// Fuzz target `world`: world text → ParseWorld, then one simulator step and
// a scan in it. Properties: never a crash or hang; every coordinate of the
// parsed world is finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_stack.h"

namespace {
bool Finite(ilmr::sim::Vec2 p) {
  return std::isfinite(p.x) && std::isfinite(p.y);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilmr;
  SourceManager sm;
  DiagnosticEngine diags;
  std::string text(reinterpret_cast<const char*>(data), size);
  sim::World w = sim::ParseWorld(sm, sm.Add("fuzz.world", std::move(text)), diags);
  if (!std::isfinite(w.start.x) || !std::isfinite(w.start.y) || !std::isfinite(w.start.h))
    fuzz::Violation("non-finite start pose");
  for (const auto& s : w.Obstacles()) {
    if (!Finite(s.a) || !Finite(s.b)) fuzz::Violation("non-finite obstacle");
  }
  // Bounded work per input: the simulator on small worlds only (large ones
  // are the world limits' business, issue 10 defect 12).
  if (w.Obstacles().size() > 200) return 0;
  sim::Simulator simulator(w, fuzz::Model(size), sim::SimConfig{.seed = 1});
  simulator.Advance(0.2);
  return 0;
}
