// Issue 28, items 3 and 4, through ilmr-run's code path: movements that find
// their way (`gotoxy`/`gotorelxy` with `r` to a pose behind or beside the
// robot; a movement the robot cannot make refused at once with an id) and
// commands that honour every parameter (the scanner's sides, `savepos(…,
// laser)` at the beam's hit, `actuator(brake,on)` braking the drive, a
// recorded path kept in a file for the next run).
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "simulator/faults.h"
#include "tests/reliability/run_fixture.h"
#include "tools/run/path_files.h"

namespace {

using namespace ilmr;
using ::testing::HasSubstr;
using ::testing::Not;

class Movements : public testing_support::TempDirTest {
 protected:
  tools::RunSummary Run(const std::string& task, const std::string& robot = "moro",
                        const std::string& world = "open") {
    tools::RunOptions o;
    o.robot = robot;
    o.world = world;
    o.max_time = 120;
    tools::RunSummary s = RunIn(o, task);
    EXPECT_TRUE(s.loaded) << s.error;
    return s;
  }
  static std::optional<DiagId> FirstId(const tools::RunSummary& s) {
    return s.failures.empty() ? std::nullopt : s.failures.front().id;
  }
};

double HeadingErrorDeg(double h_rad, double want_deg) {
  const double d = std::remainder(h_rad * 180 / M_PI - want_deg, 360.0);
  return std::abs(d);
}

// gotoxy(-3,0,180,r): the goal behind the robot, facing away from it. The
// single Bezier there lines its control points up and turns about on the
// spot; before, it passed the curvature check and the robot left its path
// (RunFollowFailed at 5.5 s). Now a manoeuvre the vehicle can follow.
TEST_F(Movements, AGoalBehindTheRobotIsReachedWithR) {
  for (const char* robot : {"moro", "workpartner", "diffdrive"}) {
    SCOPED_TRACE(robot);
    const std::string max = std::string(robot) == "workpartner" ? "-6" : "-3";
    const tools::RunSummary s = Run("speed(0.3)\ngotoxy(" + max + ",0,180,r)\n", robot);
    EXPECT_TRUE(s.completed) << s.why;
    EXPECT_NEAR(s.final_pose.x, std::stod(max), 0.15);
    EXPECT_NEAR(s.final_pose.y, 0, 0.15);
    EXPECT_LT(HeadingErrorDeg(s.final_pose.h, 180), 10);
    EXPECT_EQ(s.collisions, 0u);
  }
}

// Without `r` the same goal is refused before the robot moves, with the
// curvature the cusp would take.
TEST_F(Movements, AGoalBehindWithoutRIsRefusedAtOnce) {
  const tools::RunSummary s = Run("speed(0.3)\ngotoxy(-3,0,180)\n");
  EXPECT_FALSE(s.completed);
  EXPECT_EQ(FirstId(s), DiagId::RunPlanNeedsReverse);
  EXPECT_LT(s.distance, 0.01);
  EXPECT_THAT(s.why, Not(HasSubstr("needs curvature 0.000")));
}

// Beside the robot and facing back: before, "no admissible path after
// backing up 32.0 m" (RunPlanNoReverse).
TEST_F(Movements, PosesBesideTheRobotAreReachedWithR) {
  struct Case {
    const char* move;
    double x, y, h;
  };
  for (const Case& c : {Case{"gotoxy(0,2,180,r)", 0, 2, 180}, Case{"gotoxy(0,1,0,r)", 0, 1, 0},
                        Case{"gotorelxy(0,-1.5,0,r)", 0, -1.5, 0}}) {
    SCOPED_TRACE(c.move);
    const tools::RunSummary s = Run(std::string("speed(0.3)\n") + c.move + "\n");
    EXPECT_TRUE(s.completed) << s.why;
    EXPECT_NEAR(s.final_pose.x, c.x, 0.15);
    EXPECT_NEAR(s.final_pose.y, c.y, 0.15);
    EXPECT_LT(HeadingErrorDeg(s.final_pose.h, c.h), 12);
  }
}

// A robot saved where it started comes back there: the seed's pattern of
// returning to a saved start (savepos, then gotoxy(start, r)).
TEST_F(Movements, ReturningToASavedStartBehindTheRobotCompletes) {
  const tools::RunSummary s =
      Run("s = savepos(start)\nwait(s)\nspeed(0.4)\ngoahead(3)\ngotoxy(start,r)\n");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_pose.x, 0, 0.15);
  EXPECT_NEAR(s.final_pose.y, 0, 0.15);
}

