// What the VM benchmarks (vm_bench.cpp) and the instruction counter
// (icount.cpp) share: scripted commands that only count, a registry of
// them for every catalog command, and programs compiled from ILMR text by
// the real pipeline.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "bytecode/compile.h"
#include "vm/command.h"

namespace ilmr {
namespace {

// Runs until halted and never writes anything: the scheduler's own cost.
// Counts its ticks, so a row can check every command was ticked.
size_t g_ticks = 0;
class Trivial : public Command {
 public:
  CommandStatus Start(CommandContext&) override { return CommandStatus::Running; }
  CommandStatus Tick(CommandContext&) override {
    ++g_ticks;
    return CommandStatus::Running;
  }
  void Halt(CommandContext&) override {}
};

size_t g_instant_starts = 0;
class Instant : public Command {
 public:
  CommandStatus Start(CommandContext&) override {
    ++g_instant_starts;
    return CommandStatus::Done;
  }
  CommandStatus Tick(CommandContext&) override { return CommandStatus::Done; }
  void Halt(CommandContext&) override {}
};

[[maybe_unused]] CommandRegistry BenchRegistry() {
  CommandRegistry r;
  for (const CommandSpec& c : Catalog()) {
    if (c.statement) continue;
    if (c.id == CommandId::Actuator || c.id == CommandId::Sensor) {
      r.Register(c.id, [](const CallSite&) { return std::make_unique<Trivial>(); });
    } else {
      r.Register(c.id, [](const CallSite&) { return std::make_unique<Instant>(); });
    }
  }
  return r;
}

// ILMR source text through the compile pipeline (parse, check against moro,
// lower, verify): the program ilmrc writes and ilmr-run runs. Like ilmr-run,
// the rows load it as verified (Vm::ProgramTrust::Verified) unless they say
// otherwise.
Program Compile(const std::string& text) {
  SourceManager sm;
  DiagnosticEngine diags;
  FileId f = sm.Add("bench.ilmr", text);
  auto p = CompileSource(f, CompileOptions{}, sm, diags);
  if (!p) {
    std::string all = p.error();
    for (const auto& d : diags.All()) all += "\n" + FormatText(sm, d);
    std::fprintf(stderr, "bench program does not compile: %s\n", all.c_str());
    std::abort();
  }
  return std::move(*p);
}

// The virtual-call floor's objects: what ticking a command cannot beat.
struct Tickable {
  virtual ~Tickable() = default;
  virtual int Tick() = 0;
};
// Two classes mixed at run time and Tick kept out of line, so the compiler
// can neither devirtualize the call nor fold the loop.
struct Counting : Tickable {
  __attribute__((noinline)) int Tick() override {
    ++g_ticks;
    return 0;
  }
};
struct Counting2 : Tickable {
  __attribute__((noinline)) int Tick() override {
    ++g_ticks;
    return 1;
  }
};
inline std::unique_ptr<Tickable> MakeTickable(int i) {
  if ((i ^ static_cast<int>(reinterpret_cast<uintptr_t>(&g_ticks) >> 4)) % 97 == 0)
    return std::make_unique<Counting2>();
  return std::make_unique<Counting>();
}

// One block starting n sensors (each runs until halted).
inline std::string CommandsText(int n) {
  std::string t;
  for (int i = 0; i < n; ++i) t += "sensor(scanner)\n";
  return t;
}

}  // namespace
}  // namespace ilmr
