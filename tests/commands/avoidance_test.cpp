// Obstacle avoidance as a subsumption behaviour on the simulator (seed 4.3,
// 4.5.7, Test 4): it drives around a box and reaches the goal, passes a door
// approached off centre, holds and then fails a movement that stays blocked
// (the stall watchdog), and fails closed: a frozen or NaN scanner is a
// controlled stop, never "no obstacle" (issue 10, defect 1).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "tests/commands/rig.h"

namespace ilmr::test {
namespace {

sim::World WorldText(const std::string& text) {
  SourceManager sm;
  DiagnosticEngine diags;
  sim::World w = sim::ParseWorld(sm, sm.Add("w.world", text), diags);
  for (const auto& d : diags.All()) ADD_FAILURE() << FormatText(sm, d);
  return w;
}

// The rig on another world and (optionally) a changed model.
void Rebuild(Rig& rig, const sim::World& world, uint64_t seed = 1,
             const std::function<void(RobotModel&)>& tweak = {}) {
  if (tweak) tweak(rig.model);
  rig.Rebuild(std::make_unique<sim::Simulator>(world, rig.model, sim::SimConfig{.seed = seed}));
}

constexpr const char* kWallAhead = "name w\nstart 0 0 0\nwall 4 -3 4 3\n";

TEST(FailClosed, FrozenScannerFromOneSecondNeverDrivesIntoTheWall) {
  // Issue 10's reproducer: the robot drove into the wall in 20 of 20 runs.
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Rig rig("obsavoid(on)\nspeed(0.5)\ng = goahead(10)\nwait(g)\n", "moro");
    Rebuild(rig, WorldText(kWallAhead), seed);
    rig.sim->InjectFault({hal::SensorId::Scanner, sim::FaultKind::Freeze, 1.0, 1e9});
    rig.Run(12);
    EXPECT_EQ(rig.sim->CollisionCount(), 0u) << "seed " << seed;
    EXPECT_LT(rig.Truth().x + 0.96, 4.0) << "seed " << seed;
    EXPECT_LT(std::abs(rig.speeds.back()), 1e-3) << "seed " << seed;
    EXPECT_NE(rig.Notes().find("[RunSensorStale]"), std::string::npos) << rig.Notes();
    rig.ExpectControlledStop();
  }
}

TEST(FailClosed, NaNScannerFromOneSecondNeverDrivesIntoTheWall) {
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    Rig rig("obsavoid(on)\nspeed(0.5)\ng = goahead(10)\nwait(g)\n", "moro");
    Rebuild(rig, WorldText(kWallAhead), seed);
    rig.sim->InjectFault({hal::SensorId::Scanner, sim::FaultKind::NonFinite, 1.0, 1e9});
    rig.Run(12);
    EXPECT_EQ(rig.sim->CollisionCount(), 0u) << "seed " << seed;
    // Stopped within a ramp of where the NaN came: well short of the wall.
    EXPECT_LT(rig.Truth().x, 1.5) << "seed " << seed;
    EXPECT_LT(std::abs(rig.speeds.back()), 1e-3);
    EXPECT_NE(rig.Notes().find("[RunSensorNonFinite]"), std::string::npos) << rig.Notes();
    rig.ExpectControlledStop();
  }
}

TEST(FailClosed, AFrozenScannerPastTheStallTimeoutFailsTheMovementWithANote) {
  Rig rig("obsavoid(on)\nspeed(0.5)\ng = goahead(10)\nwait(g)\n", "moro");
  Rebuild(rig, WorldText(kWallAhead));
  rig.sim->InjectFault({hal::SensorId::Scanner, sim::FaultKind::Freeze, 1.0, 1e9});
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Failed);
  const std::string notes = rig.Notes();
  EXPECT_NE(notes.find("[RunMovementStalled]"), std::string::npos) << notes;
  EXPECT_NE(notes.find("scanner"), std::string::npos) << notes;
  // The default stall_timeout is 30 s: held from ~2.5 s (scan stale).
  EXPECT_GT(rig.vm->Time(), 30.0);
  EXPECT_LT(rig.vm->Time(), 36.0);
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
}

TEST(FailClosed, AScannerThatRecoversWithinTheStallTimeoutLetsTheMovementGoOn) {
  Rig rig("obsavoid(on)\nspeed(0.4)\ng = goahead(4)\nwait(g)\n", "moro", "open");
  rig.sim->InjectFault({hal::SensorId::Scanner, sim::FaultKind::NonFinite, 1.0, 4.0});
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Truth().x, 4.0, 0.1);
  EXPECT_NE(rig.Notes().find("security wait"), std::string::npos) << rig.Notes();
}