// Seed Test 2's corridor (lcorridor) turned 8° to the left of the robot's
// heading. turn(left) held its heading while it waited for room and was
// refused 3 of 3 ("the way ahead is blocked 0.20 m on"); now it follows the
// wall on its side until the side corridor opens, and turns into it.
constexpr const char* kLCorridor8 =
    "name lcorridor8\nstart 0 0 0\n"
    "wall -2.1197 0.7119  6.7927 1.9645  5.2618 12.8574\n"
    "wall -1.8414 -1.2686  9.0516 0.2623  7.2423 13.1358\n"
    "wall -1.8414 -1.2686  -2.1197 0.7119\n"
    "wall 5.2618 12.8574  7.2423 13.1358\n";

TEST_F(Movements, TurnLeftFollowsARotatedCorridorsWallUntilThereIsRoom) {
  const std::string world = Write("lcorridor8.world", kLCorridor8);
  for (uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    tools::RunOptions o;
    o.world = world;
    o.seed = seed;
    o.max_time = 120;
    const tools::RunSummary s = RunIn(o, "speed(0.3)\nt = turn(left)\nwait(t)\n");
    EXPECT_TRUE(s.completed) << s.why;
    EXPECT_TRUE(s.failures.empty()) << "the turn was not refused";
    EXPECT_EQ(s.collisions, 0u);
    EXPECT_GT(s.final_pose.y, 1.5) << "it turned into the side corridor";
    EXPECT_LT(HeadingErrorDeg(s.final_pose.h, 98), 10);
  }
}

// Figure 20's first turn in the seed's proportions (boxroom_seed: a 2.0 m
// corridor, 1.0 m doors): gotoxy(door) leaves MoRo half its length through
// the lab's door, its front 0.44 m from the corridor's far wall, and
// turn(right) was refused ("the way ahead is blocked 0.40 m on"). Now it
// backs up into the door, through space it has seen free, and turns there.
TEST_F(Movements, TurnRightBacksUpIntoTheDoorWhenTheCorridorIsTooNarrowAhead) {
  for (uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    tools::RunOptions o;
    o.world = "boxroom_seed";
    o.seed = seed;
    o.max_time = 120;
    const tools::RunSummary s = RunIn(o,
                                      "obsavoid(on)\nd = sensor(scanner,door)\nwait(d)\n"
                                      "speed(0.3)\ngotoxy(d)\nok = turn(right)\nwait(ok)\n");
    EXPECT_TRUE(s.completed) << s.why;
    EXPECT_TRUE(s.failures.empty()) << "the turn was not refused";
    EXPECT_EQ(s.collisions, 0u);
    EXPECT_TRUE(s.contacts.empty());
    EXPECT_NE(std::find(s.note_ids.begin(), s.note_ids.end(), DiagId::RunTurnBacksUp),
              s.note_ids.end());
    EXPECT_LT(HeadingErrorDeg(s.final_pose.h, -90), 10);
    EXPECT_GT(s.final_pose.x, 0.6) << "out in the corridor";
    EXPECT_LT(s.final_pose.x, 1.4);
  }
}

// Without room behind it seen free (the robot has just started, facing a
// wall), the turn is refused as before: it never backs up blind.
TEST_F(Movements, TurnRightDoesNotBackUpIntoSpaceNotSeen) {
  const std::string world = Write("facing.world", "name facing\nstart 0 0 0\nwall 1.4 -3 1.4 3\n");
  tools::RunOptions o;
  o.world = world;
  o.max_time = 60;
  const tools::RunSummary s = RunIn(o, "speed(0.3)\nok = turn(right)\nwait(ok)\n");
  ASSERT_FALSE(s.failures.empty());
  EXPECT_EQ(s.failures.front().id, DiagId::RunTurnNoRoom);
  EXPECT_THAT(s.failures.front().note, HasSubstr("before the way ahead is blocked"));
  EXPECT_LT(s.distance, 0.02) << "it did not move";
}

