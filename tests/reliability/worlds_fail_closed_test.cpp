// Worlds fail closed (issue 27 item 5; BAD-INPUTS W-01, W-04, W-05): a line
// that does not parse (a bad, NaN or infinite number, an unknown element,
// the wrong number of values), an empty, comment-only or binary file, a NaN
// start, a start inside an obstacle or a person, a start off the map, and a
// missing or corrupt map_server map are each refused with file:line:col and
// the diagnostic's id — by the one loader (sim::LoadWorldFor), by ilmr-run
// (exit 2, nothing runs) and by ilmr-sim-node (exit 2 before any ROS 2 node
// starts). A wall with a NaN end used to be dropped and the robot drove
// through where it stood.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "model/robot_model.h"
#include "simulator/simulator.h"
#include "tests/reliability/run_fixture.h"

namespace {

using namespace ilmr;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_support::Exec;

using Loaded = testing_support::LoadedWorld;

class WorldsFailClosed : public testing_support::TempDirTest {
 protected:
  // The world file `name` with `text`, loaded as every tool loads it.
  std::unique_ptr<Loaded> Load(const std::string& name, const std::string& text) {
    auto l = std::make_unique<Loaded>();
    l->world = sim::LoadWorldFor(Write(name, text), DefaultRobotModel(), l->sm, l->diags);
    return l;
  }
  // ilmr-run on a short drive in that world.
  Exec Run(const std::string& world_file) {
    const std::string task = Write("go.ilmr", "speed(0.5)\ngoahead(8)\n");
    return testing_support::Sh(std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q --world " +
                                   Path(world_file) + " " + task,
                               30);
  }
  // Loaded and run: refused with `where` (file:line:col: error: …) and `id`,
  // and ilmr-run exits 2 with the same line.
  void ExpectRefused(const std::string& name, const std::string& text, DiagId id,
                     const std::string& where) {
    auto l = Load(name, text);
    EXPECT_FALSE(l->world.has_value()) << name;
    EXPECT_TRUE(l->Has(id)) << l->Text();
    EXPECT_THAT(l->Text(), HasSubstr(where)) << l->Text();
    EXPECT_THAT(l->Text(), HasSubstr(fmt::format("[{}]", Info(id).name)));
    Exec r = Run(name);
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_THAT(r.out, HasSubstr(where));
    EXPECT_THAT(r.out, Not(HasSubstr("completed")));
  }
};

// ---- W-04: lines that do not parse ------------------------------------------

TEST_F(WorldsFailClosed, AWallWithANaNEndIsRefusedNotDropped) {
  ExpectRefused("nan.world", "name n\nstart 0 0 0\nwall 4 -3 4 nan\n", DiagId::WorldBadNumber,
                "nan.world:3:13: error: `nan` is not a finite number; the world is refused");
}

TEST_F(WorldsFailClosed, InfinityIsNoCoordinate) {
  ExpectRefused("inf.world", "start 0 0 0\nbox 4 0 inf 1\n", DiagId::WorldBadNumber,
                "inf.world:2:9: error: `inf` is not a finite number");
}

TEST_F(WorldsFailClosed, AMisspeltElementIsRefusedWithASuggestion) {
  ExpectRefused("typo.world", "start 0 0 0\nwal 4 -3 4 3\n", DiagId::WorldUnknownElement,
                "typo.world:2:1: error: unknown world element `wal`; did you mean `wall`?");
}

TEST_F(WorldsFailClosed, ABadNumberIsRefusedAtItsColumn) {
  ExpectRefused("bad.world", "start 0 0 0\nbox 4 O.5 1 1\n", DiagId::WorldBadNumber,
                "bad.world:2:7: error: `O.5` is not a finite number");
}

TEST_F(WorldsFailClosed, TheWrongNumberOfValuesIsRefused) {
  ExpectRefused("arity.world", "start 0 0 0\nwall 4 -3 4\n", DiagId::WorldBadLine,
                "arity.world:2:1: error: cannot parse `wall 4 -3 4`: expected `wall X1 Y1 X2 Y2");
  ExpectRefused("size.world", "start 0 0 0\nbox 4 0 0 1\n", DiagId::WorldBadLine,
                "size.world:2:1: error: cannot parse `box 4 0 0 1`");
}

TEST_F(WorldsFailClosed, EveryBadLineIsReportedNotOnlyTheFirst) {
  auto l = Load("two.world", "start 0 0 0\nwal 1 1 2 2\nwall 4 -3 4 nan\nwall 5 0 5\n");
  EXPECT_FALSE(l->world.has_value());
  EXPECT_EQ(l->diags.ErrorCount(), 3u) << l->Text();
  EXPECT_THAT(l->Text(), HasSubstr("two.world:2:1: error:"));
  EXPECT_THAT(l->Text(), HasSubstr("two.world:3:13: error:"));
  EXPECT_THAT(l->Text(), HasSubstr("two.world:4:1: error:"));
}

TEST_F(WorldsFailClosed, ASecondChargerOrStartIsRefused) {
  ExpectRefused("twice.world", "start 0 0 0\ncharger 5 2 180\ncharger 5 -2 180\n",
                DiagId::WorldDuplicate,
                "twice.world:3:1: error: `charger` is given twice, first at line 2");
}

// ---- empty and binary files ---------------------------------------------------

TEST_F(WorldsFailClosed, AnEmptyOrCommentOnlyFileIsNoOpenWorld) {
  ExpectRefused("empty.world", "", DiagId::WorldEmpty,
                "empty.world:1:1: error: the world file has no element");
  ExpectRefused("comments.world", "# only a comment\n\n   \n", DiagId::WorldEmpty,
                "comments.world:1:1: error: the world file has no element");
}

TEST_F(WorldsFailClosed, ABinaryFileIsRefusedAtItsFirstControlByte) {
  ExpectRefused("bin.world", std::string("start 0 0 0\nwa\0ll\n", 18), DiagId::WorldNotText,
                "bin.world:2:3: error: byte 0x00 is not text");
  // /dev/urandom-like junk without a NUL: its first control byte.
  ExpectRefused("junk.world", "\xff\xfe\x07zz\n", DiagId::WorldNotText,
                "junk.world:1:3: error: byte 0x07 is not text");
}

// ---- W-05: the start pose -------------------------------------------------------

TEST_F(WorldsFailClosed, ANaNStartIsRefusedNotTakenForTheOrigin) {
  ExpectRefused("nanstart.world", "name x\nstart nan 0 0\n", DiagId::WorldBadNumber,
                "nanstart.world:2:7: error: `nan` is not a finite number");
}

TEST_F(WorldsFailClosed, AStartOnAPersonIsRefused) {
  ExpectRefused("onperson.world", "start 0 0 0\nperson p1 red 0.5 0\n",
                DiagId::WorldStartInCollision,
                "onperson.world:1:1: error: the start pose (0, 0, 0.0°)");
  auto l = Load("onperson.world", "start 0 0 0\nperson p1 red 0.5 0\n");
  EXPECT_THAT(l->Text(), HasSubstr("footprint on person p1"));
}

// A 4 x 4 P2 map of 1 m cells from (0, 0): free inside a ring of walls, one
// unknown cell.
std::string RingPgm() {
  return "P2\n4 4\n255\n0 0 0 0\n0 254 205 0\n0 254 254 0\n0 0 0 0\n";
}

TEST_F(WorldsFailClosed, AStartOutsideTheMapOrOnAnUnknownCellIsRefused) {
  Write("ring.pgm", RingPgm());
  Write("ring.yaml", "image: ring.pgm\nresolution: 1.0\norigin: [0.0, 0.0, 0.0]\n");
  ExpectRefused(
      "outside.world", "map ring.yaml\nstart 10 1.5 0\n", DiagId::WorldStartOutsideMap,
      "outside.world:2:1: error: the start (10, 1.5) lies outside the map (0…4 m by 0…4 m)");
  // The image's second row from the top is y 2…3; its third cell (x 2…3)
  // is unknown (205: between free_thresh and occupied_thresh).
  ExpectRefused("unknown.world", "map ring.yaml\nstart 2.5 2.5 0\n", DiagId::WorldMapStartNotFree,
                "unknown.world:2:1: error: the start (2.5, 2.5) is an unknown cell of the map");
  // A map_server map alone starts at (0, 0): here a corner of the grid's wall.
  auto l = std::make_unique<Loaded>();
  l->world = sim::LoadWorldFor(Path("ring.yaml"), DefaultRobotModel(), l->sm, l->diags);
  EXPECT_FALSE(l->world.has_value());
  EXPECT_TRUE(l->Has(DiagId::WorldMapStartNotFree)) << l->Text();
  EXPECT_THAT(l->Text(), HasSubstr("ring.yaml:1:1: error: the start (0, 0) is an occupied cell"));
  Exec r = Run("ring.yaml");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("[WorldMapStartNotFree]"));
}

