// VM benchmarks (issue 3, "Performance"): scheduler cost per active command
// per tick, a pure arithmetic while loop beside the same loop in Lua 5.4,
// text to running command in a live session with 1,000 active commands,
// and memory per active command and per fiber. Figures and the commands
// that reproduce them are in bench/README.md.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cstdlib>
#include <memory>
#include <new>
#include <string>

#include "tests/vm/asm_helper.h"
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

using test::Asm;

// Runs until halted and never writes anything: the scheduler's own cost.
class Trivial : public Command {
 public:
  CommandStatus Start(CommandContext&) override { return CommandStatus::Running; }
  CommandStatus Tick(CommandContext&) override { return CommandStatus::Running; }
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

CommandRegistry BenchRegistry() {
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

// One block starting n trivial commands.
Program Commands(int n) {
  Asm a;
  uint32_t b = a.TopBlock(1);
  for (int i = 0; i < n; ++i) a.Cmd(b, CommandId::Actuator, 1, "", {}, "actuator(a)");
  a.End(b);
  return a.Finish();
}

void BM_TickPerActiveCommand(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  CommandRegistry reg = BenchRegistry();
  Program p = Commands(n);
  Vm vm(reg);
  vm.Load(p);
  vm.Tick();
  if (vm.ActiveCommands() != static_cast<size_t>(n)) state.SkipWithError("commands did not start");
  for (auto _ : state) vm.Tick();
  state.counters["per_command"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TickPerActiveCommand)->Arg(1)->Arg(100)->Arg(10000);

// ---- the arithmetic while loop -----------------------------------------------

constexpr double kLoop = 1e6;

// The lowering's shape (bytecode/README.md): the while forks and joins its
// body block each iteration. 12 instructions per iteration.
Program LoweredWhile() {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Assign(b, "i", 0);
  uint32_t body = a.While(b, 2, a.Compare("i", OpCode::Lt, kLoop));
  a.AddTo(body, "i", 1);
  a.End(body);
  a.End(b);
  return a.Finish();
}

// The same loop in one block: L: i < N; JmpF X; i = i + 1; Jmp L.
// 9 instructions per iteration: the dispatch loop alone.
Program InlineWhile() {
  Asm a;
  uint32_t b = a.TopBlock(1);
  a.Assign(b, "i", 0);
  uint32_t top = a.Here(b);
  a.Compare("i", OpCode::Lt, kLoop)(a, b);
  uint32_t out = a.Jump(b, OpCode::JmpF, 0);
  a.AddTo(b, "i", 1);
  a.Jump(b, OpCode::Jmp, top);
  a.Patch(b, out, a.Here(b));
  a.End(b);
  return a.Finish();
}

void RunLoop(benchmark::State& state, const Program& p, double instrs_per_iter, uint32_t budget) {
  CommandRegistry reg = BenchRegistry();
  VmConfig cfg;
  cfg.instructions_per_tick = budget;
  for (auto _ : state) {
    Vm vm(reg, cfg);
    vm.Load(p);
    vm.Run(UINT64_MAX);
    if (vm.Variable(0).Get(Field::Value) != kLoop) state.SkipWithError("loop did not finish");
  }
  double iters = static_cast<double>(state.iterations()) * kLoop;
  state.counters["iterations"] = benchmark::Counter(iters, benchmark::Counter::kIsRate);
  state.counters["instructions"] =
      benchmark::Counter(iters * instrs_per_iter, benchmark::Counter::kIsRate);
}

void BM_WhileLowered(benchmark::State& state) {
  RunLoop(state, LoweredWhile(), 12, limits::kInstructionsPerTick);
}
BENCHMARK(BM_WhileLowered)->Unit(benchmark::kMillisecond);

void BM_WhileInline(benchmark::State& state) {
  RunLoop(state, InlineWhile(), 9, limits::kInstructionsPerTick);
}
BENCHMARK(BM_WhileInline)->Unit(benchmark::kMillisecond);

void BM_WhileInlineNoBudget(benchmark::State& state) {
  RunLoop(state, InlineWhile(), 9, UINT32_MAX);
}
BENCHMARK(BM_WhileInlineNoBudget)->Unit(benchmark::kMillisecond);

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

void BM_MemoryPerActiveCommand(benchmark::State& state) {
  const int n = 10000;
  CommandRegistry reg = BenchRegistry();
  Program p = Commands(n);
  double per = 0;
  for (auto _ : state) {
    Vm vm(reg);
    vm.Load(p);
    size_t before = g_live_bytes;
    vm.Tick();
    per = static_cast<double>(g_live_bytes - before) / n;
  }
  state.counters["bytes_per_command"] = per;
}
BENCHMARK(BM_MemoryPerActiveCommand)->Iterations(1);

void BM_MemoryPerFiber(benchmark::State& state) {
  const int n = 10000;
  Asm a;
  for (int i = 0; i < n; ++i) {
    uint32_t b = a.TopBlock(1);
    a.WaitT(b, 100);
    a.End(b);
  }
  Program p = a.Finish();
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
  live.Tick();
  if (live.Machine().ActiveCommands() != 1000)
    state.SkipWithError("the 1,000 commands did not start");
  size_t starts = g_instant_starts;
  for (auto _ : state) {
    LineResult r = live.Feed("speed(0.3)");
    if (r.status != LineStatus::Accepted) state.SkipWithError(r.message.c_str());
    if (!with_tick) state.PauseTiming();
    live.Tick();
    if (!with_tick) state.ResumeTiming();
  }
  if (g_instant_starts - starts != static_cast<size_t>(state.iterations()))
    state.SkipWithError("not every line started its command");
}
void BM_TextToRunningFeed(benchmark::State& state) {
  TextToRunning(state, false);
}
BENCHMARK(BM_TextToRunningFeed)->Iterations(2000)->Unit(benchmark::kMicrosecond);
void BM_TextToRunningFeedAndTick(benchmark::State& state) {
  TextToRunning(state, true);
}
BENCHMARK(BM_TextToRunningFeedAndTick)->Iterations(2000)->Unit(benchmark::kMicrosecond);
#endif

}  // namespace
}  // namespace ilmr

BENCHMARK_MAIN();