// Workpartner reversing the way it came in a 2 m corridor (followpath(home)
// cannot turn it about there): its steering went from one lock to the other
// and the body swung 14.5° about its axle in 0.3 m of travel, into the
// corridor's wall at 0.21 m/s. Now the field stops it and holds the joint
// before the swing meets the wall: no contact, and the run says why.
TEST_F(Movements, AnArticulatedBodySwingingOntoAWallIsStoppedWithItsJointHeld) {
  const tools::RunSummary s =
      Run("speed(0.3)\nobsavoid(on)\ngoahead(8)\nh = followpath(home)\nwait(h)\n", "workpartner",
          "corridor");
  EXPECT_EQ(s.collisions, 0u) << s.why;
  EXPECT_TRUE(s.contacts.empty());
  EXPECT_NE(std::find(s.note_ids.begin(), s.note_ids.end(), DiagId::RunFieldSwing),
            s.note_ids.end());
  // Against the wall, which stays, the stop latches: a controlled stop.
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("[RunFieldHeld]"));
}

// movemode(parking): before, a movement waited silently to --max-time.
TEST_F(Movements, AMovementInParkingModeFailsAtOnceWithItsId) {
  const tools::RunSummary s = Run("m = movemode(parking)\nwait(m)\ngoahead(1)\n", "workpartner");
  EXPECT_FALSE(s.completed);
  EXPECT_EQ(FirstId(s), DiagId::RunMovementHeld);
  EXPECT_LT(s.sim_time, 3.0) << "refused at once, not at --max-time";
  EXPECT_THAT(s.why, HasSubstr("movement mode `parking`"));
  // Handled by the task, the run goes on: back to wheels, then it drives.
  const tools::RunSummary back =
      Run("m = movemode(parking)\nwait(m)\ng = goahead(1)\nwait(g)\nw = movemode(wheels)\nwait(w)\n"
          "goahead(1)\n",
          "workpartner");
  EXPECT_TRUE(back.completed) << back.why;
  EXPECT_NEAR(back.final_pose.x, 1.0, 0.1);
}

// actuator(brake,on) had no effect on motion. Now the simulated drive brakes
// and the movement on its way fails with the id; one started while the
// brake is on fails at once; released, the robot drives.
TEST_F(Movements, TheBrakeStopsTheDriveAndHoldsTheRobot) {
  const tools::RunSummary on_the_way = Run("speed(0.4)\ngoahead(6)\nwait(2)\nactuator(brake,on)\n");
  EXPECT_FALSE(on_the_way.completed);
  EXPECT_EQ(FirstId(on_the_way), DiagId::RunMovementHeld);
  EXPECT_LT(on_the_way.distance, 1.2) << "it braked, not drove on";
  EXPECT_THAT(on_the_way.why, HasSubstr("the brake is on"));

  const tools::RunSummary released =
      Run("b = actuator(brake,on)\nwait(b)\ng = goahead(1)\nwait(g)\nf = actuator(brake,off)\n"
          "wait(f)\nspeed(0.3)\ngoahead(1)\n");
  EXPECT_TRUE(released.completed) << released.why;
  ASSERT_EQ(released.failures.size(), 1u);
  EXPECT_EQ(released.failures[0].id, DiagId::RunMovementHeld);
  EXPECT_NEAR(released.final_pose.x, 1.0, 0.1);

  // Still on seconds later: the brake's state does not go stale while it
  // holds (it was read once, and after the HAL's 2 s device age a movement
  // started against held wheels).
  const tools::RunSummary later = Run("b = actuator(brake,on)\nwait(b)\nwait(3)\ngoahead(1)\n");
  EXPECT_FALSE(later.completed);
  EXPECT_EQ(FirstId(later), DiagId::RunMovementHeld) << later.why;
  EXPECT_LT(later.sim_time, 5.0);
}

// A corridor whose left wall is 0.6 m from the robot and right wall 2 m.
constexpr const char* kNarrowLeft =
    "name narrow_left\nstart 0 0 0\nwall -5 0.6  25 0.6  25 -2  -5 -2  -5 0.6\n";

// sensor(scanner,left|right) returned the minimum of all beams (0.6 m for
// both). Now each side's nearest echo: the robot drives only if left is
// near and right is far.
TEST_F(Movements, TheScannersSidesAreEachSidesNearestEcho) {
  const std::string world = Write("narrow.world", kNarrowLeft);
  const tools::RunSummary s =
      Run("l = sensor(scanner,left)\nr = sensor(scanner,right)\nwait(l)\nwait(r)\n"
          "if(l < 0.8)\nif(r > 1.8)\nspeed(0.3)\ngoahead(1)\nendif\nendif\n",
          "moro", world);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_pose.x, 1.0, 0.1) << "left is near and right is far";
  const tools::RunSummary all = Run(
      "a = sensor(scanner)\nwait(a)\nif(a < 0.8)\nspeed(0.3)\ngoahead(1)\nendif\n", "moro", world);
  EXPECT_NEAR(all.final_pose.x, 1.0, 0.1) << "the whole scan's nearest is the left wall";
}

