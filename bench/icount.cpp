// Instruction counts that do not move with the machine's load (issue 15):
// one row per run, its measured region between CALLGRIND_TOGGLE_COLLECT
// marks, run by bench/callgrind.sh under `valgrind --tool=callgrind
// --collect-atstart=no`, which divides the region's instructions (Ir) by
// the units this program prints. Outside valgrind the marks do nothing.
//   ilmr_icount tick        100 ticks of 10,000 idle commands  (unit: command-tick)
//   ilmr_icount floor       100 passes of 10,000 virtual calls (unit: call)
//   ilmr_icount loop        the compiled while(i < 1e6) loop   (unit: iteration)
//   ilmr_icount loop_checked  the same loaded unverified (every check) (unit: iteration)
//   ilmr_icount feed        1,000 Feed("speed(0.3)") with 1,000 active (unit: line)
//   ilmr_icount lua_global  Lua 5.4, i = 0 while i < 1e6 ...   (unit: iteration)
//   ilmr_icount lua_local   the same with local i              (unit: iteration)
//   ilmr_icount lua_line    1,000 luaL_loadstring + pcall of speed(0.3) (unit: line)
//   ilmr_icount scan        640 scans in the office world, 64 poses (unit: scan)
//   ilmr_icount sim         the simulator in the office world, 20 s driving a
//                           circle, scanner on (unit: simulated second)
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_support.h"
#include "vm/vm.h"
#ifdef ILMR_HAVE_LIVE
#include "tools/live/live_session.h"
#endif
#ifdef ILMR_HAVE_SIM
#include "simulator/scanner.h"
#include "simulator/simulator.h"
#include "simulator/world.h"
#endif
#ifdef ILMR_HAVE_LUA
extern "C" {
#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>
}
#endif

