// BAD-INPUTS S-12, planner-generated scale: the compile pipeline users run
// (`ilmrc compile`: CompileSource — lex, parse, check against moro's model,
// lower, verify) on tasks of N statements, from 4,096 to 524,288 (8.9 MB
// of text; 1,048,576 would be beyond kMaxSourceBytes, 16 MiB, and is
// refused before it is read). Google Benchmark fits the
// complexity (oN: time linear in the statements) and reports its RMS; the
// figures are in bench/README.md.
#include <benchmark/benchmark.h>

#include <string>

#include "bytecode/compile.h"

namespace ilmr {
namespace {

// N statements as a planner writes them: blocks of ten inside `if`s and
// `while`s (one block per ten statements), commands with arguments,
// arithmetic, waits, using 64 variables.
std::string PlannerTask(int statements) {
  std::string out = "// robot: moro\n";
  out.reserve(static_cast<size_t>(statements) * 14);
  for (int i = 0; i < statements; i += 10) {
    const int v = (i / 10) % 64;
    out += (i / 10) % 2 ? "while(v" + std::to_string(v) + " < 0)\n"
                        : "if(v" + std::to_string(v) + " > 1)\n";
    const std::string a = "v" + std::to_string(v);
    out += "  " + a + " = " + a + " + 1\n";
    out += "  speed(0.3)\n";
    out += "  g = goahead(1.5)\n";
    out += "  wait(g)\n";
    out += "  turn(d=-90, c=1)\n";
    out += "  " + a + " = " + a + " * 2 - 1\n";
    out += "  s = sensor(scanner)\n";
    out += "  wait(0.2)\n";
    out += "  gotoxy(1, 2, 90)\n";
    out += (i / 10) % 2 ? "endwhile\n" : "endif\n";
  }
  return out;
}

void BM_CompilePlannerTask(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string text = PlannerTask(n);
  CompileOptions opts;
  opts.robot = "moro";
  for (auto _ : state) {
    SourceManager sm;
    DiagnosticEngine diags;
    auto p = CompileSource(sm.Add("planner.ilmr", text), opts, sm, diags);
    if (!p || diags.HasErrors()) {
      const std::string why = diags.All().empty() ? p.error() : FormatText(sm, diags.All().front());
      state.SkipWithError(("the generated task does not compile: " + why).c_str());
      break;
    }
    benchmark::DoNotOptimize(p->code.data());
  }
  state.SetComplexityN(n);
  state.counters["bytes"] = static_cast<double>(text.size());
  state.counters["statements/s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_CompilePlannerTask)
    ->RangeMultiplier(4)
    ->Range(4096, 1 << 19)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

}  // namespace
}  // namespace ilmr

BENCHMARK_MAIN();
