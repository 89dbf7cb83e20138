// Targets, objects and the commands that only acknowledged before (issue 8,
// items 4 and 5), on the simulated robot through the real stack:
// findtarget by shape (scanner) and colour (camera) with a search turn,
// approach and followtarget measured from the robot's front to the target's
// surface, savepos names as poses, manipulate(take|leave) moving a box
// between the world and the robot, movemode and bodypose changing the
// vehicle, init(navi) waiting for a navigation fix.
#include <gtest/gtest.h>

#include <cmath>

#include "model/body.h"
#include "tests/commands/rig.h"
#include "tests/common/temp_dir.h"

namespace ilmr::test {
namespace {

// A world file in the test process's folder (the rig loads worlds by
// path), removed at exit.
std::string WorldFile(const std::string& name, const std::string& text) {
  static const TempDir dir("ilmr-objects");
  return dir.Write(name + ".world", text);
}

// The robot's front centre in the world, from the simulator's ground truth.
sim::Vec2 Front(const Rig& rig) {
  return rig.sim->FrontPoint();
}

TEST(FindTarget, ScannerFindsABoxByItsShapeAndNotABall) {
  // A ball nearer than the box: round, so not a box.
  const std::string w =
      WorldFile("box_and_ball", "start 0 0 0\nbox 4 0 0.4 0.4\ntarget ball red 2.5 0.8 0.15\n");
  Rig rig("b = findtarget(scanner,box)\nwait(b)\n", "moro", w);
  ASSERT_TRUE(rig.Run(20));
  EXPECT_EQ(rig.Ok("b"), Outcome::Done) << rig.Notes();
  // The surface facing the robot: the box's near face at x = 3.8.
  EXPECT_NEAR(rig.Var("b").Get(Field::X), 3.8, 0.05);
  EXPECT_NEAR(rig.Var("b").Get(Field::Y), 0.0, 0.05);
  EXPECT_NEAR(rig.Var("b").Get(Field::Value), 0.4, 0.08);
  // dist: from the robot's front (0.96 m ahead of moro's rear axle).
  EXPECT_NEAR(rig.Var("b").Get(Field::Dist), 3.8 - hal::FrontOffset(rig.model), 0.05);
  // It was in view: the robot did not move.
  EXPECT_LT(rig.sim->TrueDistance(), 0.01);
}

TEST(FindTarget, ChargerIsKnownByItsReflectorsNotByItsSize) {
  // A box the charger's size stands nearer; only the charger has reflectors.
  const std::string w =
      WorldFile("charger_and_box", "start 0 0 0\nbox 3 1 0.5 0.3\ncharger 5 -1 180\n");
  Rig rig("c = findtarget(scanner,charger)\nwait(c)\nb = findtarget(scanner,box)\nwait(b)\n",
          "moro", w);
  ASSERT_TRUE(rig.Run(20));
  EXPECT_EQ(rig.Ok("c"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Var("c").Get(Field::X), 5.0, 0.05);
  EXPECT_NEAR(rig.Var("c").Get(Field::Y), -1.0, 0.05);
  EXPECT_EQ(rig.Ok("b"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Var("b").Get(Field::Y), 1.0, 0.2);
}

TEST(FindTarget, SearchTurnsTheRobotUntilTheTargetIsInView) {
  // The box is behind the robot: the scanner (180° ahead) cannot see it.
  const std::string w = WorldFile("box_behind", "start 0 0 0\nbox -4 0 0.4 0.4\n");
  Rig rig("b = findtarget(scanner,box)\nwait(b)\n", "diffdrive", w);
  ASSERT_TRUE(rig.Run(30));
  EXPECT_EQ(rig.Ok("b"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Var("b").Get(Field::X), -3.8, 0.15);
  // It turned (more than a quarter turn) and stopped once it saw the box.
  EXPECT_GT(std::abs(std::remainder(rig.Truth().h, 2 * 3.14159265)), 1.2);
  rig.ExpectControlledStop();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
}

TEST(FindTarget, NoTargetAnywhereFailsAfterAFullTurn) {
  Rig rig("b = findtarget(scanner,box)\nwait(b)\n", "diffdrive", "open");
  ASSERT_TRUE(rig.Run(30));
  EXPECT_EQ(rig.Ok("b"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("full turn"), std::string::npos) << rig.Notes();
  rig.ExpectControlledStop();
}

TEST(FindTarget, AColourObjectIsNoScannerObject) {
  Rig rig("u = findtarget(scanner,user)\nwait(u)\n", "moro", "open");
  ASSERT_TRUE(rig.Run(5));
  EXPECT_EQ(rig.Ok("u"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("findtarget(camera,user)"), std::string::npos) << rig.Notes();
}

TEST(FindTarget, CameraFindsTheUserByColour) {
  const std::string w = WorldFile("user", "start 0 0 0\ntarget user yellow 5 1 0.25\n");
  Rig rig("u = findtarget(camera,user)\nwait(u)\n", "workpartner", w);
  ASSERT_TRUE(rig.Run(10));
  EXPECT_EQ(rig.Ok("u"), Outcome::Done) << rig.Notes();
  // The surface point facing the robot, 0.25 m short of the centre.
  const double front = hal::FrontOffset(rig.model);
  const double centre = std::hypot(5 - front, 1.0);
  EXPECT_NEAR(rig.Var("u").Get(Field::Dist), centre - 0.25, 0.15);
  EXPECT_NEAR(rig.Var("u").Get(Field::Value), 0.5, 0.05);
}

TEST(Approach, EndsWithTheFrontAtTheDistanceFromTheSurface) {
  const std::string w = WorldFile("approach_box", "start 0 0 0\nbox 5 0.5 0.4 0.4\n");
  Rig rig("b = findtarget(scanner,box)\nwait(b)\na = approach(b,0.5)\nwait(a)\n", "moro", w);
  ASSERT_TRUE(rig.Run(60));
  EXPECT_EQ(rig.Ok("a"), Outcome::Done) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  // The box's near face is at x = 4.8; the front ends 0.5 m short of it
  // (before: the rear axle ended 0.5 m from the centre, the body over the box).
  const sim::Vec2 f = Front(rig);
  EXPECT_NEAR(std::hypot(4.8 - f.x, 0.5 - f.y), 0.5, 0.12);
}

TEST(FollowTarget, KeepsItsDistanceToAMovingTarget) {
  // The user walks along +x at 0.2 m/s; the robot keeps 1.5 m behind.
  const std::string w =
      WorldFile("walker", "start 0 0 0\ntarget user yellow 3 0 0.25 path 0.2 40 0\n");
  Rig rig("speed(0.5)\nf = followtarget(user,1.5)\n\nwait(40)\nbreak(followtarget)\n", "moro", w);
  rig.vm->Load(rig.program);
  double lo = 1e9, hi = -1e9;
  const sim::Target& user = rig.sim->GetWorld().targets.at(0);
  while (rig.sim->Now() < 38) {
    rig.Step();
    if (rig.sim->Now() < 15) continue;
    const sim::Vec2 p = user.PositionAt(rig.sim->Now());
    const double gap = std::hypot(p.x - Front(rig).x, p.y - Front(rig).y) - user.radius;
    lo = std::min(lo, gap);
    hi = std::max(hi, gap);
  }
  EXPECT_GT(lo, 1.0) << rig.Notes();
  EXPECT_LT(hi, 2.2) << rig.Notes();
  EXPECT_GT(rig.Truth().x, 3.0);  // it did follow
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
}

TEST(SavePos, TheNameIsAPoseForLaterCommands) {
  Rig rig(
      "locate(0,0,0)\nsavepos(here)\ng = goahead(3)\nwait(g)\nspeed(-0.3)\n"
      "b = gotoxy(here)\nwait(b)\n",
      "moro", "open");
  ASSERT_TRUE(rig.Run(60));
  EXPECT_EQ(rig.Ok("b"), Outcome::Done) << rig.Notes();
  EXPECT_TRUE(rig.Var("here").has_pose);
  EXPECT_NEAR(rig.Truth().x, 0.0, 0.1);
  EXPECT_NEAR(rig.Truth().y, 0.0, 0.1);
}

TEST(SavePos, TurnToASavedPose) {
  Rig rig(
      "locate(0,0,0)\ng = goahead(2)\nwait(g)\nsavepos(mark)\nb = goahead(2)\n"
      "wait(b)\nspeed(-0.3)\nt = turn(mark)\nwait(t)\n",
      "moro", "open");
  ASSERT_TRUE(rig.Run(60));
  EXPECT_EQ(rig.Ok("t"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Truth().x, 2.0, 0.15);
  EXPECT_NEAR(rig.Truth().y, 0.0, 0.15);
}

TEST(Manipulate, TakeMovesTheBoxOntoTheRobotAndLeavePutsItDown) {
  const std::string w = WorldFile("take_box", "start 0 0 0\nbox 4 0 0.4 0.4\n");
  Rig rig(
      "b = findtarget(scanner,box)\nwait(b)\na = approach(b,0.3)\nwait(a)\n"
      "t = manipulate(take)\nwait(t)\ng = goahead(3)\nwait(g)\nl = manipulate(leave)\nwait(l)\n"
      "n = manipulate(leave)\nwait(n)\n",
      "moro", w);
  ASSERT_TRUE(rig.Run(90));
  EXPECT_EQ(rig.Ok("t"), Outcome::Done) << rig.Notes();
  EXPECT_EQ(rig.Ok("l"), Outcome::Done) << rig.Notes();
  // The second leave has nothing to put down.
  EXPECT_EQ(rig.Ok("n"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("carries no box"), std::string::npos) << rig.Notes();
  // The robot drove through where the box stood: it was on the robot.
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  EXPECT_GT(rig.Truth().x, 4.5);
  // It stands in front of the robot now.
  ASSERT_EQ(rig.sim->GetWorld().boxes.size(), 1u);
  const sim::Rect& put = rig.sim->GetWorld().boxes[0];
  EXPECT_NEAR(put.center.x, Front(rig).x + 0.25, 0.05);
  EXPECT_TRUE(rig.sim->CarriedBoxes().empty());
}

TEST(Manipulate, TakeWithNoBoxInReachFails) {
  const std::string w = WorldFile("far_box", "start 0 0 0\nbox 5 0 0.4 0.4\n");
  Rig rig("t = manipulate(take)\nwait(t)\n", "moro", w);
  ASSERT_TRUE(rig.Run(10));
  EXPECT_EQ(rig.Ok("t"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("no box within reach"), std::string::npos) << rig.Notes();
  EXPECT_EQ(rig.sim->GetWorld().boxes.size(), 1u);
}

double MaxSpeed(const Rig& rig) {
  double m = 0;
  for (double v : rig.speeds) m = std::max(m, std::abs(v));
  return m;
}

TEST(MoveMode, RolkingSlowsWorkpartnerAndTurnsItOnItsLegs) {
  Rig wheels("m = movemode(wheels)\nwait(m)\nspeed(0.5)\ng = goahead(3)\nwait(g)\n", "workpartner");
  ASSERT_TRUE(wheels.Run(60));
  EXPECT_GT(MaxSpeed(wheels), 0.45);
  EXPECT_EQ(wheels.sim->Params().kind, VehicleKind::Articulated);

  Rig rolking("m = movemode(rolking)\nwait(m)\nspeed(0.5)\ng = goahead(3)\nwait(g)\n",
              "workpartner");
  ASSERT_TRUE(rolking.Run(90));
  EXPECT_EQ(rolking.Ok("g"), Outcome::Done) << rolking.Notes();
  EXPECT_LT(MaxSpeed(rolking), 0.6 * 0.25 + 0.01);
  EXPECT_GT(MaxSpeed(rolking), 0.1);
  EXPECT_NEAR(rolking.Truth().x, 3.0, 0.1);
  // The articulation is held straight; the body skid-steers.
  EXPECT_EQ(rolking.sim->Params().kind, VehicleKind::DiffDrive);
  EXPECT_NE(rolking.Notes().find("limited to 0.15"), std::string::npos) << rolking.Notes();
}

TEST(MoveMode, ParkingLocksTheVehicle) {
  sim::Simulator s(World("open"), Robot("workpartner"), {.seed = 1});
  s.Submit(1, hal::Request{hal::RequestKind::MoveMode, "parking", 6, {}, {}, {}});
  s.Advance(1.5);
  auto ack = s.TakeAck(1);
  ASSERT_TRUE(ack && ack->ok);
  s.SetDrive({0.5, 0});
  s.Advance(3);
  EXPECT_LT(s.TrueDistance(), 1e-6);
  // A mode the vehicle does not have is refused by the robot.
  s.Submit(2, hal::Request{hal::RequestKind::MoveMode, "swim", 7, {}, {}, {}});
  s.Advance(1.5);
  ack = s.TakeAck(2);
  ASSERT_TRUE(ack.has_value());
  EXPECT_FALSE(ack->ok);
}

TEST(BodyPose, ClearanceChangesWorkpartnersFootprint) {
  // A 1.1 m gap: Workpartner's 1.0 m body passes with its legs drawn in
  // (rc = 1 m, 0.8 m footprint) and not with them splayed (rc = 0, 1.2 m).
  const std::string w = WorldFile("gap", "start 0 0 0\nwall 5 0.55 5 5\nwall 5 -0.55 5 -5\n");
  Rig high("p = bodypose(rc=1)\nwait(p)\ng = goahead(8)\nwait(g)\n", "workpartner", w);
  ASSERT_TRUE(high.Run(60));
  EXPECT_NEAR(high.sim->Params().width, 0.8, 1e-9);
  EXPECT_EQ(high.sim->CollisionCount(), 0u);
  EXPECT_GT(high.Truth().x, 7);

  Rig low("p = bodypose(rc=0)\nwait(p)\ng = goahead(8)\nwait(g)\n", "workpartner", w);
  low.Run(60);
  EXPECT_NEAR(low.sim->Params().width, 1.2, 1e-9);
  EXPECT_GE(low.sim->CollisionCount(), 1u);
}

TEST(Init, NaviWaitsForTheFirstNavigationFix) {
  Rig rig("i = init(navi)\ns = init(scanner)\n", "moro");
  ASSERT_TRUE(rig.Run(10));
  EXPECT_EQ(rig.Ok("i"), Outcome::Done) << rig.Notes();
  EXPECT_GE(rig.Var("i").Get(Field::Value), rig.sim->Config().fix_startup - 0.02);
  // The scanner is ready at once.
  EXPECT_LT(rig.Var("s").Get(Field::Value), 0.3);
}

TEST(Init, NaviWithoutFixesFailsWithANote) {
  Rig rig("i = init(navi)\n", "moro");
  rig.sim->InjectFault({hal::SensorId::NavFix, sim::FaultKind::Freeze, 0, 1000});
  ASSERT_TRUE(rig.Run(30));
  EXPECT_EQ(rig.Ok("i"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("navigation fix"), std::string::npos) << rig.Notes();
}

TEST(GoCharger, TheSkillDocksAtTheChargerAndItCharges) {
  const std::string w = WorldFile("dock", "start 0 0 0\ncharger 6 1 180\n");
  Rig rig("Go_Charger\n", "moro", w, 1, {std::string(ILMR_SOURCE_DIR) + "/stdlib_skills"});
  ASSERT_TRUE(rig.Run(90)) << rig.Notes();
  bool charging = false;
  for (const sim::SimEvent& e : rig.sim->Events()) {
    charging |= e.kind == sim::SimEvent::Kind::Charging;
  }
  EXPECT_TRUE(charging) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
}

}  // namespace
}  // namespace ilmr::test
