// ROS map_server maps as worlds (simulator/occupancy_map.h): a valid map's
// walls where the occupied cells are, P2 and P5 images, negate and origin,
// a `.world` that includes a map, the scanner seeing the map's walls, and
// bad input — every malformed file a clear error with file:line, never a
// crash — at the named limits.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "grammar/limits.h"
#include "simulator/limits.h"
#include "simulator/occupancy_map.h"
#include "simulator/scanner.h"
#include "tests/common/temp_dir.h"
#include "tests/sim/sim_test_util.h"

namespace ilmr::sim::testing {
namespace {

namespace fs = std::filesystem;

// The test process's folder for map files, removed at exit.
const fs::path& Dir() {
  static const test::TempDir dir("ilmr-map-tests");
  return dir.Path();
}

std::string Put(const std::string& name, const std::string& bytes) {
  fs::path p = Dir() / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}

// A 10 x 8 P2 room: a one-cell wall all around, free inside.
std::string RoomPgm() {
  std::string s = "P2\n# a room\n10 8\n255\n";
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 10; ++c) {
      const bool wall = r == 0 || r == 7 || c == 0 || c == 9;
      s += wall ? "0 " : "254 ";
    }
    s += "\n";
  }
  return s;
}

std::string FirstMessage(const SourceManager& sm, const DiagnosticEngine& d) {
  return d.All().empty() ? std::string() : FormatText(sm, d.All().front());
}

