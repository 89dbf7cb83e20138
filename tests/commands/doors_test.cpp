// Doors over the scanner (issue 8 item 3): sensor(scanner,door) finds the
// door openings of the bundled worlds from any pose that has them in view —
// head-on, oblique, beside the robot, from either side — and Turn(Door) and
// Gotoxy(Door) drive into the door found (seed Figure 20 from the lab start).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "runtime/commands/scan_features.h"
#include "tests/commands/rig.h"

namespace ilmr::test {
namespace {

constexpr double kPi = 3.141592653589793;

// The rig with the robot placed at `start` in `world`.
void PlaceAt(Rig& rig, sim::World world, const hal::Pose& start) {
  world.start = start;
  world.has_start = true;
  rig.Rebuild(std::make_unique<sim::Simulator>(world, rig.model, sim::SimConfig{.seed = 3}));
}

// The opening's centre from a door variable (written half a robot length
// through the opening, facing through it).
sim::Vec2 DoorCentre(const Rig& rig, const std::string& var) {
  const VarFields& v = rig.Var(var);
  const double d = 0.5 * rig.model.robot_length, h = v.Get(Field::H);
  return {v.Get(Field::X) - d * std::cos(h), v.Get(Field::Y) - d * std::sin(h)};
}

TEST(Doors, FoundFromEveryViewOfEveryDoorInTheBundledWorlds) {
  int poses = 0, intended = 0;
  for (const char* name : {"office", "yard"}) {
    const sim::World world = World(name);
    for (const sim::Door& door : world.doors) {
      const sim::Vec2 c = door.Center();
      const sim::Vec2 along = (1.0 / door.Width()) * (door.opening.b - door.opening.a);
      const sim::Vec2 normal{-along.y, along.x};
      // Either side of the wall: 0.7 m off it (corridors are 2 m wide) and
      // 2.5 m off it; facing the door, 30° askew, and along the wall with the
      // door ahead at the side (both jambs in the scanner's 180° view).
      for (double side : {1.0, -1.0}) {
        for (double dist : {0.7, 2.5}) {
          const sim::Vec2 at = c + (side * dist) * normal;
          const double facing = std::atan2(-side * normal.y, -side * normal.x);
          for (double turn : {0.0, 0.5236, -0.5236, kPi / 2}) {
            // Along the wall: the door's centre 1.2 m ahead.
            sim::Vec2 p = at;
            if (turn == kPi / 2) p = at - 1.2 * along;
            const hal::Pose start{p.x, p.y,
                                  turn == kPi / 2 ? std::atan2(along.y, along.x) : facing + turn};
            // Only where the door is in sight (no wall between).
            const sim::Vec2 to = c - p;
            const double len = sim::Norm(to);
            bool hidden = false;
            for (const sim::Segment& w : world.Obstacles()) {
              auto t = sim::RaySegment(p, (1 / len) * to, w);
              hidden = hidden || (t && *t < len - 0.05);
            }
            if (hidden) continue;
            Rig rig("d = sensor(scanner,door)\nwait(d)\n", "diffdrive");
            PlaceAt(rig, world, start);
            if (rig.sim->CollisionCount() > 0) continue;  // no room to stand there
            ++poses;
            ASSERT_TRUE(rig.Run(3)) << name << " " << door.name << " from " << start.x << ","
                                    << start.y << "," << start.h << "\n"
                                    << rig.Notes();
            // A real door of the world (the one looked at, or a nearer one
            // in view through it), with its width.
            const sim::Vec2 found = DoorCentre(rig, "d");
            const sim::Door* truth = &door;
            for (const sim::Door& o : world.doors)
              if (sim::Norm(o.Center() - found) < sim::Norm(truth->Center() - found)) truth = &o;
            EXPECT_LT(sim::Norm(found - truth->Center()), 0.2)
                << name << " " << door.name << " from (" << start.x << ", " << start.y << ", "
                << start.h << "): found (" << found.x << ", " << found.y << ")";
            EXPECT_NEAR(rig.Var("d").Get(Field::Value), truth->Width(), 0.15) << truth->name;
            intended += truth == &door;
          }
        }
      }
    }
  }
  EXPECT_GT(poses, 100);
  EXPECT_GT(intended, poses * 9 / 10);
  std::printf("doors: %d poses in view, %d found the door looked at, the rest a nearer one\n",
              poses, intended);
}

TEST(Doors, SidedSearchIgnoresTheDoorAhead) {
  // From the lab start the lab door is ahead: neither left nor right.
  Rig rig(
      "l = sensor(scanner,door,left)\nr = sensor(scanner,door,right)\n"
      "a = sensor(scanner,door)\n",
      "moro", "office");
  EXPECT_FALSE(rig.Run(3));  // the sided searches look on
  EXPECT_EQ(rig.Var("l").Get(Field::Status), 0);
  EXPECT_EQ(rig.Var("r").Get(Field::Status), 0);
  EXPECT_EQ(rig.Ok("a"), Outcome::Done);
}

TEST(Doors, Figure20FindsTheLabDoorFromTheStartAndGotoxyDrivesIntoIt) {
  // Figure 20's `MyDoor=sensor(scanner,door)` never fired from the lab start.
  Rig rig(
      "obsavoid(on)\nMyDoor = sensor(scanner,door)\nwait(MyDoor)\n"
      "g = gotoxy(MyDoor)\nwait(g)\n",
      "moro", "office");
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("mydoor"), Outcome::Done);
  const sim::Vec2 c = DoorCentre(rig, "mydoor");
  EXPECT_NEAR(c.x, 0.0, 0.1);
  EXPECT_NEAR(c.y, 0.0, 0.1);
  // What `MyDoor == Door` compares: the opening's centre itself.
  ASSERT_TRUE(rig.Var("mydoor").has_place);
  EXPECT_NEAR(rig.Var("mydoor").place_x, 0.0, 0.1);
  EXPECT_NEAR(rig.Var("mydoor").place_y, 0.0, 0.1);
  EXPECT_EQ(rig.Ok("g"), Outcome::Done) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  // In the door: the pose of the door variable, heading through it.
  EXPECT_NEAR(rig.Truth().x, rig.Var("mydoor").Get(Field::X), 0.1);
  EXPECT_NEAR(rig.Truth().y, rig.Var("mydoor").Get(Field::Y), 0.1);
  EXPECT_NEAR(rig.Truth().h, 0.0, 0.1);
}

TEST(Doors, TurnToADoorOnTheLeftDrivesIntoIt) {
  // In the corridor with left2 (x 10–11 on y = 1) ahead on the left:
  // turn(d) turns into it.
  Rig rig("d = sensor(scanner,door,left)\nwait(d)\nt = turn(d)\nwait(t)\n", "moro");
  PlaceAt(rig, World("office"), {8.0, 0, 0});
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  const sim::Vec2 c = DoorCentre(rig, "d");
  EXPECT_NEAR(c.x, 10.5, 0.1);
  EXPECT_NEAR(c.y, 1.0, 0.1);
  EXPECT_EQ(rig.Ok("t"), Outcome::Done) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  EXPECT_GT(rig.Truth().y, 1.0);
  EXPECT_NEAR(rig.Truth().h, kPi / 2, 0.15);
}

// Figure 20's `If(Door == MyDoor)`: the same door found from its two sides
// is equal, though the poses written (half a robot length through the
// opening, away from where each was seen) are 1.2 m apart on MoRo. In the
// corridor: left1 found from the corridor, the robot drives into it and
// turns about inside the room behind it, and finds it again from there.
TEST(Doors, TheSameDoorFromItsTwoSidesIsEqual) {
  Rig rig(
      "obsavoid(on)\n"
      "MyDoor = sensor(scanner,door,left)\n"
      "wait(MyDoor)\n"
      "g = gotoxy(MyDoor)\n"
      "wait(g)\n"
      "a = goahead(0.8)\n"
      "wait(a)\n"
      "t = turn(d=180,c=1)\n"
      "wait(t)\n"
      "Door = sensor(scanner,door)\n"
      "wait(Door)\n"
      "if(Door == MyDoor)\n"
      "  same = 1\n"
      "endif\n"
      "wait(same)\n",
      "moro", "corridor");
  ASSERT_TRUE(rig.Run(90)) << rig.Notes();
  EXPECT_EQ(rig.Ok("t"), Outcome::Done) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  const VarFields &mine = rig.Var("mydoor"), &seen = rig.Var("door");
  // Both are left1 (centre (5, 1)), each posed on the far side of it.
  EXPECT_NEAR(mine.place_x, 5.0, 0.1);
  EXPECT_NEAR(mine.place_y, 1.0, 0.1);
  EXPECT_NEAR(seen.place_x, 5.0, 0.1);
  EXPECT_NEAR(seen.place_y, 1.0, 0.1);
  EXPECT_GT(mine.Get(Field::Y), 1.4);  // into the room
  EXPECT_LT(seen.Get(Field::Y), 0.6);  // into the corridor
  EXPECT_GT(
      std::hypot(mine.Get(Field::X) - seen.Get(Field::X), mine.Get(Field::Y) - seen.Get(Field::Y)),
      rig.model.pose_tolerance);
  EXPECT_EQ(rig.Var("same").Get(Field::Value), 1);
}

// The door-search rule (docs/LANGUAGE.md, "Doors"): a door a statement's
// search reported is not reported by that statement again until the robot
// has been away from it (farther than runtime::kDoorAwayDistance), so a
// search started again in a loop while the robot is still beside the door
// looks for the next one (4.5.5, Figure 27), and after the robot has been
// away and come back the same statement finds that door again (Figure 20's
// second MyDoor). In the corridor: left1 (x 4.5–5.5 on y = 1) 2.5 m ahead on
// the left of the start, left2 at x 10.5–11.5.
constexpr const char* kTwoSearchesOfOneStatement =
    "n = 0\n"
    "loop = while(n < 2)\n"
    "  d = sensor(scanner,door,left)\n"
    "  wait(d)\n"
    "  n = n + 1\n"
    "%s"
    "endwhile\n";

std::string WithBetween(const std::string& between) {
  char buf[512];
  std::snprintf(buf, sizeof buf, kTwoSearchesOfOneStatement, between.c_str());
  return buf;
}

TEST(DoorSearchRule, TheSameStatementDoesNotReportTheDoorAgainWhileTheRobotIsBesideIt) {
  // The robot stands still: the second run of the search must not report
  // left1 again (before the rule it did at once), and no other door is in
  // reach on the left, so it looks on. Another statement finds left1.
  Rig rig(WithBetween("") + "\nwait(2)\nother = sensor(scanner,door,left)\n", "moro", "corridor");
  EXPECT_FALSE(rig.Run(8));
  EXPECT_EQ(rig.Var("n").Get(Field::Value), 1);
  EXPECT_EQ(rig.Var("d").Get(Field::Status), 0);  // the second search looks on
  EXPECT_EQ(rig.Ok("other"), Outcome::Done);
  const sim::Vec2 c = DoorCentre(rig, "other");
  EXPECT_NEAR(c.x, 5.0, 0.1);
  EXPECT_NEAR(c.y, 1.0, 0.1);
}

TEST(DoorSearchRule, TheSameStatementReportsItAgainAfterTheRobotHasBeenAway) {
  // Between the two runs the robot drives 10 m east (7.6 m from left1, beyond
  // its reach and kDoorAwayDistance) and back in reverse: the second run
  // finds left1 again.
  static_assert(runtime::kDoorAwayDistance < 7.5);
  Rig rig(WithBetween("  if(n == 1)\n"
                      "    speed(0.8)\n"
                      "    g = goahead(10)\n"
                      "    wait(g)\n"
                      "    speed(-0.8)\n"
                      "    b = goahead(10)\n"
                      "    wait(b)\n"
                      "  endif\n"),
          "moro", "corridor");
  ASSERT_TRUE(rig.Run(90)) << rig.Notes();
  EXPECT_EQ(rig.Var("n").Get(Field::Value), 2);
  EXPECT_EQ(rig.Ok("b"), Outcome::Done) << rig.Notes();
  const sim::Vec2 c = DoorCentre(rig, "d");
  EXPECT_NEAR(c.x, 5.0, 0.1);
  EXPECT_NEAR(c.y, 1.0, 0.1);
  EXPECT_LT(rig.Truth().x, 3.5);  // back near the start when it found it
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
}

TEST(DoorSearchRule, NotAwayWhileStillWithinReach) {
  // 2.5 m east and back: never farther than kDoorAwayDistance from left1, so
  // the second run does not report it (and left2 is out of reach).
  Rig rig(WithBetween("  if(n == 1)\n"
                      "    speed(0.8)\n"
                      "    g = goahead(2.5)\n"
                      "    wait(g)\n"
                      "    speed(-0.8)\n"
                      "    b = goahead(2.5)\n"
                      "    wait(b)\n"
                      "  endif\n"),
          "moro", "corridor");
  EXPECT_FALSE(rig.Run(40));
  EXPECT_EQ(rig.Ok("b"), Outcome::Done) << rig.Notes();
  EXPECT_EQ(rig.Var("n").Get(Field::Value), 1);
}

}  // namespace
}  // namespace ilmr::test
