// A VM under test: a hand-assembled (or lowered) Program, the scripted
// doubles of fakes.h, a trace recorder, and queries on the recorded events.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "tests/vm/fakes.h"
#include "vm/trace.h"
#include "vm/vm.h"

namespace ilmr::test {

struct Harness {
  Script script;
  CommandRegistry registry = FakeRegistry(script);
  TraceRecorder trace;
  Program program;
  std::unique_ptr<Vm> vm;

  explicit Harness(Program p, VmConfig config = {}) : program(std::move(p)) {
    vm = std::make_unique<Vm>(registry, config);
    vm->SetTrace(&trace);
  }
  void Load() { vm->Load(program); }
  bool Run(uint64_t max_ticks = 100000) {
    if (vm->TickCount() == 0 && !vm->Finished()) Load();
    return vm->Run(max_ticks);
  }
  const VarFields& Var(const std::string& name) const {
    auto i = vm->FindVariable(name);
    EXPECT_TRUE(i.has_value()) << "no variable " << name;
    return vm->Variable(i.value_or(0));
  }
  double Value(const std::string& name) const { return Var(name).Get(Field::Value); }
  // Tick of the n-th (0-based) event of `kind` whose subject is `subject`
  // (any subject when empty); UINT64_MAX when there is none.
  uint64_t TickOf(EventKind kind, const std::string& subject = "", int n = 0) const {
    for (const Event& e : trace.Events()) {
      if (e.kind != kind || (!subject.empty() && e.subject != subject)) continue;
      if (n-- == 0) return e.tick;
    }
    return UINT64_MAX;
  }
  int Count(EventKind kind, const std::string& subject = "") const {
    int n = 0;
    for (const Event& e : trace.Events())
      if (e.kind == kind && (subject.empty() || e.subject == subject)) ++n;
    return n;
  }
  std::string Text() const { return FormatTraceText(trace.Events()); }
  bool Logged(const std::string& line) const {
    for (const auto& l : script.log)
      if (l == line) return true;
    return false;
  }
};

}  // namespace ilmr::test
