// Helpers shared by the simulator tests: bundled robots and worlds, parsed
// once per call with their diagnostics checked.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "model/robot_model.h"
#include "simulator/simulator.h"
#include "simulator/world.h"

namespace ilmr::sim::testing {

inline RobotModel Robot(const std::string& name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto m = LoadRobotModel(name, sm, diags);
  EXPECT_TRUE(m.has_value()) << name;
  return m ? *m : DefaultRobotModel();
}

inline World BundledWorld(const std::string& name) {
  SourceManager sm;
  DiagnosticEngine diags;
  auto w = LoadWorld(name, sm, diags);
  EXPECT_TRUE(w.has_value()) << name;
  EXPECT_EQ(diags.WarningCount() + diags.ErrorCount(), 0u) << name;
  return w ? *w : World{};
}

// A world from text, with its diagnostics.
inline World WorldFromText(const std::string& text, SourceManager& sm, DiagnosticEngine& diags,
                           const std::string& name = "test.world") {
  return ParseWorld(sm, sm.Add(name, text), diags);
}

inline bool HasDiag(const DiagnosticEngine& d, DiagId id) {
  for (const Diagnostic& x : d.All()) {
    if (x.id == id) return true;
  }
  return false;
}

}  // namespace ilmr::sim::testing
