// Simulator benchmarks (issue 15, finding 5): one 361-beam scan in the
// office world through the segment index (what the simulator does) beside
// the brute-force cast over every wall, and the whole simulator in the
// office world with the scanner on (its defaults: 100 Hz physics, 5 Hz
// scans), as simulated seconds per CPU second. Figures: bench/README.md.
#include <benchmark/benchmark.h>

#include <vector>

#include "simulator/scanner.h"
#include "simulator/simulator.h"
#include "simulator/world.h"

namespace ilmr::sim {
namespace {

World Office() {
  SourceManager sm;
  DiagnosticEngine d;
  return *LoadWorld("office", sm, d);
}

// Poses along the corridor and in the lab, headings all round.
std::vector<hal::Pose> Poses() {
  std::vector<hal::Pose> out;
  for (int i = 0; i < 64; ++i) {
    const double x = -5 + 34.0 * i / 64, h = 0.1 * i;
    out.push_back({x, x < 0 ? -1.5 + 0.05 * i : 0.2, h});
  }
  return out;
}

template <class Segs>
void ScanRow(benchmark::State& state, const Segs& segs, const std::vector<Segment>& refl) {
  const std::vector<hal::Pose> poses = Poses();
  size_t k = 0;
  for (auto _ : state) {
    hal::LaserScan s = Scan(poses[k++ % poses.size()], segs, {}, 30, 0.01, nullptr, refl);
    benchmark::DoNotOptimize(s.ranges.data());
  }
  state.counters["beams_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * hal::LaserScan::kBeams,
                         benchmark::Counter::kIsRate);
}

void BM_ScanOfficeIndexed(benchmark::State& state) {
  const World w = Office();
  const SegmentIndex index(w.Obstacles());
  ScanRow(state, index, w.Reflectors());
  state.counters["segments"] = static_cast<double>(w.Obstacles().size());
}
BENCHMARK(BM_ScanOfficeIndexed)->Unit(benchmark::kMicrosecond);

void BM_ScanOfficeBruteForce(benchmark::State& state) {
  const World w = Office();
  const std::vector<Segment> segs = w.Obstacles();
  ScanRow(state, std::span<const Segment>(segs), w.Reflectors());
}
BENCHMARK(BM_ScanOfficeBruteForce)->Unit(benchmark::kMicrosecond);

// The robot drives a slow circle in the lab; each iteration is 1 s of
// simulated time (100 steps, 5 scans). The counter real_time_factor is
// simulated seconds per CPU second of this thread.
void SimulatorRow(benchmark::State& state, hal::DriveCommand drive) {
  SourceManager sm;
  DiagnosticEngine d;
  const RobotModel moro = *LoadRobotModel("moro", sm, d);
  Simulator sim(Office(), moro, {.seed = 1, .stop_on_collision = false});
  sim.SetDrive(drive);
  for (auto _ : state) sim.Advance(1.0);
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void BM_SimulatorOfficeOneSecond(benchmark::State& state) {
  SimulatorRow(state, {0.2, 0.5});
}
BENCHMARK(BM_SimulatorOfficeOneSecond)->Unit(benchmark::kMicrosecond);

// The same standing still and driving straight along the corridor: every
// scan from one heading, so the kept beam directions (scanner.cpp,
// BeamDirections) spare the scans' 361 cos/sin pairs.
void BM_SimulatorOfficeStandingOneSecond(benchmark::State& state) {
  SimulatorRow(state, {0, 0});
}
BENCHMARK(BM_SimulatorOfficeStandingOneSecond)->Unit(benchmark::kMicrosecond);
void BM_SimulatorOfficeStraightOneSecond(benchmark::State& state) {
  SimulatorRow(state, {0.2, 0});
}
BENCHMARK(BM_SimulatorOfficeStraightOneSecond)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ilmr::sim

BENCHMARK_MAIN();
