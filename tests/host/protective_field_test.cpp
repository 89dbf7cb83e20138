// The protective field (hal/protective_field.h): its geometry on its own,
// and through the product's stack (host::RobotStack over the simulator): the
// robot stops before what stands on its way whatever the task says, on every
// bundled vehicle, and a stop that does not clear ends the run.
#include "hal/protective_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "model/body.h"
#include "tests/commands/rig.h"

namespace ilmr {
namespace {

using hal::FieldConfig;
using hal::FieldPoint;

FieldConfig Box() {
  FieldConfig c;
  c.front = 1.0;
  c.rear = 0.2;
  c.half_width = 0.3;
  c.side = 0.05;
  c.margin = 0.05;
  return c;
}

TEST(FieldGeometry, StraightAheadTheLeadingEdgeMeetsThePoint) {
  const FieldConfig c = Box();
  const std::vector<FieldPoint> pts{{2.0, 0.1}};
  EXPECT_NEAR(hal::FreeTravel(c, pts, 0, 1, 5), 2.0 - 1.0 - 0.05, 1e-9);
  // Beside the widened footprint: never met going straight.
  const std::vector<FieldPoint> beside{{2.0, 0.36}};
  EXPECT_EQ(hal::FreeTravel(c, beside, 0, 1, 5), 5);
  // Behind the robot: met only reversing, by the rear edge.
  const std::vector<FieldPoint> behind{{-1.0, 0}};
  EXPECT_EQ(hal::FreeTravel(c, behind, 0, 1, 5), 5);
  EXPECT_NEAR(hal::FreeTravel(c, behind, 0, -1, 5), 1.0 - 0.2 - 0.05, 1e-9);
  // Nothing within reach.
  EXPECT_EQ(hal::FreeTravel(c, pts, 0, 1, 0.5), 0.5);
}

TEST(FieldGeometry, OnAnArcTheSweptBodyMeetsWhatStraightWouldMiss) {
  const FieldConfig c = Box();
  // Ahead and to the left: a left turn (curvature 1) sweeps the body into
  // it; straight ahead passes it; a right turn swings away.
  const std::vector<FieldPoint> pts{{1.5, 0.6}};
  EXPECT_EQ(hal::FreeTravel(c, pts, 0, 1, 3), 3);
  const double left = hal::FreeTravel(c, pts, 1.0, 1, 3);
  EXPECT_LT(left, 1.0);
  EXPECT_GT(left, 0.2);
  EXPECT_EQ(hal::FreeTravel(c, pts, -1.0, 1, 3), 3);
}

TEST(FieldGeometry, APointUnderTheBodyLeavesNoRoom) {
  const FieldConfig c = Box();
  const std::vector<FieldPoint> pts{{0.5, 0.1}};
  EXPECT_EQ(hal::FreeTravel(c, pts, 0, 1, 3), 0);
  // Under the widening only, beside the body: it counts where the body
  // itself would meet it, so a robot beside a wall at 3 cm drives on; the
  // same wall ahead, within the widening of the way, stops it there.
  const std::vector<FieldPoint> beside{{0.5, 0.33}, {0.9, 0.33}};
  EXPECT_EQ(hal::FreeTravel(c, beside, 0, 1, 3), 3);
  const std::vector<FieldPoint> ahead{{0.9, 0.33}, {1.5, 0.33}};
  EXPECT_NEAR(hal::FreeTravel(c, ahead, 0, 1, 3), 1.5 - 1.0 - 0.05, 1e-9);
}

TEST(FieldGeometry, TheAllowedSpeedStopsExactlyWithinTheFreeTravel) {
  FieldConfig c = Box();
  c.reaction = 0.25;
  c.accel = 0.5;
  for (double free : {0.1, 0.3, 0.8, 2.0}) {
    const double v = hal::AllowedSpeed(c, free);
    EXPECT_NEAR(hal::StopDistance(c, v), free, 1e-9) << free;
  }
  EXPECT_EQ(hal::AllowedSpeed(c, c.margin), 0);
  EXPECT_EQ(hal::AllowedSpeed(c, 0), 0);
}

// A box across the way at x = 5 m; the task drives into it at 0.5 m/s with
// obstacle avoidance off (its default).
sim::World BoxAhead() {
  sim::World w = test::World("open");
  w.boxes.push_back({{5.2, 0}, 0, 0.2, 0.5});
  return w;
}

struct FieldRun {
  test::Rig rig;
  explicit FieldRun(const std::string& robot, const std::string& task = "speed(0.5)\ngoahead(8)\n")
      : rig(task, robot) {
    rig.Rebuild(std::make_unique<sim::Simulator>(BoxAhead(), rig.model, sim::SimConfig{.seed = 3}));
  }
  // Steps until the run ends or `seconds` have passed.
  void Run(double seconds) {
    Start();
    for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
      if (rig.vm->Finished() || rig.stack->Halt() != host::HaltCause::None) break;
      rig.stack->Step();
    }
  }
  void Start() {
    if (rig.vm->TickCount() == 0) rig.vm->Load(rig.program);
  }
  size_t Reports(DiagId id) const {
    const auto& r = rig.hal->Reports();
    return std::count_if(r.begin(), r.end(), [&](const hal::HalReport& x) { return x.id == id; });
  }
};

class FieldOnEveryVehicle : public ::testing::TestWithParam<const char*> {};

TEST_P(FieldOnEveryVehicle, StopsBeforeABoxWithoutAvoidanceAndEndsTheRunWhenItStays) {
  FieldRun run(GetParam());
  run.Run(20);
  EXPECT_EQ(run.rig.sim->CollisionCount(), 0u);
  EXPECT_TRUE(run.rig.hal->FieldStopped());
  EXPECT_EQ(run.Reports(DiagId::RunFieldStop), 1u);
  EXPECT_LT(std::abs(run.rig.stack->Speed()), 1e-3);
  // The front stopped short of the box's face (x = 5.0), by no more than
  // the margin and a little.
  const double front = run.rig.sim->TruePose().x + hal::FrontOffset(run.rig.model);
  EXPECT_LT(front, 5.0);
  EXPECT_GT(front, 5.0 - 0.25);
  EXPECT_FALSE(run.rig.vm->Finished()) << "the movement is held, not done";
  // Held beyond stall_timeout: the protective stop ends the run.
  run.Run(run.rig.model.stall_timeout + 5);
  // The movement fails on the latch (and with it the task), or the host
  // halts every task a control period later.
  EXPECT_TRUE(run.rig.vm->Finished() || run.rig.stack->Halt() == host::HaltCause::ProtectiveStop);
  ASSERT_TRUE(run.rig.hal->ProtectiveStopCause());
  EXPECT_EQ(run.rig.hal->ProtectiveStopCause()->id, DiagId::RunFieldHeld);
  EXPECT_EQ(run.rig.sim->CollisionCount(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Robots, FieldOnEveryVehicle,
                         ::testing::Values("moro", "workpartner", "diffdrive"),
                         [](const auto& info) { return std::string(info.param); });

TEST(ProtectiveField, OnlyTheModelFileTurnsItOff) {
  FieldRun run("moro");
  run.rig.model.field = 0;
  run.rig.Rebuild(
      std::make_unique<sim::Simulator>(BoxAhead(), run.rig.model, sim::SimConfig{.seed = 3}));
  run.Run(20);
  EXPECT_FALSE(run.rig.hal->Field().on);
  EXPECT_EQ(run.Reports(DiagId::RunFieldStop), 0u);
  EXPECT_GE(run.rig.sim->CollisionCount(), 1u) << "without the field nothing stops it";
}

TEST(ProtectiveField, SlowsAheadOfTheStopInARampNotAJump) {
  FieldRun run("moro");
  const double brake = run.rig.hal->Field().brake;
  double last = 0, largest_drop = 0, at_three = 0;
  run.Start();
  for (int i = 0; i < 3000 && !run.rig.hal->FieldStopped(); ++i) {
    run.rig.stack->Step();
    const double v = run.rig.hal->LastDrive().speed;
    if (run.rig.sim->TruePose().x < 3.0) at_three = v;
    if (run.rig.sim->TruePose().x > 3.0) largest_drop = std::max(largest_drop, last - v);
    last = v;
  }
  EXPECT_NEAR(at_three, 0.5, 1e-9) << "nothing near: the request goes through";
  EXPECT_LE(largest_drop, brake * 0.01 + 1e-9) << "within the vehicle's braking per tick";
  EXPECT_EQ(run.rig.sim->CollisionCount(), 0u);
}

// A person standing on the way walks slowly off it: the field stops the
// robot before the person, and once the way has been clear for field_hold
// the movement goes on by itself and completes, touching nothing.
TEST(ProtectiveField, ResumesAfterTheWayHasBeenClearForTheHold) {
  test::Rig rig("speed(0.3)\ng = goahead(6)\nwait(g)\n");
  SourceManager sm;
  DiagnosticEngine diags;
  sim::World w = sim::ParseWorld(
      sm, sm.Add("w.world", "name walkoff\nstart 0 0 0\nperson p1 red 3 0 path 0.04 3 3\n"), diags);
  ASSERT_FALSE(diags.HasErrors());
  rig.Rebuild(std::make_unique<sim::Simulator>(w, rig.model, sim::SimConfig{.seed = 1}));
  ASSERT_TRUE(rig.Run(80)) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Done);
  EXPECT_EQ(rig.sim->CollisionCount(), 0u);
  const auto& r = rig.hal->Reports();
  const auto stop =
      std::find_if(r.begin(), r.end(), [](const auto& x) { return x.id == DiagId::RunFieldStop; });
  const auto clear =
      std::find_if(r.begin(), r.end(), [](const auto& x) { return x.id == DiagId::RunFieldClear; });
  ASSERT_NE(stop, r.end());
  ASSERT_NE(clear, r.end());
  EXPECT_GE(clear->stamp - stop->stamp, rig.model.field_hold);
  EXPECT_GT(rig.Truth().x, 5.9);
}

}  // namespace
}  // namespace ilmr