// savepos(p,laser) stored the point 0.91 m short of the beam's hit (the
// scanner's mount ahead of the reference point was ignored).
TEST_F(Movements, SavePosWithTheLaserStoresThePointItsBeamHits) {
  const std::string world = Write("wall.world", "name wall_ahead\nstart 0 0 0\nwall 3 -3  3 3\n");
  const tools::RunSummary s = Run(
      "p = savepos(hit,laser)\nwait(p)\nif(p.x > 2.95)\nif(p.x < 3.05)\nspeed(0.3)\ngoahead(0.5)\n"
      "endif\nendif\n",
      "moro", world);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_pose.x, 0.5, 0.1) << "the saved point is on the wall at x = 3";
  // Nothing in range: a failure with its id, not a point 30 m away.
  const tools::RunSummary none = Run("p = savepos(hit,laser)\n");
  EXPECT_FALSE(none.completed);
  EXPECT_EQ(FirstId(none), DiagId::RunLaserNoEcho);
}

// init(x) of something that never publishes: the message reads as English
// (before: "init: no a reading of `x`").
TEST_F(Movements, AnInitThatTimesOutSaysWhatItWaitedFor) {
  const tools::RunSummary s = Run("init(x)\n");
  EXPECT_FALSE(s.completed);
  EXPECT_EQ(FirstId(s), DiagId::RunInitTimeout);
  EXPECT_THAT(s.why, HasSubstr("still waiting for a reading of `x`"));
  EXPECT_THAT(s.why, Not(HasSubstr("no a ")));
}

// init(variable) (seed 4.5.4: "a sensor, service or a variable") waited 10 s
// for a reading of a device `x` and failed. Now it resets the variable, as
// clear(x) does, and waits for the sensors named beside it.
TEST_F(Movements, InitOfATaskVariableResetsIt) {
  const tools::RunSummary s =
      Run("x = 5\ninit(x, scanner)\nif(x == 0)\nspeed(0.3)\ngoahead(1)\nendif\n");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_pose.x, 1.0, 0.1) << "x was reset to 0";
  EXPECT_LT(s.sim_time, 6.0) << "it did not wait for a device `x`";
}

// followtarget after a user who walks on and turns a corner (the seed's
// Workpartner test taught its path this way): before, the robot backed away
// from the user a third of the time (2,050 of 6,002 ticks reversing, gaps of
// 4.0-7.1 m). Now it only ever drives forwards and keeps its distance.
TEST_F(Movements, FollowTargetNeverReversesAfterAWalkingUser) {
  const std::string world = Write(
      "walk.world", "name walk\nstart 0 0 0\ntarget user yellow 4 0 0.25 path 0.4 12 0 12 6 4 6\n");
  tools::RunOptions o;
  o.robot = "workpartner";
  o.world = world;
  o.max_time = 40;
  o.trace_csv = Path("trace.csv");
  const tools::RunSummary s =
      RunIn(o, "speed(0.5)\nf = followtarget(user,3)\nwait(40)\nbreak(followtarget)\n");
  EXPECT_EQ(s.collisions, 0u) << s.why;
  EXPECT_GT(s.distance, 10.0) << "it followed";
  std::ifstream trace(Path("trace.csv"));
  std::string line;
  std::getline(trace, line);  // header: t,x,y,h,v,...
  int rows = 0, reversing = 0;
  while (std::getline(trace, line)) {
    std::stringstream row(line);
    std::string cell;
    for (int i = 0; i < 5 && std::getline(row, cell, ','); ++i) {
    }
    ++rows;
    if (std::stod(cell) < -0.01) ++reversing;
  }
  EXPECT_GT(rows, 3000);
  EXPECT_EQ(reversing, 0);
}