namespace ilmr {
namespace {

// The rows: what each measures and its unit (the header comment's table).
struct RowInfo {
  const char* name;
  const char* what;
};
constexpr RowInfo kRows[] = {
    {"tick", "100 ticks of 10,000 idle commands (unit: command-tick)"},
    {"floor", "100 passes of 10,000 virtual calls (unit: call)"},
    {"loop", "the compiled while(i < 1e6) loop, loaded verified (unit: iteration)"},
    {"loop_checked", "the same loaded unverified, every check (unit: iteration)"},
    {"feed", "1,000 Feed(\"speed(0.3)\") with 1,000 active (unit: line)"},
    {"lua_global", "Lua 5.4, i = 0 while i < 1e6 ... (unit: iteration)"},
    {"lua_local", "the same with local i (unit: iteration)"},
    {"lua_line", "1,000 luaL_loadstring + pcall of speed(0.3) (unit: line)"},
    {"scan", "640 scans in the office world from 64 poses (unit: scan)"},
    {"sim", "the simulator, office world, 20 s driving a circle, scanner on (unit: simulated s)"},
};

bool KnownRow(const std::string& row) {
  for (const RowInfo& r : kRows)
    if (row == r.name) return true;
  return false;
}

std::string Usage() {
  std::string out =
      "usage: ilmr_icount ROW\n"
      "Runs one row with its measured region between callgrind marks and prints\n"
      "`units N`; bench/callgrind.sh runs it under valgrind --tool=callgrind\n"
      "--collect-atstart=no and divides the region's instructions by N.\n"
      "Rows (feed needs the live interpreter, lua_* Lua 5.4, where built):\n";
  for (const RowInfo& r : kRows) out += std::string("  ") + r.name + "  " + r.what + "\n";
  return out;
}

int Main(const std::string& row) {
  CommandRegistry reg = BenchRegistry();
  double units = 0;
  if (row == "tick") {
    Program p = Compile(CommandsText(10000));
    Vm vm(reg);
    vm.Load(p, Vm::ProgramTrust::Verified);
    // At most limits::kMaxCommandStartsPerTick commands start a tick: tick
    // until all 10,000 run (and once more, so none is in its start tick),
    // so the measured ticks start nothing.
    for (int i = 0; i < 1000 && vm.ActiveCommands() < 10000; ++i) vm.Tick();
    vm.Tick();
    if (vm.ActiveCommands() != 10000) return 1;
    CALLGRIND_TOGGLE_COLLECT;
    for (int i = 0; i < 100; ++i) vm.Tick();
    CALLGRIND_TOGGLE_COLLECT;
    if (vm.ActiveCommands() != 10000) return 1;
    units = 100.0 * 10000;
  } else if (row == "floor") {
    std::vector<std::unique_ptr<Tickable>> objs;
    for (int i = 0; i < 10000; ++i) objs.push_back(MakeTickable(i));
    int sum = 0;
    CALLGRIND_TOGGLE_COLLECT;
    for (int k = 0; k < 100; ++k)
      for (auto& o : objs) sum += o->Tick();
    CALLGRIND_TOGGLE_COLLECT;
    std::printf("# sum %d\n", sum);
    units = 100.0 * 10000;
  } else if (row == "loop" || row == "loop_checked") {
    Program p = Compile("i = 0\nwhile(i < 1000000)\ni = i + 1\nendwhile\n");
    Vm vm(reg);
    vm.Load(p, row == "loop" ? Vm::ProgramTrust::Verified : Vm::ProgramTrust::Unverified);
    CALLGRIND_TOGGLE_COLLECT;
    vm.Run(UINT64_MAX);
    CALLGRIND_TOGGLE_COLLECT;
    if (vm.Variable(*vm.FindVariable("i")).Get(Field::Value) != 1e6) return 1;
    units = 1e6;
#ifdef ILMR_HAVE_LIVE
  } else if (row == "feed") {
    SourceManager sm;
    DiagnosticEngine d;
    RobotModel moro = LoadRobotModel("moro", sm, d).value_or(RobotModel{});
    LiveSession live(reg, moro, SkillTable{});
    for (int i = 0; i < 1000; ++i) live.Feed("sensor(scanner)");
    // At most limits::kMaxCommandStartsPerTick (256) start a tick.
    for (int i = 0; i < 100 && live.Machine().ActiveCommands() < 1000; ++i) live.Tick();
    if (live.Machine().ActiveCommands() != 1000) return 1;
    for (int i = 0; i < 1000; ++i) {
      CALLGRIND_TOGGLE_COLLECT;
      LineResult r = live.Feed("speed(0.3)");
      CALLGRIND_TOGGLE_COLLECT;
      if (r.status != LineStatus::Accepted) return 1;
      live.Tick();
    }
    units = 1000;
#endif
#ifdef ILMR_HAVE_LUA
  } else if (row == "lua_global" || row == "lua_local" || row == "lua_line") {
    lua_State* L = luaL_newstate();
    luaL_openlibs(L);
    lua_register(L, "speed", [](lua_State* s) -> int {
      luaL_checknumber(s, 1);
      return 0;
    });
    if (row == "lua_line") {
      for (int i = 0; i < 1000; ++i) {
        CALLGRIND_TOGGLE_COLLECT;
        int rc = luaL_loadstring(L, "speed(0.3)");
        if (rc == LUA_OK) rc = lua_pcall(L, 0, 0, 0);
        CALLGRIND_TOGGLE_COLLECT;
        if (rc != LUA_OK) return 1;
      }
      units = 1000;
    } else {
      const char* chunk = row == "lua_global" ? "i = 0 while i < 1000000 do i = i + 1 end"
                                              : "local i = 0 while i < 1000000 do i = i + 1 end";
      CALLGRIND_TOGGLE_COLLECT;
      int rc = luaL_dostring(L, chunk);
      CALLGRIND_TOGGLE_COLLECT;
      if (rc != LUA_OK) return 1;
      units = 1e6;
    }
    lua_close(L);
#endif
#ifdef ILMR_HAVE_SIM
  } else if (row == "scan" || row == "sim") {
    SourceManager sm;
    DiagnosticEngine d;
    auto world = sim::LoadWorld("office", sm, d);
    auto moro = LoadRobotModel("moro", sm, d);
    if (!world || !moro) return 1;
    if (row == "scan") {
      // bench/sim_bench.cpp's poses: along the corridor and in the lab.
      const sim::SegmentIndex index(world->Obstacles());
      const std::vector<sim::Segment> refl = world->Reflectors();
      double sum = 0;
      CALLGRIND_TOGGLE_COLLECT;
      for (int k = 0; k < 640; ++k) {
        const int i = k % 64;
        const double x = -5 + 34.0 * i / 64, h = 0.1 * i + 0.001 * (k / 64);
        const hal::LaserScan s =
            sim::Scan({x, x < 0 ? -1.5 + 0.05 * i : 0.2, h}, index, {}, 30, 0.01, nullptr, refl);
        sum += s.ranges[180];
      }
      CALLGRIND_TOGGLE_COLLECT;
      std::printf("# sum %.17g\n", sum);
      units = 640;
    } else {
      sim::Simulator s(*world, *moro, {.seed = 1, .stop_on_collision = false});
      s.SetDrive({0.2, 0.5});
      s.Advance(1.0);
      CALLGRIND_TOGGLE_COLLECT;
      s.Advance(20.0);
      CALLGRIND_TOGGLE_COLLECT;
      std::printf("# x %.17g\n", s.Truth().pose.x);
      units = 20;
    }
#endif
  } else {
    std::fprintf(stderr, "ilmr_icount: unknown row `%s`\n", row.c_str());
    return 2;
  }
  std::printf("units %.0f\n", units);
  return 0;
}

}  // namespace
}  // namespace ilmr

int main(int argc, char** argv) {
  const std::string arg = argc == 2 ? argv[1] : "";
  if (arg == "-h" || arg == "--help") {
    std::printf("%s", ilmr::Usage().c_str());
    return 0;
  }
  if (argc != 2 || !ilmr::KnownRow(arg)) {
    if (argc == 2) std::fprintf(stderr, "ilmr_icount: unknown row `%s`\n", arg.c_str());
    std::fprintf(stderr, "%s", ilmr::Usage().c_str());
    return 2;
  }
  return ilmr::Main(arg);
}
