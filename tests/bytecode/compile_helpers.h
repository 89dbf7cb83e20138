// Compiling source text for the bytecode tests: parse, check against the
// file's robot (`// robot: NAME`, default moro) with stdlib_skills/, lower.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "bytecode/compile.h"

namespace ilmr::testing {

inline CompileOptions StdlibOptions() {
  CompileOptions o;
  o.skill_dirs = {std::string(ILMR_SOURCE_DIR) + "/stdlib_skills"};
  return o;
}

// The lowered program; fails the test (and returns an empty Program) when the
// text does not compile, printing the diagnostics.
inline Program CompileText(const std::string& text, const std::string& name = "t.ilmr") {
  SourceManager sm;
  DiagnosticEngine diags;
  FileId f = sm.Add(name, text);
  auto p = CompileSource(f, StdlibOptions(), sm, diags);
  if (!p) {
    std::string all;
    for (const auto& d : diags.All()) all += FormatText(sm, d) + "\n";
    ADD_FAILURE() << p.error() << "\n" << all;
    return Program{};
  }
  return *p;
}

}  // namespace ilmr::testing