// locmode only distinguished `odo`. Now each mode has its own fix source in
// the simulator: `scanner` matches the scan to the map only where the
// scanner sees enough of the world (none in the open: init(navi) waits in
// vain), `gps` is a position fix of 5 cm with no heading (the robot keeps
// to its path less closely), `automatic` the best, everywhere.
TEST_F(Movements, EachLocModeHasItsOwnFixSource) {
  const std::string init = "l = locmode(scanner)\nwait(l)\ni = init(navi)\n";
  const tools::RunSummary open = Run(init);
  EXPECT_FALSE(open.completed);
  EXPECT_EQ(FirstId(open), DiagId::RunInitTimeout);
  EXPECT_THAT(open.why, HasSubstr("a navigation fix"));
  EXPECT_TRUE(Run(init, "moro", "hall").completed) << "the hall's walls are matched";

  auto drive = [&](const std::string& mode) {
    tools::RunOptions o;
    o.world = "open";
    o.max_time = 60;
    o.report_json = Path(mode + ".json");
    const tools::RunSummary s = RunIn(
        o, "l = locmode(" + mode + ")\nwait(l)\ni = init(navi)\nwait(i)\nspeed(0.4)\ngoahead(6)\n");
    EXPECT_TRUE(s.completed) << mode << ": " << s.why;
    return s;
  };
  const tools::RunSummary best = drive("automatic"), gps = drive("gps");
  EXPECT_GT(gps.max_deviation, 2 * best.max_deviation);
  EXPECT_NEAR(gps.final_pose.x, 6.0, 0.15);
}

// locmode(scanner) in the open has no fix to correct slipping wheels: the
// robot drives on dead reckoning and stops short, as on odometry alone.
TEST_F(Movements, WithoutAFixTheRobotDrivesOnDeadReckoning) {
  tools::RunOptions o;
  o.world = "open";
  o.max_time = 60;
  auto slip = sim::ParseFault("wheel-slip@0:1.1");
  ASSERT_TRUE(slip.ok());
  o.faults.push_back(*slip);
  const tools::RunSummary s = RunIn(o, "l = locmode(scanner)\nwait(l)\nspeed(0.4)\ngoahead(4)\n");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_pose.x, 4.0 / 1.1, 0.1);
}

// Go_Charger (seed Figure 20) for MoRo in the dock world: its `charger`
// object was 0.5 m wide only, the dock's charger 0.35 m, so findtarget never
// recognised it (RunTargetNotFound after 10 s of turning). Now the object is
// 0.3-0.6 m wide: found, approached round the box on the way (obstacle
// avoidance on) and docked, the front within the charger's 0.3 m.
TEST_F(Movements, GoChargerFindsAndDocksAtTheDocksCharger) {
  const tools::RunSummary s = Run("obsavoid(on)\nGo_Charger\n", "moro", "dock");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_TRUE(s.failures.empty());
  EXPECT_EQ(s.collisions, 0u);
  const double front = s.final_pose.x + 0.96 * std::cos(s.final_pose.h);
  EXPECT_NEAR(front, 9.7, 0.3) << "at the charger's face (x = 9.7)";
  EXPECT_NEAR(s.final_pose.y, 2.5, 0.3);
}

constexpr const char* kTeach =
    "r = record(lap)\nwait(r)\nspeed(0.4)\ngoahead(2)\nturn(d=90,c=1)\ng = goahead(1)\nwait(g)\n"
    "record(close)\n";
constexpr const char* kRepeat = "speed(0.4)\nfollowpath(lap)\n";

// record(name) lived in memory only: a path taught in one run could not be
// repeated in the next (the seed's Workpartner test).
TEST_F(Movements, APathRecordedInOneRunIsFollowedInTheNext) {
  tools::RunOptions o;
  o.world = "open";
  o.max_time = 120;
  o.paths_dir = Path("paths");
  const tools::RunSummary taught = RunIn(o, kTeach);
  ASSERT_TRUE(taught.completed) << taught.why;
  EXPECT_TRUE(std::filesystem::exists(Path("paths/lap.path")));
  bool kept = false;
  for (const std::string& n : taught.notes)
    kept = kept || n.find("[RunPathKept]") != std::string::npos;
  EXPECT_TRUE(kept);
  const tools::RunSummary repeated = RunIn(o, kRepeat);
  EXPECT_TRUE(repeated.completed) << repeated.why;
  EXPECT_NEAR(repeated.final_pose.x, taught.final_pose.x, 0.1);
  EXPECT_NEAR(repeated.final_pose.y, taught.final_pose.y, 0.1);
  EXPECT_GT(repeated.distance, 4.0);
}