TEST(StallWatchdog, AWayThatNeverClearsFailsTheMovementAfterStallTimeout) {
  Rig rig("obsavoid(stop)\ng = goahead(6)\nwait(g)\n", "moro");
  Rebuild(rig, WorldText(kWallAhead), 1, [](RobotModel& m) { m.stall_timeout = 5; });
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Failed);
  const std::string notes = rig.Notes();
  EXPECT_NE(notes.find("[RunMovementStalled]"), std::string::npos) << notes;
  EXPECT_NE(notes.find("obstacle"), std::string::npos) << notes;
  EXPECT_LT(rig.vm->Time(), 15.0);
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  rig.ExpectControlledStop();
}

TEST(StallWatchdog, TheModelParameterIsReadFromRoboIni) {
  SourceManager sm;
  DiagnosticEngine diags;
  RobotModel m = ParseRobotModel(
      sm, sm.Add("r.ini", "[ROBOT]\nname r\n[PARAMETERS]\nstall_timeout 12.5\n[END]\n"), diags);
  EXPECT_DOUBLE_EQ(m.stall_timeout, 12.5);
  EXPECT_DOUBLE_EQ(DefaultRobotModel().stall_timeout, 30.0);
}

// Test 4 (5.6.3): obsavoid(on) and goahead(5) with a box on the path.
TEST(Test4, DrivesAroundTheBoxAndReachesTheGoalOnEveryVehicleWhereItFits) {
  for (const char* robot : {"moro", "diffdrive"}) {
    Rig rig("obsavoid(on)\nspeed(0.3)\ng = goahead(5)\nwait(g)\n", robot, "boxpath");
    ASSERT_TRUE(rig.Run(120)) << robot << "\n" << rig.Notes();
    EXPECT_EQ(rig.Ok("g"), Outcome::Done) << robot << "\n" << rig.Notes();
    EXPECT_EQ(rig.sim->CollisionCount(), 0u) << robot;
    EXPECT_NEAR(rig.Truth().x, 5.0, 0.15) << robot;
    EXPECT_NEAR(rig.Truth().y, 0.0, 0.15) << robot;
    EXPECT_NE(rig.Notes().find("drives around"), std::string::npos) << robot << rig.Notes();
    // It left the straight to pass the box (0.5 m wide): the reference paths
    // it followed reach beside it.
    double widest = 0;
    for (const motion::Plan& p : rig.Motion().Plans())
      for (const motion::RefPath& seg : p.segments)
        for (const motion::RefPoint& q : seg.points) widest = std::max(widest, std::abs(q.y));
    EXPECT_GT(widest, 0.25 + rig.model.robot_width / 2) << robot;
  }
}

TEST(Test4, WorkpartnerWhereNoDetourFitsHoldsAndFailsWithoutACollision) {
  // 2.2 m long, an 8 m turning circle: no way round the box within the
  // scanner's view. It must not reverse into space it never saw.
  Rig rig("obsavoid(on)\nspeed(0.3)\ng = goahead(5)\nwait(g)\n", "workpartner", "boxpath");
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Failed);
  EXPECT_NE(rig.Notes().find("[RunMovementStalled]"), std::string::npos) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
}

// Without obstacle avoidance the task drives at the box; the protective
// field stops the robot before it (issue 27), and only a model that turns
// the field off lets it hit the box.
TEST(Test4, WithoutObstacleAvoidanceTheFieldStopsTheRobotBeforeTheBox) {
  Rig rig("speed(0.3)\ng = goahead(5)\nwait(g)\n", "moro", "boxpath");
  rig.Run(20);
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  EXPECT_TRUE(rig.hal->FieldStopped());
  EXPECT_LT(std::abs(rig.speeds.back()), 1e-3);
}

TEST(Test4, WithoutObstacleAvoidanceOrFieldTheRobotHitsTheBox) {
  Rig rig("speed(0.3)\ng = goahead(5)\nwait(g)\n", "moro", "boxpath");
  rig.model.field = 0;
  rig.Rebuild(std::make_unique<sim::Simulator>(test::World("boxpath"), rig.model,
                                               sim::SimConfig{.seed = 1}));
  rig.Run(60);
  EXPECT_GT(rig.sim->CollisionCount(), 0u);
}

