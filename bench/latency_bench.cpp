// Latency benchmarks (issue 17): how soon the scheduler reacts, and how late
// the real-time loop's ticks are. Figures and commands: bench/README.md.
//
// BM_ReactionLatency/N: N idle commands run; a sensor command started after
// them writes its variable during a tick; a guard on it starts a command.
// The row's time (manual) is from the write to the started command's Start
// — within that same tick — and the counters give p50/p99 of it and the
// time to the started command's first Tick (the next tick, run at once).
//
// BM_RealtimeLateness*/BM_TimerFloor*: the real `ilmr-run --realtime
// --report` at 100 Hz for ILMR_RT_SECONDS (default 60) seconds, idle and
// with the other core loaded by a spinning process, beside the OS timer's
// own wake-up lateness (sleep_until on absolute 10 ms deadlines, the same
// clock) measured in the same run: the floor a paced loop cannot beat.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_support.h"
#include "host/pacer.h"
#include "vm/vm.h"

extern char** environ;

namespace ilmr {
namespace {

using Clock = std::chrono::steady_clock;
Clock::time_point g_write, g_start, g_first_tick;
bool g_fire = false;

// The trigger: writes its variable (value 1) in the tick after g_fire is set.
class Trigger : public Command {
 public:
  CommandStatus Start(CommandContext&) override { return CommandStatus::Running; }
  CommandStatus Tick(CommandContext& ctx) override {
    if (g_fire && !fired_) {
      fired_ = true;
      g_write = Clock::now();
      ctx.SetValue(1);
    }
    return CommandStatus::Running;
  }
  void Halt(CommandContext&) override {}

 private:
  bool fired_ = false;
};

// The command the guard starts: notes its Start and its first Tick.
class Probe : public Command {
 public:
  CommandStatus Start(CommandContext&) override {
    g_start = Clock::now();
    return CommandStatus::Running;
  }
  CommandStatus Tick(CommandContext&) override {
    if (!ticked_) g_first_tick = Clock::now();
    ticked_ = true;
    return CommandStatus::Running;
  }
  void Halt(CommandContext&) override {}

