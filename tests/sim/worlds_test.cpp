// The bundled worlds (issue 8 item 6): each parses without a warning, is
// documented in docs/SIMULATOR.md with its plot, and the committed plot is
// the world as it is (regenerate with ILMR_UPDATE_WORLD_PLOTS=1). The seed
// set-ups they stand for are checked by what lies where: the corridor's six
// left doors, the charger a scanner can find, the yard's clear turning circle.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "grammar/result.h"
#include "simulator/svg.h"
#include "tests/sim/sim_test_util.h"

namespace ilmr::sim::testing {
namespace {

std::string PlotOf(const World& w) {
  SvgPlot plot(fmt::format("world `{}`", w.name));
  plot.SetWorld(w);
  plot.AddMarker({w.start.x, w.start.y}, "start", "#2ca02c");
  return plot.Render();
}

TEST(BundledWorlds, Plots) {
  const bool update = std::getenv("ILMR_UPDATE_WORLD_PLOTS") != nullptr;
  auto doc = ReadFile(std::string(ILMR_SOURCE_DIR) + "/docs/SIMULATOR.md");
  ASSERT_TRUE(doc);
  for (std::string_view name : BundledWorldNames()) {
    const World w = BundledWorld(std::string(name));
    const std::string path = fmt::format("{}/docs/worlds/{}.svg", ILMR_SOURCE_DIR, name);
    const std::string svg = PlotOf(w);
    if (update) {
      std::ofstream(path, std::ios::binary) << svg;
    }
    auto committed = ReadFile(path);
    ASSERT_TRUE(committed) << path << " is missing; run with ILMR_UPDATE_WORLD_PLOTS=1";
    EXPECT_EQ(*committed, svg) << path << " is out of date; run with ILMR_UPDATE_WORLD_PLOTS=1";
    EXPECT_NE(doc->find(fmt::format("(worlds/{}.svg)", name)), std::string::npos) << name;
  }
}

TEST(BundledWorlds, CorridorHasSixDoorsOnTheLeft) {
  const World w = BundledWorld("corridor");
  int left = 0;
  for (const Door& d : w.doors) {
    EXPECT_TRUE(d.on_wall) << d.name;
    if (d.Center().y > 0.5) ++left;
  }
  EXPECT_EQ(left, 6);
}

TEST(BundledWorlds, EveryChargerHasRoomToDock) {
  for (std::string_view name : BundledWorldNames()) {
    const World w = BundledWorld(std::string(name));
    if (!w.charger) continue;
    // 2.5 m in front of the face is free of walls (a robot can stand there).
    const Vec2 face{w.charger->x, w.charger->y};
    const Vec2 n{std::cos(w.charger->h), std::sin(w.charger->h)};
    const Segment approach{face + 0.01 * n, face + 2.5 * n};
    for (const Segment& s : w.Obstacles()) {
      EXPECT_FALSE(SegmentsIntersect(approach, s)) << name;
    }
  }
}

TEST(Charger, BodyIsAnObstacleWithReflectorsAndABadSizeIsRefused) {
  SourceManager sm;
  DiagnosticEngine d;
  World w = WorldFromText("start 0 0 0\ncharger 3 0 180 0.6 0.4\n", sm, d);
  EXPECT_EQ(d.WarningCount(), 0u);
  ASSERT_TRUE(w.ChargerBody().has_value());
  // The face at x = 3 looks back at the robot; the body lies behind it.
  EXPECT_NEAR(w.ChargerBody()->center.x, 3.2, 1e-12);
  EXPECT_EQ(w.Reflectors().size(), 4u);
  EXPECT_EQ(w.Obstacles().size(), 4u);
  DiagnosticEngine bad;
  World b = WorldFromText("start 0 0 0\ncharger 3 0 180 5 0.01\n", sm, bad);
  EXPECT_TRUE(HasDiag(bad, DiagId::WorldChargerSize));
  // No smaller default body in its place: the world is refused.
  EXPECT_EQ(bad.ErrorCount(), 1u);
  EXPECT_FALSE(b.charger.has_value());
}

}  // namespace
}  // namespace ilmr::sim::testing
