// World files: the bundled worlds parse cleanly and have what their
// description promises; bad lines are errors with file:line:col, each one
// reported, and a world with any error is refused (worlds fail closed;
// tests/reliability/worlds_fail_closed_test.cpp runs each case through
// ilmr-run).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_test_util.h"
#include "tests/common/temp_dir.h"

namespace ilmr::sim {
namespace {

using testing::BundledWorld;
using testing::HasDiag;
using testing::WorldFromText;

TEST(World, BundledNames) {
  const auto names = BundledWorldNames();
  const std::vector<std::string_view> want = {"boxpath",   "boxroom", "boxroom_seed", "corridor",
                                              "course",    "dock",    "hall",         "lab",
                                              "lcorridor", "office",  "open",         "yard"};
  EXPECT_EQ(names, want);
}

TEST(World, OpenIsEmpty) {
  const World w = BundledWorld("open");
  EXPECT_TRUE(w.has_start);
  EXPECT_TRUE(w.Obstacles().empty());
  EXPECT_TRUE(w.doors.empty());
}

TEST(World, OfficeHasLabCorridorAndDoorsOnBothSides) {
  const World w = BundledWorld("office");
  EXPECT_EQ(w.name, "office");
  int left = 0, right = 0;
  for (const Door& d : w.doors) {
    EXPECT_TRUE(d.on_wall) << d.name;
    EXPECT_GE(d.Width(), kMinDoorWidth - 1e-9) << d.name;
    EXPECT_LE(d.Width(), kMaxDoorWidth + 1e-9) << d.name;
    if (d.name.starts_with("left")) {
      ++left;
      EXPECT_DOUBLE_EQ(d.Center().y, 1);
    }
    if (d.name.starts_with("right")) {
      ++right;
      EXPECT_DOUBLE_EQ(d.Center().y, -1);
    }
  }
  EXPECT_GE(left, 3);
  EXPECT_GE(right, 3);
  // The door's gap is really cut: no wall crosses the lab door's centre.
  for (const Segment& s : w.walls) {
    EXPECT_GT(PointSegmentDistance({0, 0}, s), 0.4);
  }
  EXPECT_TRUE(w.charger.has_value());
  EXPECT_FALSE(w.targets.empty());
  EXPECT_FALSE(w.boxes.empty());
}

TEST(World, YardHasRoomForWorkpartnersTurningCircle) {
  const World w = BundledWorld("yard");
  // Circles of radius 4 m (curvature 0.25) on either side of the start pose,
  // plus half the robot's length of clearance.
  for (double side : {-1.0, 1.0}) {
    const Vec2 c{w.start.x - side * 4 * std::sin(w.start.h),
                 w.start.y + side * 4 * std::cos(w.start.h)};
    for (const Segment& s : w.Obstacles()) {
      EXPECT_GT(PointSegmentDistance(c, s), 4 + 1.5);
    }
  }
}

TEST(World, ElementsParse) {
  SourceManager sm;
  DiagnosticEngine d;
  const World w = WorldFromText(
      "# comment\nname t\nstart 1 2 90\nwall 0 0 10 0 10 5\ndoor 4 0 5 0 main\n"
      "box 3 3 1 2 45\ntarget b red 5 5 0.3 path 1 5 5 7 5\ncharger 9 4 -90\n",
      sm, d);
  EXPECT_EQ(d.All().size(), 0u);
  EXPECT_EQ(w.name, "t");
  EXPECT_NEAR(w.start.h, std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(w.walls.size(), 3u);  // the door splits the first of two segments
  ASSERT_EQ(w.doors.size(), 1u);
  EXPECT_EQ(w.doors[0].name, "main");
  ASSERT_EQ(w.boxes.size(), 1u);
  EXPECT_DOUBLE_EQ(w.boxes[0].half_width, 1);
  ASSERT_EQ(w.targets.size(), 1u);
  EXPECT_DOUBLE_EQ(w.targets[0].radius, 0.3);
  // A moving target goes back and forth at its speed.
  EXPECT_NEAR(w.targets[0].PositionAt(1).x, 6, 1e-12);
  EXPECT_NEAR(w.targets[0].PositionAt(3).x, 6, 1e-12);
  EXPECT_NEAR(w.targets[0].PositionAt(4).x, 5, 1e-12);
  ASSERT_TRUE(w.charger.has_value());
  EXPECT_NEAR(w.charger->h, -std::numbers::pi / 2, 1e-12);
}

TEST(World, BadLinesAreErrorsWithFileLineAndColumn) {
  SourceManager sm;
  DiagnosticEngine d;
  const World w = WorldFromText(
      "start 0 0 0\nwal 0 0 1 1\nwall 0 0 1\nbox 1 x 1 1\ndoor 0 5 3 5\ndoor 10 10 11 10\n"
      "start 1 1 1\nwall 0 0 4 0\n",
      sm, d, "bad.world");
  // Each bad line is an error of its own; a door of an odd width or on no
  // wall is only warned about (it cuts no more wall than it says).
  EXPECT_EQ(d.ErrorCount(), 4u);
  EXPECT_TRUE(HasDiag(d, DiagId::WorldUnknownElement));
  EXPECT_TRUE(HasDiag(d, DiagId::WorldBadLine));
  EXPECT_TRUE(HasDiag(d, DiagId::WorldBadNumber));
  EXPECT_TRUE(HasDiag(d, DiagId::WorldDoorWidth));
  EXPECT_TRUE(HasDiag(d, DiagId::WorldDoorNotOnWall));
  EXPECT_TRUE(HasDiag(d, DiagId::WorldDuplicate));
  // The parser read on past each bad line.
  EXPECT_EQ(w.walls.size(), 1u);
  const std::string first = FormatText(sm, d.All()[0]);
  EXPECT_NE(first.find("bad.world:2:1:"), std::string::npos) << first;
  EXPECT_NE(first.find("did you mean `wall`"), std::string::npos) << first;
  EXPECT_NE(first.find("[WorldUnknownElement]"), std::string::npos) << first;
  EXPECT_NE(first.find("bad.world:2:1: error:"), std::string::npos) << first;
  const std::string second = FormatText(sm, d.All()[1]);
  EXPECT_NE(second.find("bad.world:3:1: error: cannot parse `wall 0 0 1`"), std::string::npos)
      << second;
  EXPECT_NE(second.find("wall X1 Y1 X2 Y2"), std::string::npos) << second;
  const std::string third = FormatText(sm, d.All()[2]);
  EXPECT_NE(third.find("bad.world:4:7: error: `x` is not a finite number"), std::string::npos)
      << third;
  // Through LoadWorld the same text is refused.
  SourceManager sm2;
  DiagnosticEngine d2;
  test::TempDir dir("ilmr-world-test");
  EXPECT_FALSE(LoadWorld(dir.Write("bad.world", sm.File(0).Text()), sm2, d2).has_value());
}

TEST(World, APersonIsATargetThatContactsNameAsAPerson) {
  SourceManager sm;
  DiagnosticEngine d;
  const World w = WorldFromText(
      "start 0 0 0\nperson p1 red 5 0\ntarget ball red 3 3\ntarget walker blue 0 5 0.3 path 0.5 "
      "4 5\n",
      sm, d);
  EXPECT_EQ(d.All().size(), 0u);
  ASSERT_EQ(w.targets.size(), 3u);
  EXPECT_DOUBLE_EQ(w.targets[0].radius, 0.25);
  EXPECT_EQ(w.targets[0].Label(), "person p1");
  EXPECT_EQ(w.targets[1].Label(), "target ball");
  EXPECT_EQ(w.targets[2].Label(), "person walker");  // a target that walks
}

// BAD-INPUTS W-07: degenerate geometry is normalised with a warning, the
// same way every time: a zero-length wall segment is dropped (the rest of its
// polyline kept), a second door or target with a taken name is renamed.
TEST(World, DegenerateGeometryIsNormalisedWithAWarning) {
  for (int run = 0; run < 2; ++run) {
    SourceManager sm;
    DiagnosticEngine d;
    const World w = WorldFromText(
        "start 0 0 0\nwall 0 2 4 2 4 2 4 5\nwall 0 -2 0 -2\ndoor 1 2 2 2 lab\n"
        "door 2.5 2 3.5 2 lab\ntarget t red 5 5\ntarget t blue 6 6\ntarget t green 7 7\n",
        sm, d, "degenerate.world");
    EXPECT_EQ(d.ErrorCount(), 0u);
    EXPECT_TRUE(HasDiag(d, DiagId::WorldZeroLengthWall));
    EXPECT_TRUE(HasDiag(d, DiagId::WorldDuplicateName));
    for (const Segment& s : w.walls) EXPECT_GT(s.Length(), 0);
    ASSERT_EQ(w.doors.size(), 2u);
    EXPECT_EQ(w.doors[0].name, "lab");
    EXPECT_EQ(w.doors[1].name, "lab_2");
    EXPECT_TRUE(w.doors[1].on_wall);  // the wall around it kept
    ASSERT_EQ(w.targets.size(), 3u);
    EXPECT_EQ(w.targets[1].name, "t_2");
    EXPECT_EQ(w.targets[2].name, "t_3");
    const std::string text = FormatText(sm, d.All()[0]);
    EXPECT_NE(text.find("degenerate.world:2:"), std::string::npos) << text;
    EXPECT_NE(text.find("zero length at (4, 2)"), std::string::npos) << text;
  }
}

TEST(World, MissingStartIsAWarning) {
  SourceManager sm;
  DiagnosticEngine d;
  const World w = WorldFromText("wall 0 0 1 0\n", sm, d);
  EXPECT_TRUE(HasDiag(d, DiagId::WorldNoStart));
  EXPECT_FALSE(w.has_start);
}

TEST(World, GarbageGivesAShortReport) {
  std::string junk;
  for (int i = 0; i < 5000; ++i) junk += "\xff zz\n";
  SourceManager sm;
  DiagnosticEngine d;
  WorldFromText(junk, sm, d);
  EXPECT_TRUE(HasDiag(d, DiagId::WorldTooManyWarnings));
  EXPECT_LE(d.All().size(), kMaxWorldWarnings + 2);
  EXPECT_GT(d.ErrorCount(), kMaxWorldWarnings);  // each a refusal (and WorldNoStart)
  // A binary file: one error at its first control byte, not one per line.
  DiagnosticEngine b;
  WorldFromText(junk + std::string("\x01\0\0", 3), sm, b);
  EXPECT_EQ(b.All().size(), 1u);
  EXPECT_TRUE(HasDiag(b, DiagId::WorldNotText));
}

TEST(World, UnknownNameAndMissingFile) {
  SourceManager sm;
  DiagnosticEngine d;
  EXPECT_FALSE(LoadWorld("ofice", sm, d).has_value());
  EXPECT_TRUE(HasDiag(d, DiagId::WorldUnknown));
  EXPECT_FALSE(LoadWorld("/nonexistent/x.world", sm, d).has_value());
  EXPECT_TRUE(HasDiag(d, DiagId::WorldFileMissing));
}

TEST(World, FilePathLoads) {
  SourceManager sm;
  DiagnosticEngine d;
  auto w = LoadWorld(std::string(ILMR_SOURCE_DIR) + "/simulator/worlds/office.world", sm, d);
  ASSERT_TRUE(w.has_value());
  EXPECT_EQ(d.All().size(), 0u);
  EXPECT_EQ(w->walls.size(), BundledWorld("office").walls.size());
}

}  // namespace
}  // namespace ilmr::sim