 private:
  bool ticked_ = false;
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

void BM_ReactionLatency(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Program p =
      Compile(CommandsText(n) + "\nt = sensor(battery)\nif(t.value == 1)\nspeed(0.3)\nendif\n");
  CommandRegistry reg;
  reg.Register(CommandId::Sensor, [&p](const CallSite& s) -> std::unique_ptr<Command> {
    const bool trigger = !s.args.empty() && s.args[0].word < p.strings.size() &&
                         p.strings[s.args[0].word] == "battery";
    if (trigger) return std::make_unique<Trigger>();
    return std::make_unique<Trivial>();
  });
  reg.Register(CommandId::Speed, [](const CallSite&) { return std::make_unique<Probe>(); });
  std::vector<double> to_start, to_tick;
  size_t same_tick = 0;
  for (auto _ : state) {
    Vm vm(reg);
    vm.Load(p, Vm::ProgramTrust::Verified);
    vm.Tick();
    vm.Tick();
    g_fire = true;
    g_start = {};
    const uint64_t tick = vm.TickCount() + 1;
    vm.Tick();  // the write, the guard, the start
    const bool started = g_start != Clock::time_point{};
    if (started && vm.TickCount() == tick) ++same_tick;
    vm.Tick();  // the started command's first tick
    g_fire = false;
    if (!started) {
      state.SkipWithError("the guarded command did not start in the tick of the write");
      break;
    }
    const double s = std::chrono::duration<double>(g_start - g_write).count();
    to_start.push_back(s * 1e9);
    to_tick.push_back(std::chrono::duration<double>(g_first_tick - g_write).count() * 1e9);
    state.SetIterationTime(s);
  }
  state.counters["same_tick"] =
      static_cast<double>(same_tick) / static_cast<double>(std::max<size_t>(1, to_start.size()));
  state.counters["start_p50_ns"] = Percentile(to_start, 0.5);
  state.counters["start_p99_ns"] = Percentile(to_start, 0.99);
  state.counters["first_tick_p50_ns"] = Percentile(to_tick, 0.5);
}
BENCHMARK(BM_ReactionLatency)
    ->Arg(10)
    ->Arg(1000)
    ->Arg(10000)
    ->Iterations(200)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

// ---- the real-time loop --------------------------------------------------------------

double Seconds() {
  const char* s = std::getenv("ILMR_RT_SECONDS");
  return s != nullptr && std::atof(s) > 0 ? std::atof(s) : 60.0;
}

// A process spinning on core 0 while it lives.
struct Spinner {
  pid_t pid = 0;
  Spinner() {
    const char* argv[] = {"/usr/bin/taskset",    "-c",   "0", "/bin/sh", "-c",
                          "while :; do :; done", nullptr};
    if (posix_spawn(&pid, argv[0], nullptr, nullptr, const_cast<char**>(argv), environ) != 0)
      pid = 0;
  }
  ~Spinner() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

void Report(benchmark::State& state, const host::LatenessSummary& l) {
  state.counters["p50_us"] = l.p50_us;
  state.counters["p99_us"] = l.p99_us;
  state.counters["max_us"] = l.max_us;
  state.counters["overruns"] = static_cast<double>(l.overruns);
  state.counters["ticks"] = static_cast<double>(l.ticks);
}

// sleep_until on absolute 10 ms deadlines: the OS timer's wake-up lateness.
void TimerFloor(benchmark::State& state, bool loaded, bool rt = false) {
  std::unique_ptr<Spinner> spin;
  if (loaded) spin = std::make_unique<Spinner>();
  sched_param old{};
  const int old_policy = sched_getscheduler(0);
  sched_getparam(0, &old);
  if (rt) {
    sched_param sp{};
    sp.sched_priority = 50;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      state.SkipWithError("SCHED_FIFO not permitted");
      return;
    }
  }
  const double period = 0.01;
  host::LatenessRecorder rec(period);
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const auto n = static_cast<int>(Seconds() / period);
    for (int k = 1; k <= n; ++k) {
      const auto due = t0 + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(k * period));
      std::this_thread::sleep_until(due);
      rec.Add(std::chrono::duration<double>(Clock::now() - due).count());
    }
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  if (rt) sched_setscheduler(0, old_policy, &old);
  Report(state, rec.Summary());
}

// The real ilmr-run --realtime on a task that waits the whole time.
void RealtimeLoop(benchmark::State& state, bool loaded, bool rt = false) {
  std::unique_ptr<Spinner> spin;
  if (loaded) spin = std::make_unique<Spinner>();
  const std::string dir = "/tmp/ilmr_latency_bench_" + std::to_string(getpid());
  std::system(("mkdir -p " + dir).c_str());
  const std::string task = dir + "/wait.ilmr", report = dir + "/report.json";
  std::ofstream(task) << "wait(" << Seconds() << ")\n";
  host::LatenessSummary l;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    std::vector<std::string> args = {ILMR_RUN_PATH, "-q", "--realtime", "--report", report, task};
    if (rt) args.insert(args.begin() + 2, "--rt");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    int status = 0;
    if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0 ||
        waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      state.SkipWithError("ilmr-run --realtime failed");
      break;
    }
    posix_spawn_file_actions_destroy(&fa);
    state.SetIterationTime(std::chrono::duration<double>(Clock::now() - t0).count());
    std::ifstream in(report);
    nlohmann::json j = nlohmann::json::parse(in);
    l.p50_us = j["tick_lateness_us"]["p50"];
    l.p99_us = j["tick_lateness_us"]["p99"];
    l.max_us = j["tick_lateness_us"]["max"];
    l.overruns = j["overruns"];
    l.ticks = j["ticks_paced"];
  }
  Report(state, l);
  std::system(("rm -rf " + dir).c_str());
}

void BM_TimerFloorIdle(benchmark::State& s) {
  TimerFloor(s, false);
}
void BM_RealtimeLatenessIdle(benchmark::State& s) {
  RealtimeLoop(s, false);
}
void BM_TimerFloorLoaded(benchmark::State& s) {
  TimerFloor(s, true);
}
void BM_RealtimeLatenessLoaded(benchmark::State& s) {
  RealtimeLoop(s, true);
}
// With --rt (SCHED_FIFO priority 50, memory locked), and the floor's thread at
// the same priority: what a real-time scheduling class buys on a busy machine.
void BM_TimerFloorRt(benchmark::State& s) {
  TimerFloor(s, false, true);
}
void BM_RealtimeLatenessRt(benchmark::State& s) {
  RealtimeLoop(s, false, true);
}
BENCHMARK(BM_TimerFloorIdle)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_RealtimeLatenessIdle)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_TimerFloorLoaded)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_RealtimeLatenessLoaded)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_TimerFloorRt)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_RealtimeLatenessRt)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace
}  // namespace ilmr

BENCHMARK_MAIN();
