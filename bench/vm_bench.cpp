// VM benchmarks (issues 3 and 15, "Performance"): scheduler cost per active
// command per tick beside the virtual-call floor, the while loop a user
// writes (the compiler's real output) beside the same loop in Lua 5.4, text
// to running command in a live session with 1,000 active commands, and
// memory per active command and per fiber. Every program here comes from
// ILMR source text through the compile pipeline ilmrc and ilmr-run use
// (bytecode/compile.h). Figures and the commands that reproduce them are in
// bench/README.md.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "bench/bench_support.h"
#include "bytecode/compile.h"
#include "vm/trace.h"
#include "vm/vm.h"
#ifdef ILMR_HAVE_LIVE
#include "tools/live/live_session.h"
#endif
#ifdef ILMR_HAVE_LUA
extern "C" {
#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>
}
#endif

// ---- live heap bytes, for the memory figures ----------------------------------
// GCC flags free() on memory from the replaced operator new as a mismatch;
// here both sides are ours.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
static size_t g_live_bytes = 0;
void* operator new(size_t n) {
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  g_live_bytes += malloc_usable_size(p);
  return p;
}
void operator delete(void* p) noexcept {
  if (p == nullptr) return;
  g_live_bytes -= malloc_usable_size(p);
  std::free(p);
}
void operator delete(void* p, size_t) noexcept {
  operator delete(p);
}

