// Stale and non-finite readings stop the robot in a controlled way and fail
// the command with the HAL's diagnostic; harmful values from variables are
// refused; the registry covers the catalog; define and action commands.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/commands/scan_features.h"
#include "tests/commands/rig.h"

namespace ilmr::test {
namespace {

TEST(Faults, StaleOdometryStopsTheRobotAndFailsTheMovement) {
  Rig rig("locate(0,0,0)\nspeed(0.5)\na = goahead(8)\nwait(a)\nwait(3)\n");
  rig.sim->InjectFault({hal::SensorId::Odometry, sim::FaultKind::Freeze, 4.0, 1000});
  ASSERT_TRUE(rig.Run(60));
  EXPECT_EQ(rig.Ok("a"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunSensorStale]"), std::string::npos) << rig.Notes();
  EXPECT_LT(rig.Truth().x, 4.0);
  rig.ExpectControlledStop();
}

TEST(Faults, NonFiniteOdometryStopsTheRobotAndFailsTheMovement) {
  Rig rig("locate(0,0,0)\nspeed(0.5)\na = goahead(8)\nwait(a)\nwait(3)\n");
  rig.sim->InjectFault({hal::SensorId::Odometry, sim::FaultKind::NonFinite, 4.0, 1000});
  ASSERT_TRUE(rig.Run(60));
  EXPECT_EQ(rig.Ok("a"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunSensorNonFinite]"), std::string::npos) << rig.Notes();
  rig.ExpectControlledStop();
}

TEST(Faults, ARobotFarFromItsPathStopsAndFailsTheMovementInsteadOfStanding) {
  // A concurrent locate() moves the measured pose 3 m off the path: the
  // follower gives up, and the movement must end (failed), not stand forever.
  Rig rig("locate(0,0,0)\nspeed(0.4)\na = goahead(6)\nwait(a)\n\nwait(3)\nlocate(1,3,0)\n");
  ASSERT_TRUE(rig.Run(60));
  EXPECT_EQ(rig.Ok("a"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("from its path"), std::string::npos) << rig.Notes();
  rig.ExpectControlledStop();
}

TEST(Faults, StaleBatteryFailsTheSensorCommand) {
  Rig rig("wait(8)\nb = sensor(battery)\nwait(b)\n");
  rig.sim->InjectFault({hal::SensorId::Battery, sim::FaultKind::Freeze, 0.5, 1000});
  ASSERT_TRUE(rig.Run(30));
  EXPECT_EQ(rig.Ok("b"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunSensorStale]"), std::string::npos) << rig.Notes();
}

TEST(Refusal, ActuatorValueFromAVariableOutOfRange) {
  Rig rig("x = 5\na = actuator(brake,x)\nwait(a)\nb = actuator(brake,on)\nwait(b)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_EQ(rig.Ok("a"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunValueOutOfRange]"), std::string::npos) << rig.Notes();
  EXPECT_EQ(rig.Ok("b"), Outcome::Done);
  EXPECT_EQ(rig.Var("b").Get(Field::Value), 1);
}

TEST(Registry, EveryRuntimeCommandOfTheCatalogHasAFactory) {
  CommandRegistry reg;
  runtime::RegisterRuntimeCommands(reg);
  auto handled = runtime::VmHandledCommands();
  for (const CommandSpec& c : Catalog()) {
    const bool vm = std::find(handled.begin(), handled.end(), c.id) != handled.end();
    EXPECT_EQ(reg.Has(c.id), !c.statement && !vm) << c.name;
  }
}

TEST(Define, LocateSetsAndReads) {
  Rig rig("locate(2.5,7.8,180)\npx = locate(x)\nwait(px)\nph = locate(h)\nwait(ph)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_NEAR(rig.Var("px").Get(Field::Value), 2.5, 0.02);
  EXPECT_NEAR(std::abs(rig.Var("ph").Get(Field::Value)), 180, 1);
}

TEST(Define, LocateThenMoveInTheSameTickPlansFromTheNewPose) {
  Rig rig("locate(10,5,90)\na = goahead(1)\nwait(a)\npy = locate(y)\nwait(py)\n");
  ASSERT_TRUE(rig.Run()) << rig.Notes();
  EXPECT_NEAR(rig.Var("py").Get(Field::Value), 6.0, 0.05);
  EXPECT_NEAR(rig.Truth().x, 1.0, 0.05);  // true world: the start heading is +x
}

TEST(Define, CreatePathThenFollowIt) {
  Rig rig("locate(0,0,0)\np = createpath(p2,0,0,2,0,4,1)\nwait(p)\nf = followpath(p2)\nwait(f)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_GT(rig.Var("p").Get(Field::Dist), 4.0);
  EXPECT_EQ(rig.Ok("f"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Truth().x, 4.0, 0.15);
  EXPECT_NEAR(rig.Truth().y, 1.0, 0.15);
}

TEST(Define, ModeRequestsEndWithTheAcknowledgement) {
  Rig rig("m = locmode(odo)\nwait(m)\n", "moro");
  ASSERT_TRUE(rig.Run());
  EXPECT_EQ(rig.Ok("m"), Outcome::Done);
  EXPECT_EQ(rig.sim->CurrentLocMode(), hal::LocMode::Odo);
  EXPECT_GT(rig.vm->Time(), 0.05);  // the acknowledgement takes time
}

TEST(Action, BatterySensorReadsTheVoltage) {
  Rig rig("b = sensor(battery)\nwait(b)\n");
  ASSERT_TRUE(rig.Run());
  EXPECT_EQ(rig.Ok("b"), Outcome::Done);
  EXPECT_NEAR(rig.Var("b").Get(Field::Value), rig.sim->BatteryVoltage(), 0.1);
}

TEST(Action, FindsTheDoorsOnTheLeftOfTheOfficeCorridor) {
  // One search with `forever` reports each door once: after clear(d) the
  // next door on the left.
  Rig rig(
      "speed(0.5)\ngoahead(16)\nd = sensor(scanner,door,left,forever)\nwait(d)\n"
      "x1 = d.x\nclear(d)\nwait(d)\nif(d.x > x1 + 3)\nbreak(d)\nendif\n",
      "moro", "office");
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  // left1 is 4.0–4.9 on y = 1, left2 10–11: written as poses in the opening.
  EXPECT_NEAR(rig.Var("x1").Get(Field::Value), 4.45, 0.15);
  EXPECT_EQ(rig.Ok("d"), Outcome::Broken);
  EXPECT_NEAR(rig.Var("d").Get(Field::X), 10.5, 0.15);
  EXPECT_GT(rig.Var("d").Get(Field::Y), 1.0);
  EXPECT_GE(rig.Var("d").Get(Field::Value), 0.7);
  EXPECT_LE(rig.Var("d").Get(Field::Value), 1.3);
}

TEST(Action, ANewDoorSearchFindsADoorAnEarlierSearchFound) {
  // Figure 20: every iteration's MyDoor=sensor(scanner,door) finds the lab
  // door again; only a `forever` search skips the doors it reported.
  Rig rig(
      "a = sensor(scanner,door)\nwait(a)\nb = sensor(scanner,door)\nwait(b)\n"
      "if(a == b)\nc = sensor(battery)\nwait(c)\nendif\n",
      "moro", "office");
  ASSERT_TRUE(rig.Run(10)) << rig.Notes();
  EXPECT_EQ(rig.Ok("b"), Outcome::Done);
  EXPECT_NEAR(rig.Var("a").Get(Field::X), rig.Var("b").Get(Field::X), 0.05);
  EXPECT_NEAR(rig.Var("a").Get(Field::Y), rig.Var("b").Get(Field::Y), 0.05);
  EXPECT_EQ(rig.Ok("c"), Outcome::Done);  // a == b fired
}

TEST(ScanFeatures, AGapOfADoorsWidthIsADoor) {
  // A wall along y = 1 with a gap from x = 3 to x = 4, seen from the origin.
  hal::LaserScan scan;
  scan.max_range = 30;
  for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
    const double a = hal::LaserScan::BeamAngle(i);
    double r = 30;
    if (std::sin(a) > 1e-6) {
      const double x = std::cos(a) / std::sin(a);
      r = (x > 3 && x < 4) ? 5.0 / std::sin(a) : 1.0 / std::sin(a);
    }
    scan.ranges[static_cast<size_t>(i)] = std::min(r, 30.0);
  }
  auto doors = runtime::FindDoors(scan, {0, 0, 0}, 0.7, 1.3);
  ASSERT_EQ(doors.size(), 1u);
  EXPECT_NEAR(doors[0].pose.x, 3.5, 0.05);
  EXPECT_NEAR(doors[0].pose.y, 1.0, 0.02);
  EXPECT_NEAR(doors[0].pose.h, 3.141592653589793 / 2, 0.05);
  EXPECT_EQ(doors[0].side, 1);
  EXPECT_TRUE(runtime::FindDoors(scan, {0, 0, 0}, 1.5, 2.0).empty());
}

}  // namespace
}  // namespace ilmr::test

namespace ilmr::test {
namespace {

TEST(ObsAvoid, StopModeStopsInFrontOfAWallAndWaits) {
  // The wall is 4 m ahead; the robot must stop within its security distance.
  Rig rig("obsavoid(stop)\ng = goahead(6)\n", "moro", "open");
  rig.Rebuild(std::make_unique<sim::Simulator>(
      [] {
        SourceManager sm;
        DiagnosticEngine diags;
        return sim::ParseWorld(sm, sm.Add("w.world", "name w\nstart 0 0 0\nwall 4 -2 4 2\n"),
                               diags);
      }(),
      rig.model, sim::SimConfig{.seed = 1}));
  EXPECT_FALSE(rig.Run(30));  // blocked: the goahead waits for the way to clear
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  EXPECT_LT(rig.Truth().x, 4.0 - rig.model.robot_length / 2);
  EXPECT_GT(rig.Truth().x, 1.0);
  EXPECT_LT(std::abs(rig.speeds.back()), 1e-3);
  EXPECT_NE(rig.Notes().find("obstacle"), std::string::npos);
}

TEST(Vehicles, EveryBundledRobotDrivesAnArcAndAStraight) {
  for (const char* robot : {"moro", "workpartner", "diffdrive"}) {
    Rig rig("locate(0,0,0)\nspeed(0.3)\ngoahead(2)\nt = turn(d=90,c=0.25)\nwait(t)\n", robot,
            "yard");
    ASSERT_TRUE(rig.Run(120)) << robot;
    EXPECT_EQ(rig.Ok("t"), Outcome::Done) << robot;
    EXPECT_LE(rig.Motion().MaxDeviation(), 0.1) << robot;
    EXPECT_EQ(rig.sim->CollisionCount(), 0u) << robot;
  }
}

}  // namespace
}  // namespace ilmr::test

namespace ilmr::test {
namespace {

TEST(Faults, StaleScannerStopsFollowWall) {
  Rig rig("speed(0.4)\nf = followwall(middle)\nwait(f)\nwait(3)\n", "moro", "office");
  rig.sim->InjectFault({hal::SensorId::Scanner, sim::FaultKind::Freeze, 6.0, 1000});
  ASSERT_TRUE(rig.Run(40));
  EXPECT_EQ(rig.Ok("f"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunSensorStale]"), std::string::npos) << rig.Notes();
  EXPECT_GT(rig.sim->TrueDistance(), 1.0);
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  rig.ExpectControlledStop();
}

}  // namespace
}  // namespace ilmr::test
