// Language-server latency: the diagnostics of a 1,000-line task after a
// one-character edit, through the server's real path (an incremental
// textDocument/didChange, then the idle step that re-parses, re-checks with
// the stdlib skills loaded and builds the publishDiagnostics message), with
// p50/p99 over the iterations as counters (wall clock, and this thread's CPU
// time, which a shared machine does not inflate). Also the pull form and a
// hover.
//   build/bench/ilmr_lsp_bench --benchmark_repetitions=1
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "tools/lsp/server.h"

namespace {

using ilmr::lsp::Json;

const char* kUri = "file:///bench/task.ilmr";

// 1,000 lines in blocks of ten: movements, sensors, a loop, a wait.
std::string Task() {
  std::string t = "// robot: moro\n";
  for (int b = 0; std::count(t.begin(), t.end(), '\n') < 1000; ++b) {
    std::string v = "door" + std::to_string(b);
    t += "speed(0.4)\nfollowwall(middle)\n" + v + " = sensor(scanner,door,left)\nwait(" + v +
         ")\n" + "n" + std::to_string(b) + " = 0\nc" + std::to_string(b) + " = while(n" +
         std::to_string(b) + " < 2)\n  turn(d=90, c=0.5)\nendwhile\ngotoxy(" + v + ")\n\n";
  }
  return t;
}

struct Fixture {
  std::vector<Json> out;
  ilmr::lsp::Server server{[this](const Json& j) { out.push_back(j); }, Settings()};
  static ilmr::lsp::Settings Settings() {
    ilmr::lsp::Settings s;
    s.data_dir = ILMR_DATA_DIR;
    return s;
  }
  Fixture(bool pull) {
    Json caps = pull ? Json{{"textDocument", {{"diagnostic", Json::object()}}}} : Json::object();
    server.Handle(Json{{"jsonrpc", "2.0"},
                       {"id", 1},
                       {"method", "initialize"},
                       {"params", {{"capabilities", caps}}}}
                      .dump());
    server.Handle(
        Json{{"jsonrpc", "2.0"},
             {"method", "textDocument/didOpen"},
             {"params",
              {{"textDocument",
                {{"uri", kUri}, {"languageId", "ilmr"}, {"version", 1}, {"text", Task()}}}}}}
            .dump());
    server.Idle();
  }
  // Types one character at line 501, column 7 (`speed(0.4)` -> `speed(0.5)` and back).
  void Edit(int version) {
    Json range = {{"start", {{"line", 501}, {"character", 8}}},
                  {"end", {{"line", 501}, {"character", 9}}}};
    server.Handle(
        Json{{"jsonrpc", "2.0"},
             {"method", "textDocument/didChange"},
             {"params",
              {{"textDocument", {{"uri", kUri}, {"version", version}}},
               {"contentChanges", {{{"range", range}, {"text", version % 2 ? "5" : "4"}}}}}}}
            .dump());
  }
};

// This thread's CPU time in ms: on a shared machine the wall clock also
// counts the time other processes had the core.
double CpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) / 1e6;
}

void Percentiles(benchmark::State& state, std::vector<double>& ms, std::vector<double>& cpu) {
  auto at = [](std::vector<double>& v, size_t pct) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, v.size() * pct / 100)];
  };
  state.counters["p50_ms"] = at(ms, 50);
  state.counters["p99_ms"] = at(ms, 99);
  state.counters["cpu_p50_ms"] = at(cpu, 50);
  state.counters["cpu_p99_ms"] = at(cpu, 99);
}

// Times `edit_and_wait` (an edit and whatever brings its diagnostics) per
// iteration, wall and this thread's CPU, into the p50/p99 counters.
template <typename F>
void TimeEdits(benchmark::State& state, Fixture& f, F&& edit_and_wait) {
  std::vector<double> ms, cpu;
  int version = 2;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    double c0 = CpuMs();
    edit_and_wait(version++);
    benchmark::DoNotOptimize(f.out.back());
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(CpuMs() - c0);
    f.out.clear();
  }
  Percentiles(state, ms, cpu);
}

void BM_DiagnosticsAfterOneCharEdit(benchmark::State& state) {
  Fixture f(false);
  TimeEdits(state, f, [&](int version) {
    f.Edit(version);
    f.server.Idle();
  });
}
BENCHMARK(BM_DiagnosticsAfterOneCharEdit)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_PullDiagnosticsAfterOneCharEdit(benchmark::State& state) {
  Fixture f(true);
  TimeEdits(state, f, [&](int version) {
    f.Edit(version);
    f.server.Handle(Json{{"jsonrpc", "2.0"},
                         {"id", version + 1},
                         {"method", "textDocument/diagnostic"},
                         {"params", {{"textDocument", {{"uri", kUri}}}}}}
                        .dump());
  });
}
BENCHMARK(BM_PullDiagnosticsAfterOneCharEdit)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_HoverOnAnalysedDocument(benchmark::State& state) {
  Fixture f(false);
  int id = 10;
  for (auto _ : state) {
    f.server.Handle(
        Json{{"jsonrpc", "2.0"},
             {"id", id++},
             {"method", "textDocument/hover"},
             {"params",
              {{"textDocument", {{"uri", kUri}}}, {"position", {{"line", 503}, {"character", 2}}}}}}
            .dump());
    benchmark::DoNotOptimize(f.out.back());
    f.out.clear();
  }
}
BENCHMARK(BM_HoverOnAnalysedDocument)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