TEST(ObsAvoid, AOneMetreDoorApproachedOffCentreIsPassed) {
  // A wall across the way at x = 3 with a 1 m door; the path runs 0.15 m
  // off the door's centre line.
  for (const char* robot : {"moro", "diffdrive"}) {
    Rig rig("obsavoid(on)\nspeed(0.3)\ng = goahead(6)\nwait(g)\n", robot);
    Rebuild(rig, WorldText("name d\nstart 0 0.15 0\nwall 3 -4 3 4\ndoor 3 -0.5 3 0.5 d\n"));
    ASSERT_TRUE(rig.Run(60)) << robot << rig.Notes();
    EXPECT_EQ(rig.Ok("g"), Outcome::Done) << robot << rig.Notes();
    EXPECT_EQ(rig.sim->CollisionCount(), 0u) << robot;
    EXPECT_GT(rig.Truth().x, 5.8) << robot;
    // Never stopped on the way: the door is no obstacle to stop for.
    const size_t from = 300, to = rig.speeds.size() - 300;
    for (size_t i = from; i < to; ++i) ASSERT_GT(rig.speeds[i], 0.15) << robot << " tick " << i;
    EXPECT_EQ(rig.Notes().find("stopping"), std::string::npos) << robot << rig.Notes();
  }
}

// A wall across the way at x = 3 with a gap of `gap` m on the path (walls,
// not a `door`: a door is 0.8–1.2 m).
std::string WallWithGap(double gap) {
  return fmt::format("name g\nstart 0 0 0\nwall 3 -4 3 {:.3f}\nwall 3 {:.3f} 3 4\n", -gap / 2,
                     gap / 2);
}

// Issue 27, item 3: the robot passes between jambs when the gap fits its
// body and the protective field's margin (MoRo: 0.6 + 2 × 0.02 m), and
// says why it holds when it does not.
TEST(ObsAvoid, AGapNarrowerThanTheBodyAndTheFieldMarginIsRefusedWithTheNote) {
  Rig rig("obsavoid(on)\nspeed(0.3)\ng = goahead(6)\nwait(g)\n", "moro");
  Rebuild(rig, WorldText(WallWithGap(0.62)), 1, [](RobotModel& m) { m.stall_timeout = 5; });
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Failed);
  const std::string notes = rig.Notes();
  EXPECT_NE(notes.find("[RunGapTooNarrow]"), std::string::npos) << notes;
  EXPECT_NE(notes.find("narrower than the robot's 0.60 m and the field's margin of 0.02 m"),
            std::string::npos)
      << notes;
  EXPECT_NE(notes.find("[RunMovementStalled]"), std::string::npos) << notes;
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  EXPECT_EQ(rig.sim->ContactCount(), 0u);
  EXPECT_LT(rig.Truth().x + 0.96, 2.9);  // held before the wall, not at it
}

TEST(ObsAvoid, AGapWiderThanTheBodyAndTheFieldMarginIsPassedWithoutStopping) {
  // 0.70 m lies inside the seed's band (1.2 × 0.6 m): before, the movement
  // was held "(no way around it)" until stall_timeout.
  Rig rig("obsavoid(on)\nspeed(0.3)\ng = goahead(6)\nwait(g)\n", "moro");
  Rebuild(rig, WorldText(WallWithGap(0.70)));
  ASSERT_TRUE(rig.Run(60)) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Done) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  EXPECT_EQ(rig.sim->ContactCount(), 0u);
  EXPECT_GT(rig.Truth().x, 5.8);
  EXPECT_EQ(rig.Notes().find("[RunObstacleAhead]"), std::string::npos) << rig.Notes();
  EXPECT_EQ(rig.Notes().find("[RunFieldStop]"), std::string::npos) << rig.Notes();
}

