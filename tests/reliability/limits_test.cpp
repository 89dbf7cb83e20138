// Defects 6 and 12 of issue 10 and BAD-INPUTS M-01 / M-03, each from its
// reproducer: the commands one tick may start, the limits of a world, a
// start pose in collision, and a robot model that is missing or has a
// syntax error (the whole file rejected, the conservative defaults used).
#include "grammar/limits.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "model/robot_model.h"
#include "simulator/limits.h"
#include "simulator/simulator.h"
#include "simulator/world.h"
#include "tests/reliability/run_fixture.h"
#include "tools/run/run_session.h"

namespace ilmr {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class SafetyLimits : public testing_support::TempDirTest {
 protected:
  // Runs `task` through ilmr-run's code path; events land in `events`.
  tools::RunSummary Run(const std::string& task, double max_time, const std::string& world = "",
                        const std::string& robot = "") {
    tools::RunOptions o;
    o.max_time = max_time;
    o.world = world;
    o.robot = robot;
    o.events_jsonl = Path("events.jsonl");
    return RunIn(o, task, &errors_);
  }
  // command_started events per tick, from the last Run's --events file.
  std::map<uint64_t, int> StartsPerTick() const {
    std::map<uint64_t, int> out;
    std::ifstream in(dir_ / "events.jsonl");
    for (std::string line; std::getline(in, line);) {
      auto j = nlohmann::json::parse(line);
      if (j.value("event", "") == "command_started") ++out[j.at("tick").get<uint64_t>()];
    }
    return out;
  }
  int MaxStartsPerTick() const {
    int most = 0;
    for (auto [tick, n] : StartsPerTick()) most = std::max(most, n);
    return most;
  }
  std::string errors_;
};

int CountNotes(const tools::RunSummary& s, const std::string& what) {
  int n = 0;
  for (const std::string& note : s.notes) n += note.find(what) != std::string::npos;
  return n;
}

// ---- defect 6: commands started per tick ------------------------------------

// The reproducer: a loop whose body is one command that ends as it starts
// iterated ~1,400 times a tick under the instruction budget.
TEST_F(SafetyLimits, ALoopStartingACommandPerIterationIsBoundedPerTickAndSaysSo) {
  tools::RunSummary s = Run("while(1 == 1)\nspeed(0.3)\nendwhile\n", 1.0);
  ASSERT_TRUE(s.loaded) << errors_;
  EXPECT_EQ(MaxStartsPerTick(), static_cast<int>(limits::kMaxCommandStartsPerTick));
  // Every tick of the second ran the loop up to the limit, and no further.
  EXPECT_GE(StartsPerTick().size(), 90u);
  EXPECT_EQ(CountNotes(s, "RunCommandStartLimit"), 1) << ::testing::PrintToString(s.notes);
  EXPECT_FALSE(s.completed);
}

// At the limit every start of the tick runs in it; one past, the last one
// runs first thing next tick (the cursor waits at it, nothing is lost).
TEST_F(SafetyLimits, StartsAtTheLimitRunInOneTickAndOnePastTheLastWaitsOneTick) {
  const uint32_t n = limits::kMaxCommandStartsPerTick;
  std::string at, past;
  for (uint32_t i = 0; i < n; ++i) at += "speed(0.1)\n";
  past = at + "speed(0.2)\n";
  tools::RunSummary a = Run(at, 1.0);
  ASSERT_TRUE(a.loaded) << errors_;
  EXPECT_TRUE(a.completed) << a.why;
  auto ticks = StartsPerTick();
  ASSERT_EQ(ticks.size(), 1u);
  EXPECT_EQ(ticks.begin()->second, static_cast<int>(n));
  EXPECT_EQ(CountNotes(a, "RunCommandStartLimit"), 0);

  tools::RunSummary b = Run(past, 1.0);
  ASSERT_TRUE(b.loaded) << errors_;
  EXPECT_TRUE(b.completed) << b.why;
  ticks = StartsPerTick();
  ASSERT_EQ(ticks.size(), 2u);
  EXPECT_EQ(ticks.begin()->second, static_cast<int>(n));
  EXPECT_EQ(std::next(ticks.begin())->first, ticks.begin()->first + 1);
  EXPECT_EQ(std::next(ticks.begin())->second, 1);
  EXPECT_EQ(b.commands_started, n + 1);
  EXPECT_EQ(CountNotes(b, "RunCommandStartLimit"), 1);
}

// ---- defect 12: the limits of a world ------------------------------------

using Loaded = testing_support::LoadedWorld;

std::unique_ptr<Loaded> LoadFor(const std::string& path,
                                const RobotModel& m = DefaultRobotModel()) {
  auto l = std::make_unique<Loaded>();
  l->world = sim::LoadWorldFor(path, m, l->sm, l->diags);
  return l;
}

// A zig-zag wall polyline of `points` points far from the start.
std::string Polyline(size_t points) {
  std::string s = "start 0 0 0\nwall";
  for (size_t i = 0; i < points; ++i) s += fmt::format(" {} {}", 50 + i * 0.01, i % 2 ? 5 : 6);
  return s + "\n";
}

TEST_F(SafetyLimits, WorldSegmentsAtTheLimitLoadAndOnePastIsRefusedWhole) {
  const size_t n = limits::kMaxWorldSegments;
  auto at = LoadFor(Write("at.world", Polyline(n + 1)));
  ASSERT_TRUE(at->world.has_value()) << at->Text();
  EXPECT_EQ(at->world->walls.size(), n);
  auto past = LoadFor(Write("past.world", Polyline(n + 2)));
  EXPECT_FALSE(past->world.has_value());
  EXPECT_TRUE(past->Has(DiagId::WorldTooManySegments)) << past->Text();
  EXPECT_THAT(past->Text(), HasSubstr("past.world:2:1: error:"));
  // Boxes count four segments each.
  std::string boxes = "start 0 0 0\n";
  for (size_t i = 0; i < n / 4 + 1; ++i) boxes += fmt::format("box {} 20 0.1 0.1\n", 10 + i * 0.2);
  auto b = LoadFor(Write("boxes.world", boxes));
  EXPECT_FALSE(b->world.has_value());
  EXPECT_TRUE(b->Has(DiagId::WorldTooManySegments)) << b->Text();
}

// The reproducers: 20,000 walls, and a 10^5-point polyline that never
// finished its first 120 s; both are refused at once (ilmr-run exit 2).
TEST_F(SafetyLimits, TwentyThousandWallsAndAHundredThousandPointPolylineAreRefused) {
  std::string walls = "start 0 0 0\n";
  for (int i = 0; i < 20000; ++i)
    walls += fmt::format("wall {} -5 {} 5\n", 20 + i * 0.001, 20 + i * 0.001);
  const std::string w20k = Write("walls.world", walls);
  auto a = LoadFor(w20k);
  EXPECT_FALSE(a->world.has_value());
  EXPECT_TRUE(a->Has(DiagId::WorldTooManySegments));
  auto b = LoadFor(Write("poly.world", Polyline(100000)));
  EXPECT_FALSE(b->world.has_value());
  EXPECT_TRUE(b->Has(DiagId::WorldTooManySegments));
  tools::RunSummary s = Run("speed(0.3)\n", 1.0, w20k);
  EXPECT_FALSE(s.loaded);
  EXPECT_THAT(errors_, HasSubstr("[WorldTooManySegments]"));
}

TEST_F(SafetyLimits, CoordinatesBeyondTheLimitAreRefusedWithTheirLocation) {
  const double lim = limits::kMaxWorldCoordinate;
  auto at = LoadFor(Write("at.world", fmt::format("start {} 0 0\n", lim)));
  EXPECT_TRUE(at->world.has_value()) << at->Text();
  auto far = LoadFor(Write("far.world", "name far\nstart 1e12 0 0\n"));
  EXPECT_FALSE(far->world.has_value());
  EXPECT_TRUE(far->Has(DiagId::WorldCoordinateTooLarge));
  EXPECT_THAT(far->Text(), HasSubstr("far.world:2:7: error: coordinate `1e12`"));
  auto wall = LoadFor(Write("wall.world", fmt::format("start 0 0 0\nwall 0 5 {} 5\n", lim * 1.01)));
  EXPECT_FALSE(wall->world.has_value());
}

// A map that does not load refuses the world: its walls are never assumed
// to be free space (BAD-INPUTS W-01).
TEST_F(SafetyLimits, AWorldWhoseMapDoesNotLoadIsRefused) {
  auto l = LoadFor(Write("m.world", "start 0 0 0\nmap missing.yaml\n"));
  EXPECT_FALSE(l->world.has_value()) << l->Text();
}

// ---- defect 12 / W-05: a start pose in collision ----------------------------

TEST_F(SafetyLimits, AStartPoseInsideABoxIsRefusedAtItsLine) {
  const std::string path = Write("inbox.world", "name inbox\nbox 0 0 4 4\nstart 0.5 0 0\n");
  auto l = LoadFor(path);
  EXPECT_FALSE(l->world.has_value());
  EXPECT_TRUE(l->Has(DiagId::WorldStartInCollision));
  EXPECT_THAT(l->Text(), HasSubstr("inbox.world:3:1: error: the start pose (0.5, 0, 0.0°)"));
  EXPECT_THAT(l->Text(), HasSubstr("box at (0.00, 0.00)"));
  // ilmr-run refuses it (exit 2), nothing runs.
  tools::RunSummary s = Run("speed(0.3)\ngoahead(1)\n", 5.0, path);
  EXPECT_FALSE(s.loaded);
  EXPECT_THAT(errors_, HasSubstr("[WorldStartInCollision]"));
}

TEST_F(SafetyLimits, AStartPoseOnAWallIsRefusedAndOneClearOfItIsAccepted) {
  // moro: 1.2 m x 0.6 m; a wall 0.2 m to the left of the centre line cuts it.
  auto on = LoadFor(Write("on.world", "start 0 0 0\nwall -5 0.2 5 0.2\n"));
  EXPECT_FALSE(on->world.has_value());
  EXPECT_THAT(on->Text(), HasSubstr("wall (-5.00, 0.20)-(5.00, 0.20)"));
  auto clear = LoadFor(Write("clear.world", "start 0 0 0\nwall -5 0.5 5 0.5\n"));
  EXPECT_TRUE(clear->world.has_value()) << clear->Text();
  // The bundled worlds all start clear for every bundled robot.
  for (std::string_view w : sim::BundledWorldNames()) {
    for (std::string_view r : BundledRobotNames()) {
      SourceManager sm;
      DiagnosticEngine diags;
      auto m = LoadRobotModel(r, sm, diags);
      ASSERT_TRUE(m.has_value());
      auto world = sim::LoadWorld(w, sm, diags);
      ASSERT_TRUE(world.has_value()) << w;
      EXPECT_EQ(sim::StartObstruction(*world, *m), std::nullopt) << w << " with " << r;
    }
  }
}

// ---- M-01, M-03: a missing or broken robot model ----------------------------

struct Model : testing_support::Diagnosed {
  RobotModel model;
};

std::unique_ptr<Model> LoadModel(const std::string& path) {
  auto m = std::make_unique<Model>();
  auto r = LoadRobotModel(path, m->sm, m->diags);
  EXPECT_TRUE(r.has_value());
  if (r) m->model = *r;
  return m;
}

// The conservative envelope: no bundled robot is allowed less.
void ExpectConservative(const RobotModel& m) {
  EXPECT_TRUE(m.degraded);
  EXPECT_DOUBLE_EQ(m.max_speed, limits::kDegradedMaxSpeed);
  EXPECT_LE(m.default_speed, m.max_speed);
  for (std::string_view r : BundledRobotNames()) {
    SourceManager sm;
    DiagnosticEngine diags;
    auto b = LoadRobotModel(r, sm, diags);
    EXPECT_LE(m.max_speed, b->max_speed) << r;
    EXPECT_LE(m.default_speed, b->default_speed) << r;
    EXPECT_FALSE(b->degraded) << r;
  }
}

TEST_F(SafetyLimits, AMissingModelGivesTheConservativeDegradedDefaults) {
  auto m = LoadModel((dir_ / "nonexistent" / "ROBO.INI").string());
  ExpectConservative(m->model);
  EXPECT_TRUE(m->Has(DiagId::ModelFileMissing));
  EXPECT_THAT(m->Text(), HasSubstr("degraded: speed at most 0.2 m/s"));
  // The cap is a limit like any other: speed(0.5) is refused statically.
  tools::RunSummary s = Run("speed(0.5)\n", 1.0, "", (dir_ / "nonexistent.ini").string());
  EXPECT_FALSE(s.loaded);
  EXPECT_THAT(errors_, HasSubstr("[CheckSpeedAboveMax]"));
}

// Each syntax error of M-03 rejects the whole file: no key that did parse
// (here a max_speed of 0.3 above it) is used.
TEST_F(SafetyLimits, ASyntaxErrorRejectsTheWholeModelFile) {
  const std::string good = "[ROBOT]\nname slow\n[PARAMETERS]\nmax_speed 0.3\ndefault_speed 0.25\n";
  const std::pair<std::string, std::string> bad[] = {
      {"a row without its value", "max_curvature\n"},
      {"an unclosed section tag", "[PARAMETERS\n"},
      {"garbage bytes", "\x01\x02\xff\xfe\n"},
      {"a NUL byte", std::string("max_accel\0 0.5\n", 15)},
  };
  for (const auto& [what, line] : bad) {
    auto m = LoadModel(Write("robo.ini", good + line + "[END]\n"));
    SCOPED_TRACE(what);
    ExpectConservative(m->model);
    EXPECT_EQ(m->model.name, "defaults");
    EXPECT_TRUE(m->Has(DiagId::ModelFileRejected)) << m->Text();
    EXPECT_THAT(m->Text(), HasSubstr("robo.ini:6:1: warning: robot model"));
  }
  // A BOM and CRLF line ends are formatting, not errors.
  auto ok = LoadModel(Write("crlf.ini",
                            "\xEF\xBB\xBF[ROBOT]\r\nname slow\r\n[PARAMETERS]\r\n"
                            "max_speed 0.3\r\ndefault_speed 0.25\r\n[END]\r\n"));
  EXPECT_FALSE(ok->model.degraded) << ok->Text();
  EXPECT_EQ(ok->model.name, "slow");
  EXPECT_DOUBLE_EQ(ok->model.max_speed, 0.3);
  EXPECT_TRUE(ok->diags.All().empty()) << ok->Text();
}

// A file with more problems than the warning limit is rejected too (M-08).
TEST_F(SafetyLimits, AModelWithTooManyProblemsIsRejected) {
  std::string text = "[PARAMETERS]\n";
  for (size_t i = 0; i <= limits::kMaxModelWarnings; ++i) text += fmt::format("max_sped{} 1\n", i);
  auto m = LoadModel(Write("many.ini", text + "[END]\n"));
  ExpectConservative(m->model);
  EXPECT_TRUE(m->Has(DiagId::ModelFileRejected));
}

}  // namespace
}  // namespace ilmr