// Without a paths folder the path lasts for its run, and the run says so.
TEST_F(Movements, WithoutAPathsFolderARecordedPathIsSaidToLastForItsRun) {
  const tools::RunSummary taught = Run(kTeach);
  ASSERT_TRUE(taught.completed) << taught.why;
  bool said = false;
  for (const std::string& n : taught.notes)
    said = said || n.find("[RunPathNotKept]") != std::string::npos;
  EXPECT_TRUE(said);
  const tools::RunSummary repeated = Run(kRepeat);
  EXPECT_EQ(FirstId(repeated), DiagId::RunPathUnknown);
}

// The first --skills folder's paths/ is the default paths folder.
TEST_F(Movements, TheSkillFoldersPathsFolderKeepsPathsByDefault) {
  std::filesystem::create_directories(Path("skills"));
  tools::RunOptions o;
  o.world = "open";
  o.max_time = 120;
  o.skill_dirs = {Path("skills")};
  EXPECT_EQ(tools::PathsFolder(o), Path("skills") + "/paths");
  const tools::RunSummary taught = RunIn(o, kTeach);
  ASSERT_TRUE(taught.completed) << taught.why;
  EXPECT_TRUE(std::filesystem::exists(Path("skills/paths/lap.path")));
}

// A file that is not a path is refused with why, never followed.
TEST_F(Movements, APathFileThatIsNotAPathIsRefusedWithWhy) {
  std::filesystem::create_directories(Path("paths"));
  tools::RunOptions o;
  o.world = "open";
  o.max_time = 30;
  o.paths_dir = Path("paths");
  struct Case {
    const char* text;
    const char* why;
  };
  for (const Case& c :
       {Case{"not json", "not a JSON object"},
        Case{R"({"ilmr_path":2,"points":[]})", "not a path file of this version"},
        Case{R"({"ilmr_path":1,"points":[[0,0],[1,"x"]]})", "point 1"},
        Case{R"({"ilmr_path":1,"points":[[0,0]]})", "at least two points"},
        Case{R"({"ilmr_path":1,"points":[[0,0],[1,0]],"travel":[[0,1]]})",
             "\"travel\" has 1 entries for 2 points"},
        Case{R"({"ilmr_path":1,"points":[[0,0],[1,0]],"travel":[[0,1],[0,3]]})", "travel 1"},
        Case{R"({"ilmr_path":1,"points":{"a":1}})", "\"points\" is not an array"}}) {
    SCOPED_TRACE(c.text);
    Write("paths/lap.path", c.text);
    const tools::RunSummary s = RunIn(o, kRepeat);
    EXPECT_FALSE(s.completed);
    EXPECT_EQ(FirstId(s), DiagId::RunPathFileInvalid);
    EXPECT_THAT(s.why, HasSubstr(c.why));
    EXPECT_LT(s.distance, 0.01);
  }
}

// Keeping replaces the file whole: nothing half-written is left beside it.
TEST_F(Movements, KeepingAPathLeavesOnlyTheWholeFile) {
  tools::PathFiles files(Path("kept"));
  runtime::StoredPath p{{{0, 0}, {1, 0}, {2, 1}}, {}};
  auto where = files.Keep("p1", p);
  ASSERT_TRUE(where.ok()) << where.error();
  auto again = files.Load("p1");
  ASSERT_TRUE(again.ok()) << again.error();
  ASSERT_TRUE(again->has_value());
  EXPECT_EQ((*again)->points.size(), 3u);
  size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(Path("kept"))) {
    EXPECT_EQ(e.path().extension(), ".path") << e.path();
    ++n;
  }
  EXPECT_EQ(n, 1u);
  EXPECT_FALSE(files.Keep("../x", p).ok()) << "a name that is not one file";
  auto missing = files.Load("nothing");
  ASSERT_TRUE(missing.ok());
  EXPECT_FALSE(missing->has_value());
}

