// SimSession: what ilmr-run drives. Opening worlds, the trace file (identical
// for the same seed), the plot with references and collisions, the summary,
// and docs/SIMULATOR.md naming every world element.
#include "simulator/session.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "grammar/result.h"
#include "sim_test_util.h"

namespace ilmr::sim {
namespace {

using testing::HasDiag;
using testing::Robot;

std::string RunToTrace(uint64_t seed, const std::string& path) {
  SourceManager sm;
  DiagnosticEngine d;
  SessionOptions o;
  o.sim.seed = seed;
  o.trace_path = path;
  o.trace_columns = {"ref_x", "ref_y"};
  auto s = SimSession::Open("office", Robot("moro"), o, sm, d);
  EXPECT_TRUE(s) << (s ? "" : s.error());
  if (!s) return "";
  for (int i = 0; i < 300; ++i) {
    (*s)->Hal().Drive(0.5, 0.1);
    const auto odo = (*s)->Hal().ReadOdometry();
    const double extra[] = {odo.ok() ? odo.value().pose.x : 0, 0};
    (*s)->Tick(extra);
  }
  s->reset();  // closes the file
  auto text = ReadFile(path);
  std::remove(path.c_str());
  return text ? *text : "";
}

TEST(Session, SameSeedGivesTheSameTraceFile) {
  const std::string dir = ::testing::TempDir();
  const std::string a = RunToTrace(11, dir + "/ilmr_trace_a.csv");
  const std::string b = RunToTrace(11, dir + "/ilmr_trace_b.csv");
  const std::string c = RunToTrace(12, dir + "/ilmr_trace_c.csv");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a.substr(0, a.find('\n')), "t,x,y,h,v,curvature,ref_x,ref_y");
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), 301);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);  // the reference column carries the seed's odometry noise
}

TEST(Session, UnknownWorldAndUnwritableTrace) {
  SourceManager sm;
  DiagnosticEngine d;
  EXPECT_FALSE(SimSession::Open("nowhere", Robot("moro"), {}, sm, d));
  EXPECT_TRUE(HasDiag(d, DiagId::WorldUnknown));
  SessionOptions o;
  o.trace_path = "/nonexistent-dir/t.csv";
  auto s = SimSession::Open("open", Robot("moro"), o, sm, d);
  EXPECT_FALSE(s);
  EXPECT_NE(s.error().find("/nonexistent-dir/t.csv"), std::string::npos);
}

TEST(Session, SummaryPlotAndEvents) {
  SourceManager sm;
  DiagnosticEngine d;
  auto s = SimSession::Open("office", Robot("moro"), {}, sm, d);
  ASSERT_TRUE(s);
  SimSession& run = **s;
  const hal::Pose ref[] = {{-4, 0, 0}, {-1, 0, 0}, {-1, 3, 0}};
  run.AddReference(ref, "gotoxy(-1, 3)");
  // Circling hard left in the lab until the footprint touches something.
  run.Hal().Drive(0.4, 1.333);
  for (int i = 0; i < 2000 && run.Sim().CollisionCount() == 0; ++i) run.Tick();
  ASSERT_EQ(run.Sim().CollisionCount(), 1u);
  const SessionSummary sum = run.Summary();
  EXPECT_EQ(sum.collisions, 1u);
  EXPECT_GT(sum.distance_m, 1);
  EXPECT_NEAR(sum.sim_time_s, run.Now(), 1e-12);
  EXPECT_GT(run.Trajectory().size(), 10u);
  const std::string svg = run.Plot("test").Render();
  EXPECT_NE(svg.find("gotoxy(-1, 3)"), std::string::npos);
  EXPECT_NE(svg.find("collision"), std::string::npos);
}

TEST(Session, EveryRobotStartsClearInEveryBundledWorld) {
  for (std::string_view w : BundledWorldNames()) {
    for (std::string_view r : BundledRobotNames()) {
      SourceManager sm;
      DiagnosticEngine d;
      auto s = SimSession::Open(w, Robot(std::string(r)), {}, sm, d);
      ASSERT_TRUE(s);
      for (int i = 0; i < 100; ++i) (*s)->Tick();
      EXPECT_EQ((*s)->Sim().CollisionCount(), 0u) << r << " in " << w;
      EXPECT_TRUE((*s)->Hal().ReadScan().ok()) << r << " in " << w;
    }
  }
}

TEST(Session, StatusLine) {
  SourceManager sm;
  DiagnosticEngine d;
  auto s = SimSession::Open("open", Robot("moro"), {}, sm, d);
  ASSERT_TRUE(s);
  for (int i = 0; i < 123; ++i) (*s)->Tick();
  const std::string line = (*s)->StatusLine();
  EXPECT_EQ(line.rfind("t=1.23 s  x=0.00 y=0.00 h=0.0°  v=0.00 m/s", 0), 0u) << line;
  EXPECT_NE(line.find("0 collisions"), std::string::npos) << line;
}

TEST(Session, RunsMuchFasterThanRealTime) {
  SourceManager sm;
  DiagnosticEngine d;
  auto s = SimSession::Open("office", Robot("moro"), {}, sm, d);
  ASSERT_TRUE(s);
  (*s)->Hal().Drive(0.3, 0.2);
  // Ten simulated minutes; the suite's time budget makes this the check.
  for (int i = 0; i < 60000; ++i) (*s)->Tick();
  EXPECT_NEAR((*s)->Now(), 600, 1e-6);
}

TEST(Docs, SimulatorDocListsEveryWorldElement) {
  auto doc = ReadFile(std::string(ILMR_SOURCE_DIR) + "/docs/SIMULATOR.md");
  ASSERT_TRUE(doc) << doc.error();
  for (const WorldElementSpec& e : WorldElements()) {
    EXPECT_NE(doc->find("| `" + std::string(e.keyword) + "` | `" + std::string(e.syntax) + "` |"),
              std::string::npos)
        << e.keyword;
  }
  for (std::string_view w : BundledWorldNames()) {
    EXPECT_NE(doc->find("**" + std::string(w) + "**"), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace ilmr::sim