namespace ilmr {
namespace {

void BM_TickPerActiveCommand(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  CommandRegistry reg = BenchRegistry();
  Program p = Compile(CommandsText(n));
  Vm vm(reg);
  vm.Load(p, Vm::ProgramTrust::Verified);
  // At most limits::kMaxCommandStartsPerTick commands start in one tick.
  for (int t = 0; t < n / 64 + 2 && vm.ActiveCommands() < static_cast<size_t>(n); ++t) vm.Tick();
  if (vm.ActiveCommands() != static_cast<size_t>(n)) state.SkipWithError("commands did not start");
  const size_t ticks_before = g_ticks;
  for (auto _ : state) vm.Tick();
  if (g_ticks - ticks_before != state.iterations() * static_cast<size_t>(n))
    state.SkipWithError("not every command was ticked every tick");
  state.counters["per_command"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TickPerActiveCommand)->Arg(1)->Arg(100)->Arg(10000);

// The floor: n heap objects of one class, one virtual call each per pass
// (what ticking a command cannot do with less).
void BM_VirtualCallFloor(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<std::unique_ptr<Tickable>> objs;
  for (int i = 0; i < n; ++i) objs.push_back(MakeTickable(i));
  for (auto _ : state) {
    int sum = 0;
    for (auto& o : objs) sum += o->Tick();
    benchmark::DoNotOptimize(sum);
  }
  state.counters["per_command"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_VirtualCallFloor)->Arg(1)->Arg(100)->Arg(10000);

// ---- the while loop a user writes ----------------------------------------------

constexpr double kLoop = 1e6;

// What the compiler emits for it: the body only computes, so it is inline
// (L: cond; JmpF X; body; Jmp L).
const char* const kLoopText = "i = 0\nwhile(i < 1000000)\ni = i + 1\nendwhile\n";
// A body that needs a block (clear is a command) keeps the forked shape: the
// body is a block forked and joined every iteration.
const char* const kForkedLoopText =
    "z = 0\ni = 0\nwhile(i < 1000000)\ni = i + 1\nclear(z)\nendwhile\n";

// Instructions one iteration executes, from the program: the while block's
// code from its condition to its jump back, plus every block it forks.
uint32_t BlockInstrs(const Program& p, uint32_t b, uint32_t from, uint32_t to) {
  uint32_t n = 0;
  for (uint32_t pc = from; pc < to;) {
    OpCode op = *DecodeOp(p.code[pc]);
    ++n;
    if (op == OpCode::Fork) {
      const uint32_t child = p.code[pc + 1];
      uint32_t end = p.blocks[child].entry;
      while (*DecodeOp(p.code[end]) != OpCode::End) end += InstrWords(*DecodeOp(p.code[end]));
      n += BlockInstrs(p, child, p.blocks[child].entry, end + 1);
    }
    if (op == OpCode::End) break;
    pc += InstrWords(op);
  }
  (void)b;
  return n;
}
uint32_t InstrsPerIteration(const Program& p) {
  for (uint32_t b = 0; b < p.blocks.size(); ++b) {
    if (p.blocks[b].kind != BlockKind::While) continue;
    uint32_t pc = p.blocks[b].entry;
    if (*DecodeOp(p.code[pc]) == OpCode::Reset) pc += 2;
    const uint32_t head = pc;
    for (uint32_t q = head;;) {
      OpCode op = *DecodeOp(p.code[q]);
      if (op == OpCode::Jmp && p.code[q + 1] == head) return BlockInstrs(p, b, head, q + 2);
      q += InstrWords(op);
    }
  }
  return 0;
}

// ilmr-run's sink before issue 15: it wanted every event (it counts commands
// and notes, and --events writes them all).
class CountingSink : public TraceSink {
 public:
  void OnEvent(const Event& e) override {
    ++n;
    benchmark::DoNotOptimize(e.subject.data());
  }
  size_t n = 0;
};

void RunLoop(benchmark::State& state, const char* text, uint32_t budget, TraceSink* sink,
             Vm::ProgramTrust trust = Vm::ProgramTrust::Verified) {
  CommandRegistry reg = BenchRegistry();
  const Program p = Compile(text);
  const auto i = static_cast<uint32_t>(std::find(p.variables.begin(), p.variables.end(), "i") -
                                       p.variables.begin());
  VmConfig cfg;
  cfg.instructions_per_tick = budget;
  for (auto _ : state) {
    Vm vm(reg, cfg);
    vm.SetTrace(sink);
    vm.Load(p, trust);
    vm.Run(UINT64_MAX);
    if (vm.Variable(i).Get(Field::Value) != kLoop) state.SkipWithError("loop did not finish");
  }
  double iters = static_cast<double>(state.iterations()) * kLoop;
  state.counters["iterations"] = benchmark::Counter(iters, benchmark::Counter::kIsRate);
  state.counters["instrs_per_iter"] = InstrsPerIteration(p);
  state.counters["instructions"] =
      benchmark::Counter(iters * InstrsPerIteration(p), benchmark::Counter::kIsRate);
}

void BM_WhileCompiled(benchmark::State& state) {
  RunLoop(state, kLoopText, limits::kInstructionsPerTick, nullptr);
}
BENCHMARK(BM_WhileCompiled)->Unit(benchmark::kMillisecond);

// The same program run as an unverified one (every check in the dispatch
// loop): what dropping the checks the verifier proves gains.
void BM_WhileCompiledChecked(benchmark::State& state) {
  RunLoop(state, kLoopText, limits::kInstructionsPerTick, nullptr, Vm::ProgramTrust::Unverified);
}
BENCHMARK(BM_WhileCompiledChecked)->Unit(benchmark::kMillisecond);

void BM_WhileCompiledNoBudget(benchmark::State& state) {
  RunLoop(state, kLoopText, UINT32_MAX, nullptr);
}
BENCHMARK(BM_WhileCompiledNoBudget)->Unit(benchmark::kMillisecond);

void BM_WhileForkedBody(benchmark::State& state) {
  RunLoop(state, kForkedLoopText, limits::kInstructionsPerTick, nullptr);
}
BENCHMARK(BM_WhileForkedBody)->Unit(benchmark::kMillisecond);

// The same loop with a sink that takes every event (every store, every
// block): what an always-on trace costs.
void BM_WhileCompiledEveryEvent(benchmark::State& state) {
  CountingSink sink;
  RunLoop(state, kLoopText, limits::kInstructionsPerTick, &sink);
}
BENCHMARK(BM_WhileCompiledEveryEvent)->Unit(benchmark::kMillisecond);

#ifdef ILMR_HAVE_LUA
void RunLua(benchmark::State& state, const char* chunk) {
  lua_State* L = luaL_newstate();
  luaL_openlibs(L);
  for (auto _ : state) {
    if (luaL_dostring(L, chunk) != LUA_OK) state.SkipWithError(lua_tostring(L, -1));
  }
  lua_close(L);
  state.counters["iterations"] = benchmark::Counter(static_cast<double>(state.iterations()) * kLoop,
                                                    benchmark::Counter::kIsRate);
}
// Global i: ILMR's variables are global too.
void BM_LuaWhileGlobal(benchmark::State& state) {
  RunLua(state, "i = 0 while i < 1000000 do i = i + 1 end");
}
BENCHMARK(BM_LuaWhileGlobal)->Unit(benchmark::kMillisecond);
void BM_LuaWhileLocal(benchmark::State& state) {
  RunLua(state, "local i = 0 while i < 1000000 do i = i + 1 end");
}
BENCHMARK(BM_LuaWhileLocal)->Unit(benchmark::kMillisecond);
#endif

// ---- memory --------------------------------------------------------------------

// Heap bytes a compiled program keeps per statement of `line`: the program
// of n copies less the program of one, over n - 1 (the call site, its args,
// its code words; the pools are shared).
double ProgramBytesPer(const std::string& line, int n) {
  Compile(line);  // warm whatever the pipeline caches once
  size_t before = g_live_bytes;
  double one, many;
  {
    Program p = Compile(line);
    one = static_cast<double>(g_live_bytes - before);
  }
  before = g_live_bytes;
  {
    std::string t;
    for (int i = 0; i < n; ++i) t += line;
    Program p = Compile(t);
    many = static_cast<double>(g_live_bytes - before);
  }
  return (many - one) / (n - 1);
}

// What an idle running command costs: the VM's record, the command object,
// its evaluated args (heap bytes after the tick that starts them), and the
// call site the program holds for it.
void BM_MemoryPerActiveCommand(benchmark::State& state) {
  const int n = 10000;
  CommandRegistry reg = BenchRegistry();
  Program p = Compile(CommandsText(n));
  double per = 0;
  for (auto _ : state) {
    Vm vm(reg);
    vm.Load(p);
    size_t before = g_live_bytes;
    // The ticks that start them (limits::kMaxCommandStartsPerTick a tick).
    for (int t = 0; t < n / 64 + 2 && vm.ActiveCommands() < static_cast<size_t>(n); ++t) vm.Tick();
    if (vm.ActiveCommands() != static_cast<size_t>(n))
      state.SkipWithError("commands did not start");
    per = static_cast<double>(g_live_bytes - before) / n;
  }
  const double site = ProgramBytesPer("sensor(scanner)\n", n);
  state.counters["vm_bytes_per_command"] = per;
  state.counters["site_bytes_per_command"] = site;
  state.counters["bytes_per_command"] = per + site;
}
BENCHMARK(BM_MemoryPerActiveCommand)->Iterations(1);

// A block waiting: the Fiber and its value stack (heap bytes after the tick
// that starts them), and its block in the program.
void BM_MemoryPerFiber(benchmark::State& state) {
  const int n = 10000;
  std::string text;
  for (int i = 0; i < n; ++i) text += "wait(100)\n\n";
  Program p = Compile(text);
  CommandRegistry reg = BenchRegistry();
  double per = 0;
  for (auto _ : state) {
    Vm vm(reg);
    vm.Load(p);
    size_t before = g_live_bytes;
    vm.Tick();
    if (vm.LiveFibers() != static_cast<size_t>(n + 1)) state.SkipWithError("fibers did not start");
    per = static_cast<double>(g_live_bytes - before) / n;
  }
  state.counters["bytes_per_fiber"] = per;
  state.counters["program_bytes_per_block"] = ProgramBytesPer("wait(100)\n\n", n);
}
BENCHMARK(BM_MemoryPerFiber)->Iterations(1);

// ---- text to running command ---------------------------------------------------

#ifdef ILMR_HAVE_LIVE
RobotModel Moro() {
  SourceManager sm;
  DiagnosticEngine d;
  return LoadRobotModel("moro", sm, d).value_or(RobotModel{});
}

// 1,000 sensors running in one live session, then one line per iteration:
// Feed (parse, check, LowerAppend, hand to the VM) and the tick that starts
// it. The line is speed(0.3), a command that starts and ends at once.
void TextToRunning(benchmark::State& state, bool with_tick) {
  CommandRegistry reg = BenchRegistry();
  LiveSession live(reg, Moro(), SkillTable{});
  for (int i = 0; i < 1000; ++i) live.Feed("sensor(scanner)");
  // At most limits::kMaxCommandStartsPerTick (256) start a tick.
  for (int i = 0; i < 100 && live.Machine().ActiveCommands() < 1000; ++i) live.Tick();
  if (live.Machine().ActiveCommands() != 1000)
    state.SkipWithError("the 1,000 commands did not start");
  size_t starts = g_instant_starts;
  // Timed by hand (UseManualTime) rather than with Pause/ResumeTiming, which
  // cost more than a microsecond a call here: two clock reads around what
  // the row measures.
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    LineResult r = live.Feed("speed(0.3)");
    if (!with_tick)
      state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
    if (r.status != LineStatus::Accepted) state.SkipWithError(r.message.c_str());
    live.Tick();
    if (with_tick) state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  if (g_instant_starts - starts != static_cast<size_t>(state.iterations()))
    state.SkipWithError("not every line started its command");
}
void BM_TextToRunningFeed(benchmark::State& state) {
  TextToRunning(state, false);
}
BENCHMARK(BM_TextToRunningFeed)->Iterations(2000)->UseManualTime()->Unit(benchmark::kMicrosecond);
void BM_TextToRunningFeedAndTick(benchmark::State& state) {
  TextToRunning(state, true);
}
BENCHMARK(BM_TextToRunningFeedAndTick)
    ->Iterations(2000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
#endif

#ifdef ILMR_HAVE_LUA
// The peer: one line of Lua text to a running call, `luaL_loadstring` (lex,
// parse, compile) and `lua_pcall` of `speed(0.3)` with `speed` a C function.
int LuaSpeed(lua_State* L) {
  benchmark::DoNotOptimize(luaL_checknumber(L, 1));
  ++g_instant_starts;
  return 0;
}
void BM_LuaLoadStringCall(benchmark::State& state) {
  lua_State* L = luaL_newstate();
  luaL_openlibs(L);
  lua_register(L, "speed", LuaSpeed);
  for (auto _ : state) {
    if (luaL_loadstring(L, "speed(0.3)") != LUA_OK || lua_pcall(L, 0, 0, 0) != LUA_OK)
      state.SkipWithError(lua_tostring(L, -1));
  }
  lua_close(L);
}
BENCHMARK(BM_LuaLoadStringCall)->Unit(benchmark::kMicrosecond);
#endif

}  // namespace
}  // namespace ilmr

BENCHMARK_MAIN();