// --record/--replay of a run that followed a kept path: the path file is in
// the record, so the replay is bit for bit even after the file is gone.
TEST_F(Movements, AReplayBringsBackThePathFilesTheRunFound) {
  tools::RunOptions o;
  o.world = "open";
  o.max_time = 120;
  o.paths_dir = Path("paths");
  ASSERT_TRUE(RunIn(o, kTeach).completed);
  const std::string task = Write("repeat.ilmr", kRepeat);
  const std::string run = std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run";
  const auto rec = testing_support::Sh(run + " -q --paths " + Path("paths") + " --record " +
                                       Path("r.ilmrlog") + " " + task);
  ASSERT_EQ(rec.code, 0) << rec.out;
  std::filesystem::remove(Path("paths/lap.path"));
  const auto rep = testing_support::Sh(run + " -q --replay " + Path("r.ilmrlog"));
  EXPECT_EQ(rep.code, 0) << rep.out;
  EXPECT_THAT(rep.out, HasSubstr("completed"));
}

}  // namespace

// ---- the way home, Go_Charger from anywhere (issue 28 item 2) ----

bool Charged(const tools::RunSummary& s) {
  for (const auto& e : s.sim_events)
    if (e.kind == sim::SimEvent::Kind::Charging) return true;
  return false;
}

// followpath(home): out of the lab, right along the corridor 4 m, and back
// the way it came: it turns about in the 2.4 m corridor (forwards and
// reversing arcs through space seen free) and stands where the run began.
TEST_F(Movements, FollowpathHomeTurnsAboutAndDrivesBackToWhereTheRunBegan) {
  const tools::RunSummary s = Run(
      "obsavoid(on)\nspeed(0.3)\nd = sensor(scanner,door)\nwait(d)\ngotoxy(d)\nt = turn(right)\n"
      "wait(t)\ng = goahead(4)\nwait(g)\nh = followpath(home)\nwait(h)\n",
      "moro", "boxroom");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_TRUE(s.failures.empty());
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_EQ(s.contacts.size(), 0u);
  EXPECT_NEAR(s.final_pose.x, -4.0, 0.1);
  EXPECT_NEAR(s.final_pose.y, 0.0, 0.1);
}

// Before the robot has moved there is no way home: refused with its id.
TEST_F(Movements, FollowpathHomeBeforeTheRobotMovedIsRefused) {
  const tools::RunSummary s = Run("h = followpath(home)\nwait(h)\n");
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_EQ(FirstId(s), DiagId::RunNoWayHome);
  EXPECT_THAT(s.failures[0].note, HasSubstr("has not moved"));
}

// A path the task recorded as `home` is the task's: followpath follows it,
// not the way back.
TEST_F(Movements, APathRecordedAsHomeIsTheTasksOwn) {
  const tools::RunSummary s =
      Run("r = record(home)\nwait(r)\nspeed(0.4)\ng = goahead(2)\nwait(g)\nrecord(close)\n"
          "speed(-0.3)\nh = followpath(home,backwards)\nwait(h)\n");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_TRUE(s.failures.empty());
  EXPECT_NEAR(s.final_pose.x, 0.0, 0.15) << "reversing back along the recorded path";
  EXPECT_LT(HeadingErrorDeg(s.final_pose.h, 0), 10) << "not turned about";
}

// approach(box,0.5) close to the box but pointing away used to be done at
// once (manipulate(take) then failed): it turns to face the box first, by
// a manoeuvre through space the scanner has seen free, and stops 0.5 m from
// its face.
TEST_F(Movements, ApproachCloseButPointingAwayTurnsToFaceItsTarget) {
  const std::string world = Write("box.world", "name boxtest\nstart 0 0 0\nbox 2.2 0 0.4 0.4\n");
  const tools::RunSummary s = Run(
      "obsavoid(on)\nspeed(0.3)\nt = findtarget(scanner,box)\nwait(t)\ng = gotoxy(1.0, 0.9, 90)\n"
      "wait(g)\na = approach(t, 0.5)\nwait(a)\n",
      "moro", world);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_TRUE(s.failures.empty());
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_LT(HeadingErrorDeg(s.final_pose.h, 0), 10) << "facing the box (east)";
  const double front = s.final_pose.x + 0.96 * std::cos(s.final_pose.h);
  EXPECT_NEAR(2.0 - front, 0.5, 0.08) << "0.5 m short of the face at x = 2.0";
}

// Close to a target behind it, facing away, with no space seen free behind
// (the scanner looks ahead): no blind manoeuvre, the approach is refused
// with its id and the robot does not move.
TEST_F(Movements, ApproachCloseButFacingAwayWithNoRoomSeenIsRefused) {
  const tools::RunSummary s =
      Run("savepos(p)\nspeed(0.3)\ng = goahead(0.5)\nwait(g)\na = approach(p, 0.1)\nwait(a)\n");
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_EQ(FirstId(s), DiagId::RunApproachNotFacing);
  EXPECT_NEAR(s.final_pose.x, 0.5, 0.03) << "it stayed where it stood";
}