// ---- W-01: a missing or corrupt map --------------------------------------------

TEST_F(WorldsFailClosed, AMissingOrCorruptMapIsRefused) {
  Write("noimage.yaml", "image: gone.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  Write("corrupt.pgm", "P2\n4 4\n255\n0 0 0\n");
  Write("corrupt.yaml", "image: corrupt.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  Write("nan.yaml", "image: corrupt.pgm\nresolution: nan\norigin: [0, 0, 0]\n");
  ExpectRefused("a.world", "start 0 0 0\nmap noimage.yaml\n", DiagId::WorldMapImage,
                "noimage.yaml:1:1: error: cannot read the map image");
  ExpectRefused("b.world", "start 0 0 0\nmap corrupt.yaml\n", DiagId::WorldMapBadPgm,
                "error: malformed PGM image");
  ExpectRefused("c.world", "start 0 0 0\nmap nan.yaml\n", DiagId::WorldMapBadValue,
                "nan.yaml:2:1: error: `resolution` of the map is `nan`");
  Exec direct = Run("corrupt.yaml");
  EXPECT_EQ(direct.code, 2) << direct.out;
  EXPECT_THAT(direct.out, HasSubstr("[WorldMapBadPgm]"));
}

// ---- the other tools load worlds through the same function ---------------------

TEST_F(WorldsFailClosed, IlmrSimNodeRefusesTheSameWorldBeforeItStarts) {
  const std::string node = std::string(ILMR_BINARY_DIR) + "/tools/sim_node/ilmr-sim-node";
  if (!std::filesystem::exists(node)) GTEST_SKIP() << "no ilmr-sim-node in this build";
  const std::string w = Write("nan.world", "name n\nstart 0 0 0\nwall 4 -3 4 nan\n");
  Exec r = testing_support::Sh(node + " --duration 1 --world " + w, 30);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("nan.world:3:13: error: `nan` is not a finite number"));
  EXPECT_THAT(r.out, HasSubstr("[WorldBadNumber]"));
}

TEST_F(WorldsFailClosed, EveryBundledWorldLoadsWithoutAnyDiagnostic) {
  // ilmr-mcp serves the bundled worlds only, through sim::LoadWorld: none of
  // them may carry a line the rules above refuse.
  for (std::string_view name : sim::BundledWorldNames()) {
    SourceManager sm;
    DiagnosticEngine d;
    EXPECT_TRUE(sim::LoadWorldFor(name, DefaultRobotModel(), sm, d).has_value()) << name;
    EXPECT_EQ(d.All().size(), 0u) << name;
  }
}

}  // namespace