// Figure 27's last movement, gotoxy into a 1 m side door of a 2 m corridor
// (the corridor world's geometry) to half a robot length through it, where
// a found door's pose lies: MoRo's front corner has to swing past the far
// jamb. Before, Figure 27 was held there until stall_timeout on 6 of 20
// seeds.
TEST(ObsAvoid, MoroTurnsIntoASideDoorOfTheCorridorWithoutStallingOrContact) {
  const std::string world =
      "name c\nstart 24 0 0\nwall 20 1  34 1  34 -1  20 -1  20 1\n"
      "wall 26 1  26 5  32 5  32 1\ndoor 28.5 1  29.5 1  d\n";
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    Rig rig("obsavoid(on)\nspeed(0.3)\ng = gotoxy(29, 1.6, 90)\nwait(g)\n", "moro");
    Rebuild(rig, WorldText(world), seed);
    ASSERT_TRUE(rig.Run(90)) << "seed " << seed << rig.Notes();
    EXPECT_EQ(rig.Ok("g"), Outcome::Done) << "seed " << seed << rig.Notes();
    EXPECT_EQ(rig.sim->CollisionCount(), 0u) << "seed " << seed;
    EXPECT_EQ(rig.sim->ContactCount(), 0u) << "seed " << seed;
    EXPECT_NEAR(rig.Truth().y, 1.6, 0.1) << "seed " << seed;
    EXPECT_NEAR(rig.Truth().x, 29.0, 0.1) << "seed " << seed;
  }
}

TEST(ObsAvoid, StopModeHoldsAndGoesOnWhenTheWayClears) {
  // The wall is there for 6 s only (a scanner blind spot would be a fault:
  // instead the scanner sees a box that is taken away): modelled by a NaN-free
  // world change is not possible, so obsavoid(stop) with a person crossing
  // the path 1.5 m ahead of the robot's front while it approaches. (People
  // are solid since issue 27: the crossing used to start at y = -3, reach the
  // line after the robot's front had passed it and walk through its flank
  // without it ever stopping.)
  Rig rig("obsavoid(stop)\nspeed(0.3)\ng = goahead(4)\nwait(g)\n", "moro");
  Rebuild(rig, WorldText("name c\nstart 0 0 0\ntarget p red 2.5 -1.5 0.3 path 0.25 2.5 3\n"));
  ASSERT_TRUE(rig.Run(120)) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Done) << rig.Notes();
  EXPECT_NEAR(rig.Truth().x, 4.0, 0.1);
  EXPECT_EQ(rig.sim->ContactCount(), 0u);
  // It held (stood) for the person and went on.
  size_t stood = 0, moved_after = 0;
  for (size_t i = 200; i < rig.speeds.size(); ++i) {
    if (rig.speeds[i] < 0.01) ++stood;
    if (stood > 100 && rig.speeds[i] > 0.25) ++moved_after;
  }
  EXPECT_GT(stood, 100u);
  EXPECT_GT(moved_after, 100u);
}

}  // namespace
}  // namespace ilmr::test

namespace ilmr::test {
namespace {

// A robot whose scanner never publishes (the HAL reads Pending).
class NoScanner : public sim::Simulator {
 public:
  using sim::Simulator::Simulator;
  std::optional<hal::Reading<hal::LaserScan>> LatestScan() const override { return std::nullopt; }
};

// No scan ever (BAD-INPUTS H-02): obstacle avoidance holds the robot, and
// the Hal, which has had no valid scan max_scan_age (1.5 s) after the
// movement asked for motion, latches the protective stop that halts the
// task before stall_timeout; the robot never drove off. (Until 2026-12-25
// the movement failed after stall_timeout, RunMovementStalled.)
TEST(FailClosed, NoScanAtAllHoldsTheRobotUntilTheProtectiveStop) {
  Rig rig("obsavoid(on)\ng = goahead(3)\nwait(g)\n", "moro");
  rig.model.stall_timeout = 3;
  rig.Rebuild(std::make_unique<NoScanner>(World("open"), rig.model, sim::SimConfig{.seed = 1}));
  rig.Run(20);
  EXPECT_NE(rig.Notes().find("[RunScanMissing]"), std::string::npos) << rig.Notes();
  EXPECT_EQ(rig.stack->Halt(), host::HaltCause::ProtectiveStop);
  ASSERT_TRUE(rig.hal->InProtectiveStop());
  EXPECT_EQ(rig.hal->ProtectiveStopCause()->id, DiagId::RunSensorNeverValid);
  EXPECT_NEAR(rig.hal->ProtectiveStopCause()->stamp, 1.5, 0.11);
  EXPECT_EQ(rig.Notes().find("[RunMovementStalled]"), std::string::npos) << rig.Notes();
  EXPECT_LT(rig.sim->TrueDistance(), 1e-3);  // it never drove off
  for (double v : rig.commanded) EXPECT_EQ(v, 0);
}

}  // namespace
}  // namespace ilmr::test