// The office's charger stands against the lab's west wall: seen from the
// start, its narrow side faces the robot more than its docking face, and
// approach drove to the side (no admissible path). Now the charger is
// docked at on its wide face; facing west from the start, Go_Charger docks.
TEST_F(Movements, GoChargerDocksOnTheChargersWideFace) {
  std::ifstream in(std::string(ILMR_SOURCE_DIR) + "/simulator/worlds/office.world");
  std::stringstream text;
  text << in.rdbuf();
  std::string w = text.str();
  const size_t at = w.find("start -4 0 0");
  ASSERT_NE(at, std::string::npos);
  w.replace(at, 12, "start -4 0 180");
  const tools::RunSummary s = Run("obsavoid(on)\nGo_Charger\n", "moro", Write("o.world", w));
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_TRUE(Charged(s));
  const double front = s.final_pose.x + 0.96 * std::cos(s.final_pose.h);
  EXPECT_NEAR(front, -5.7, 0.3) << "at the charger's face (x = -5.7)";
  EXPECT_NEAR(s.final_pose.y, -2.0, 0.3);
}

// Figure 20's battery watch end to end (seed 4.1): the battery falls below
// lowbattery while the robot is away in the corridor or the box room;
// `Priority=Highest` ends the task, Go_Charger does not see the charger,
// drives back the way it came to where the run began (the lab, beside the
// charger), finds the charger there and docks; the run completes charging.
// Before, Go_Charger failed in every bundled world with a charger but
// `dock` (target not found, no room; approach "does not see" it).
class FigureTwentyBattery : public Movements, public ::testing::WithParamInterface<int> {};

TEST_P(FigureTwentyBattery, GoChargerDrivesHomeAndDocks) {
  tools::RunOptions o;
  o.world = "boxroom";
  o.max_time = 600;
  // 26.4 V falls at 0.5 V/s for 5.2 s to 23.8 V and stays there: below
  // lowbattery (24 V), above the critical 21.6 V.
  const int t = GetParam();
  auto f = sim::ParseFault(fmt::format("battery-drop@{}:0.5,until={:.1f}", t, t + 5.2));
  ASSERT_TRUE(f.ok());
  o.faults.push_back(f.value());
  std::ifstream in(std::string(ILMR_SOURCE_DIR) + "/examples/fig20_bring_two_boxes.ilmr");
  std::stringstream task;
  task << in.rdbuf();
  const tools::RunSummary s = RunIn(o, task.str());
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_EQ(s.contacts.size(), 0u);
  EXPECT_TRUE(Charged(s)) << "docked at the charger";
  EXPECT_NEAR(s.final_pose.y, -2.0, 0.3);
}

// Workpartner watches a battery and docks too (its model gained the battery
// sensor, the charger object and lowbattery, marked as ours; before,
// `sensor(battery)` and `findtarget(scanner,charger)` were check errors).
TEST_F(Movements, WorkpartnerWatchesItsBatteryAndDocksInTheDock) {
  tools::RunOptions o;
  o.robot = "workpartner";
  o.world = "dock";
  o.max_time = 120;
  auto f = sim::ParseFault("battery-drop@1:0.5,until=6.2");
  ASSERT_TRUE(f.ok());
  o.faults.push_back(f.value());
  const tools::RunSummary s = RunIn(o,
                                    "b = sensor(battery)\nif(b < lowbattery)\npriority = "
                                    "highest\nGo_Charger\nendif\nwait(100)\n");
  EXPECT_TRUE(s.loaded) << s.error;
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_TRUE(Charged(s)) << "docked at the charger";
  EXPECT_NEAR(s.final_pose.y, 2.5, 0.3) << "in front of the charger (9.7, 2.5)";
}

// The battery runs low at 25 s (the robot in the corridor on its way to the
// box room) and at 105 s (in the box room with the first box): the charger
// out of sight, a room or two away. In docs/RELIABILITY.md: 12 of 16 such
// moments, every 20 s of the figure, dock.
INSTANTIATE_TEST_SUITE_P(Movements, FigureTwentyBattery, ::testing::Values(20, 100));
