// Whole-process rows (issue 15): the binary users run, `ilmr-run` on
// bench/tasks/loop.ilmr (its default world and robot, no --events), beside
// `lua5.4 -e` on the same loop: process start, load, compile and run, to
// exit. Each iteration spawns the process and waits for it; the row's time
// is the wall time (manual), and the counters give the child's user+system
// CPU seconds (getrusage), which is the figure to compare on a loaded
// machine. Figures and commands: bench/README.md.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

extern char** environ;

namespace {

// Runs argv to its exit; false when it could not start or exited non-zero.
bool RunChild(const std::vector<std::string>& args, double& wall_s, double& cpu_s) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return false;
  int status = 0;
  struct rusage ru {};
  if (wait4(pid, &status, 0, &ru) != pid) return false;
  wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
          1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

void RunProcess(benchmark::State& state, const std::vector<std::string>& args) {
  double cpu_total = 0;
  for (auto _ : state) {
    double wall = 0, cpu = 0;
    if (!RunChild(args, wall, cpu)) {
      state.SkipWithError(("failed: " + args[0]).c_str());
      break;
    }
    state.SetIterationTime(wall);
    cpu_total += cpu;
  }
  if (state.iterations() > 0)
    state.counters["child_cpu_ms"] = 1e3 * cpu_total / static_cast<double>(state.iterations());
}

void BM_ProcessIlmrRunLoop(benchmark::State& state) {
  RunProcess(state, {ILMR_RUN_PATH, "-q", ILMR_SOURCE_DIR "/bench/tasks/loop.ilmr"});
}
BENCHMARK(BM_ProcessIlmrRunLoop)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_ProcessLuaLoop(benchmark::State& state) {
  RunProcess(state, {LUA54_PATH, "-e", "i = 0 while i < 1000000 do i = i + 1 end"});
}
BENCHMARK(BM_ProcessLuaLoop)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_ProcessLuaLocalLoop(benchmark::State& state) {
  RunProcess(state, {LUA54_PATH, "-e", "local i = 0 while i < 1000000 do i = i + 1 end"});
}
BENCHMARK(BM_ProcessLuaLocalLoop)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
