// ilmr_soak: the obstacle-course soak (issue 10 deliverable 4). Runs one
// task on many seeds through ilmr-run's own code path (tools::RunTask) and
// counts what matters on a robot: collisions (aim 0) with anything solid —
// walls, boxes, the charger, targets and people, as the simulator counts
// them — and contacts while the robot stood (a person walking into it),
// completions, stalls, other failures, --max-time reached, and the worst
// clearance — the smallest distance between the robot's footprint and any
// wall, box edge, the charger or a (moving) target over every tick of every
// run. Every
// run that did not complete is listed with the ilmr-run command that
// replays it exactly (the simulation is deterministic for a seed).
//
//   ilmr_soak [--seeds N] [--first S] [--task FILE] [--world W] [--robot R]
//             [--max-time T] [--check [--check-people]]
// --check: exit 1 when any run touched a wall, box, charger or target (a
// collision or a contact), or ended without a reason; --check-people also
// when a person touched the robot (the issue 27 bar; the smoke runs it).
// A failure with a note is allowed; a silent or touching one is not.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "model/robot_model.h"
#include "simulator/geometry.h"
#include "simulator/vehicle.h"
#include "simulator/world.h"
#include "tests/common/temp_dir.h"
#include "tools/run/run_session.h"

namespace {

namespace fs = std::filesystem;
using namespace ilmr;

// Distance between a rectangle and a segment (0 when they touch).
double Clearance(const sim::Rect& r, const sim::Segment& s) {
  if (sim::RectTouchesSegment(r, s)) return 0;
  double d = std::numeric_limits<double>::infinity();
  for (const sim::Vec2& c : r.Corners()) d = std::min(d, sim::PointSegmentDistance(c, s));
  for (const sim::Segment& e : r.Edges()) {
    d = std::min(d, sim::PointSegmentDistance(s.a, e));
    d = std::min(d, sim::PointSegmentDistance(s.b, e));
  }
  return d;
}

double Clearance(const sim::Rect& r, sim::Vec2 c, double radius) {
  if (r.Contains(c)) return 0;
  double d = std::numeric_limits<double>::infinity();
  for (const sim::Segment& e : r.Edges()) d = std::min(d, sim::PointSegmentDistance(c, e));
  return std::max(0.0, d - radius);
}

struct Run {
  uint64_t seed = 0;
  tools::RunSummary s;
  // The smallest distance to a wall, box or the charger, and to a target
  // (people walk), and when; touching one is a contact the simulator counts.
  double clearance = std::numeric_limits<double>::infinity();
  double at = 0;
  double target_clearance = std::numeric_limits<double>::infinity();
  double target_at = 0;
};

// The worst clearance over the trace (x, y, h in the world frame per tick).
void MeasureClearance(const std::string& trace, const sim::World& w, const RobotModel& m,
                      Run* run) {
  const sim::VehicleParams p = sim::VehicleParams::FromModel(m);
  const std::vector<sim::Segment> obstacles = w.Obstacles();
  std::ifstream in(trace);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    double t = 0, x = 0, y = 0, h = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &x, &y, &h) != 4) continue;
    const sim::Rect fp = sim::Footprint(p, {x, y, h * 3.141592653589793 / 180});
    double d = std::numeric_limits<double>::infinity();
    for (const sim::Segment& s : obstacles) d = std::min(d, Clearance(fp, s));
    if (d < run->clearance) run->clearance = d, run->at = t;
    double dt = std::numeric_limits<double>::infinity();
    for (const sim::Target& tg : w.targets)
      dt = std::min(dt, Clearance(fp, tg.PositionAt(t), tg.radius));
    if (dt < run->target_clearance) run->target_clearance = dt, run->target_at = t;
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ilmr_soak: a task on many seeds through ilmr-run's code path; collisions, "
      "completions, stalls, failures and the worst clearance"};
  uint64_t seeds = 200, first = 1;
  double max_time = 300;
  bool check = false, check_people = false;
  std::string task = std::string(ILMR_SOURCE_DIR) + "/tests/soak/course.ilmr";
  std::string world = "course", robot = "moro";
  app.add_option("--seeds", seeds, "number of seeds (default 200)");
  app.add_option("--first", first, "first seed (default 1)");
  app.add_option("--task", task, "the task (default tests/soak/course.ilmr)");
  app.add_option("--world", world, "the world (default course)");
  app.add_option("--robot", robot, "the robot (default moro)");
  app.add_option("--max-time", max_time, "simulated seconds per run (default 300)");
  app.add_flag("--check", check,
               "exit 1 on any collision or contact with a wall, box, charger or target, or a run "
               "that ended without a reason");
  app.add_flag("--check-people", check_people,
               "with --check: exit 1 also when a person touched the robot, moving or "
               "standing");
  CLI11_PARSE(app, argc, argv);

  SourceManager sm;
  DiagnosticEngine diags;
  auto model = LoadRobotModel(robot, sm, diags);
  auto w = model ? sim::LoadWorldFor(world, *model, sm, diags) : std::nullopt;
  for (const auto& d : diags.All()) std::cerr << FormatText(sm, d) << '\n';
  if (!model || !w) return 2;

  // Each run's trace, read back for the clearance; the folder goes at the end.
  const test::TempDir dir("ilmr-soak");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Run> runs;
  for (uint64_t seed = first; seed < first + seeds; ++seed) {
    tools::RunOptions o;
    o.task = task;
    o.world = world;
    o.robot = robot;
    o.seed = seed;
    o.max_time = max_time;
    o.trace_csv = dir.File("trace.csv");
    std::ostringstream err;
    Run r;
    r.seed = seed;
    r.s = tools::RunTask(o, err);
    if (!r.s.loaded) {
      std::cerr << err.str() << "ilmr_soak: " << r.s.error << '\n';
      return 2;
    }
    MeasureClearance(o.trace_csv, *w, *model, &r);
    fmt::print(
        "seed {:4}  {:<10} t={:6.1f} s  collisions {}  contacts {}  clearance {:.3f} m (t={:.1f}), "
        "to a target {:.3f} m (t={:.1f})\n",
        seed,
        r.s.completed                     ? "completed"
        : r.s.collisions > 0              ? "COLLISION"
        : !r.s.contacts.empty()           ? "CONTACT"
        : r.s.stalled                     ? "stalled"
        : r.s.why.find("--max-time") == 0 ? "max-time"
                                          : "failed",
        r.s.sim_time, r.s.collisions, r.s.contacts.size(), r.clearance, r.at, r.target_clearance,
        r.target_at);
    runs.push_back(std::move(r));
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  size_t completed = 0, collided = 0, stalled = 0, failed = 0, timed_out = 0, silent = 0;
  size_t touched = 0, contacted = 0, people = 0, things = 0;
  double worst = std::numeric_limits<double>::infinity(), sim_total = 0;
  double worst_target = std::numeric_limits<double>::infinity();
  uint64_t worst_seed = 0, worst_target_seed = 0;
  std::vector<double> times;
  for (const Run& r : runs) {
    sim_total += r.s.sim_time;
    if (r.clearance < worst) worst = r.clearance, worst_seed = r.seed;
    if (r.target_clearance < worst_target)
      worst_target = r.target_clearance, worst_target_seed = r.seed;
    if (r.target_clearance <= 0) ++touched;
    bool person = false, thing = false;
    for (const sim::SimEvent& c : r.s.contacts)
      (c.what.starts_with("person ") ? person : thing) = true;
    people += person;
    things += thing;
    if (r.s.collisions > 0) {
      ++collided;
    } else if (!r.s.contacts.empty()) {
      ++contacted;
    } else if (r.s.completed) {
      ++completed;
      times.push_back(r.s.sim_time);
    } else if (r.s.stalled) {
      ++stalled;
    } else if (r.s.why.find("--max-time") == 0) {
      ++timed_out;
    } else {
      ++failed;
    }
    if (!r.s.completed && r.s.why.empty()) ++silent;
  }
  std::sort(times.begin(), times.end());
  fmt::print(
      "\n{} runs of {} in {} on {} (seeds {}…{}), {:.0f} simulated s in {:.1f} s wall\n"
      "  completed {}  collisions {}  contacts standing {}  stalled {}  failed {}  max-time {}\n"
      "  runs with a person touched (moving or standing) {}\n"
      "  worst clearance {:.3f} m to walls and boxes (seed {}), {:.3f} m to a moving target "
      "(seed {}); a target touched the robot in {} runs\n"
      "  median completion time {:.1f} s\n",
      runs.size(), fs::path(task).filename().string(), world, robot, first, first + seeds - 1,
      sim_total, wall_s, completed, collided, contacted, stalled, failed, timed_out, people, worst,
      worst_seed, worst_target, worst_target_seed, touched,
      times.empty() ? 0.0 : times[times.size() / 2]);
  for (const Run& r : runs) {
    if (r.s.completed) continue;
    fmt::print(
        "  seed {}: {}\n    replay: ilmr-run --robot {} --world {} --seed {} --max-time {} {}\n",
        r.seed, r.s.why, robot, world, r.seed, max_time, task);
  }
  fmt::print("  runs that touched something other than a person {}\n", things);
  if (check && (things > 0 || silent > 0 || (check_people && people > 0))) return 1;
  return 0;
}