TEST(OccupancyMap, ARoomBecomesItsWalls) {
  Put("room.pgm", RoomPgm());
  const std::string yaml = Put("room.yaml",
                               "image: room.pgm\nresolution: 0.5\norigin: [-1.0, -1.0, 0.0]\n"
                               "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  SourceManager sm;
  DiagnosticEngine d;
  auto w = LoadWorld(yaml, sm, d);
  ASSERT_TRUE(w.has_value()) << FirstMessage(sm, d);
  EXPECT_EQ(d.ErrorCount(), 0u) << FirstMessage(sm, d);
  EXPECT_EQ(w->name, "room");
  // The inside of the wall ring: x from -0.5 to 3.5, y from -0.5 to 2.5,
  // plus the outside: 4 inner + 4 outer straight walls.
  EXPECT_EQ(w->walls.size(), 8u);
  // The start (0, 0) is free; a scan from it sees the inner walls.
  Simulator s(*w, Robot("diffdrive"), {.seed = 1});
  const hal::LaserScan scan = s.CastScan(nullptr);
  // Straight ahead (+x) from the scanner at x = 0.2 − 0.05 + …: the wall at 3.5.
  EXPECT_NEAR(scan.ranges[180] + scan.origin.x, 3.5, 0.01);
  EXPECT_NEAR(scan.ranges[360] + scan.origin.y, 2.5, 0.01);  // left: y = 2.5
}

TEST(OccupancyMap, BinaryPgmNegateAndRotation) {
  // 3 x 2 P5: one occupied cell (value 255 with negate: 1) at the image's
  // top-left, i.e. grid row 1, col 0.
  std::string p5 = "P5 3 2 255\n";
  p5 += std::string("\xff\x00\x00\x00\x00\x00", 6);
  Put("tiny.pgm", p5);
  const std::string yaml =
      Put("tiny.yaml",
          "image: \"tiny.pgm\"\nresolution: 1\norigin: [0, 0, 1.5707963267948966]\n"
          "negate: 1\n");
  SourceManager sm;
  DiagnosticEngine d;
  auto g = LoadOccupancyMap(yaml, sm, d);
  ASSERT_TRUE(g.has_value()) << FirstMessage(sm, d);
  EXPECT_EQ(g->At(0, 1), OccupancyGrid::kOccupied);
  EXPECT_EQ(g->At(2, 0), OccupancyGrid::kFree);
  // Rotated by 90°: the cell's corner (1, 2) lies at (−2, 1).
  const Vec2 c = g->Corner(1, 2);
  EXPECT_NEAR(c.x, -2, 1e-9);
  EXPECT_NEAR(c.y, 1, 1e-9);
  EXPECT_EQ(GridWalls(*g, d, {}).size(), 4u);
}

TEST(OccupancyMap, AWorldFileIncludesAMapAndAddsObjects) {
  Put("room.pgm", RoomPgm());
  Put("room.yaml", "image: room.pgm\nresolution: 0.5\norigin: [-1.0, -1.0, 0.0]\n");
  const std::string world =
      Put("with_map.world", "name with_map\nmap room.yaml\nstart 1 1 90\nbox 2 1 0.4 0.4\n");
  SourceManager sm;
  DiagnosticEngine d;
  auto w = LoadWorld(world, sm, d);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(d.WarningCount() + d.ErrorCount(), 0u) << FirstMessage(sm, d);
  EXPECT_EQ(w->walls.size(), 8u);
  EXPECT_EQ(w->boxes.size(), 1u);
  EXPECT_NEAR(w->start.y, 1, 1e-12);
  EXPECT_NE(w->map_source.find("room.yaml"), std::string::npos);
}

struct Bad {
  const char* name;
  std::string yaml;
  std::string pgm;
  DiagId id;
  const char* where;  // expected in the message: file:line
};

TEST(OccupancyMap, BadInputIsAClearErrorWithFileAndLine) {
  const std::string room = RoomPgm();
  const Bad cases[] = {
      {"nokey", "image: m.pgm\norigin: [0, 0, 0]\n", room, DiagId::WorldMapMissingKey,
       "nokey.yaml"},
      {"badres", "image: m.pgm\nresolution: -1\norigin: [0,0,0]\n", room, DiagId::WorldMapBadValue,
       "badres.yaml:2:"},
      {"badorigin", "image: m.pgm\nresolution: 0.05\norigin: [0, 0]\n", room,
       DiagId::WorldMapBadValue, "badorigin.yaml:3:"},
      {"nan", "image: m.pgm\nresolution: nan\norigin: [0,0,0]\n", room, DiagId::WorldMapBadValue,
       "nan.yaml:2:"},
      {"badline", "image: m.pgm\njust words\nresolution: 1\norigin: [0,0,0]\n", room,
       DiagId::WorldMapBadLine, "badline.yaml:2:"},
      {"mode", "image: m.pgm\nresolution: 1\norigin: [0,0,0]\nmode: fancy\n", room,
       DiagId::WorldMapBadValue, "mode.yaml:4:"},
      {"negate", "image: m.pgm\nresolution: 1\norigin: [0,0,0]\nnegate: 0.5\n", room,
       DiagId::WorldMapBadValue, "negate.yaml:4:"},
      {"noimage", "image: missing.pgm\nresolution: 1\norigin: [0,0,0]\n", "", DiagId::WorldMapImage,
       "noimage.yaml:1:"},
      {"png", "image: m.pgm\nresolution: 1\norigin: [0,0,0]\n", "\x89PNG\r\n\x1a\n....",
       DiagId::WorldMapBadPgm, "m.pgm"},
      {"magic", "image: m.pgm\nresolution: 1\norigin: [0,0,0]\n", "P6 1 1 255\n\x01\x02\x03",
       DiagId::WorldMapBadPgm, "m.pgm:1:1"},
      {"truncated", "image: m.pgm\nresolution: 1\norigin: [0,0,0]\n", "P5 4 4 255\n\x01\x02",
       DiagId::WorldMapBadPgm, "m.pgm:"},
      {"toolarge", "image: m.pgm\nresolution: 1\norigin: [0,0,0]\n", "P5 100000 100000 255\n",
       DiagId::WorldMapTooLarge, "m.pgm:1:1"},
      {"abovemax", "image: m.pgm\nresolution: 1\norigin: [0,0,0]\n", "P2 2 1 10\n3 11\n",
       DiagId::WorldMapBadPgm, "m.pgm:"},
      {"noheight", "image: m.pgm\nresolution: 1\norigin: [0,0,0]\n", "P2 2\n",
       DiagId::WorldMapBadPgm, "m.pgm:"},
  };
  for (const Bad& c : cases) {
    const fs::path dir = Dir() / c.name;
    fs::create_directories(dir);
    std::ofstream(dir / (std::string(c.name) + ".yaml"), std::ios::binary) << c.yaml;
    if (!c.pgm.empty()) std::ofstream(dir / "m.pgm", std::ios::binary) << c.pgm;
    SourceManager sm;
    DiagnosticEngine d;
    auto w = LoadWorld((dir / (std::string(c.name) + ".yaml")).string(), sm, d);
    EXPECT_FALSE(w.has_value()) << c.name;
    ASSERT_TRUE(HasDiag(d, c.id)) << c.name << ": " << FirstMessage(sm, d);
    EXPECT_NE(FirstMessage(sm, d).find(c.where), std::string::npos)
        << c.name << ": " << FirstMessage(sm, d);
  }
}

TEST(OccupancyMap, AtTheCellLimitAndOnePast) {
  // The header alone decides: the limit's square is accepted as far as the
  // size check (then the missing pixels are an error of their own).
  const size_t side = 4096;
  static_assert(limits::kMaxMapCells == 4096u * 4096u);
  SourceManager sm;
  DiagnosticEngine at, past;
  ParsePgm(sm, sm.Add("at.pgm", fmt::format("P5 {} {} 255\n", side, side)), at);
  EXPECT_FALSE(HasDiag(at, DiagId::WorldMapTooLarge));
  EXPECT_TRUE(HasDiag(at, DiagId::WorldMapBadPgm));
  ParsePgm(sm, sm.Add("past.pgm", fmt::format("P5 {} {} 255\n", side, side + 1)), past);
  EXPECT_TRUE(HasDiag(past, DiagId::WorldMapTooLarge));
}

TEST(OccupancyMap, TooManyWallsAreAnErrorAtTheLimit) {
  // A checkerboard: every cell edge is a wall.
  OccupancyGrid g;
  g.width = 300;
  g.height = 300;
  g.resolution = 0.1;
  g.cells.resize(300 * 300);
  for (int r = 0; r < 300; ++r) {
    for (int c = 0; c < 300; ++c) {
      g.cells[static_cast<size_t>(r * 300 + c)] =
          (r + c) % 2 ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
    }
  }
  DiagnosticEngine d;
  EXPECT_EQ(GridWalls(g, d, {}).size(), limits::kMaxMapSegments);
  EXPECT_TRUE(HasDiag(d, DiagId::WorldMapTooManyWalls));
  // An error: the world the map is part of is refused, not run with walls missing.
  EXPECT_EQ(d.ErrorCount(), 1u);
}

TEST(OccupancyMap, AStartOnAnOccupiedCellOrOffTheGridIsRefused) {
  std::string s = "P2 2 2 255\n0 0\n0 0\n";
  Put("full.pgm", s);
  const std::string yaml = Put("full.yaml", "image: full.pgm\nresolution: 1\norigin: [-1,-1,0]\n");
  SourceManager sm;
  DiagnosticEngine d;
  EXPECT_FALSE(LoadWorld(yaml, sm, d).has_value());
  EXPECT_TRUE(HasDiag(d, DiagId::WorldMapStartNotFree));
  EXPECT_NE(FirstMessage(sm, d).find("the start (0, 0) is an occupied cell"), std::string::npos)
      << FirstMessage(sm, d);
  // (0, 0) is not on this map at all.
  const std::string away = Put("away.yaml", "image: full.pgm\nresolution: 1\norigin: [5, 5, 0]\n");
  DiagnosticEngine d2;
  EXPECT_FALSE(LoadWorld(away, sm, d2).has_value());
  EXPECT_TRUE(HasDiag(d2, DiagId::WorldStartOutsideMap));
}

}  // namespace
}  // namespace ilmr::sim::testing
