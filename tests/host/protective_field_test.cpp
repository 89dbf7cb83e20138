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
#include "simulator/scanner.h"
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

// An articulated body (Workpartner: the front axle 0.55 m behind the front,
// 1.65 m ahead of the rear) swings about its axle as the joint moves, with
// no travel: a wall 0.2 m beside the rear is met by a clockwise swing of
// 0.3 rad that no arc within the stopping distance reaches.
TEST(FieldGeometry, AnArticulatedSwingMeetsWhatItsArcWouldMiss) {
  FieldConfig c;
  c.front = 0.55;
  c.rear = 1.65;
  c.half_width = 0.5;
  c.side = 0;
  c.margin = 0.02;
  const std::vector<FieldPoint> wall{{-1.5, 0.7}};
  EXPECT_EQ(hal::FreeTravel(c, wall, 0.25, -1, 0.2), 0.2);
  EXPECT_TRUE(hal::SwingMeets(c, wall, -0.3));
  EXPECT_FALSE(hal::SwingMeets(c, wall, 0.3)) << "the rear swings away";
  EXPECT_FALSE(hal::SwingMeets(c, wall, -0.05)) << "a small swing leaves the margin";
  EXPECT_FALSE(hal::SwingMeets(c, wall, 0));
  // A wall already within the margin beside the rear: swinging towards it
  // counts, swinging away does not hold the joint.
  const std::vector<FieldPoint> close{{-1.5, 0.51}};
  EXPECT_TRUE(hal::SwingMeets(c, close, -0.3));
  EXPECT_FALSE(hal::SwingMeets(c, close, 0.3));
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

// Moving echoes (scan differencing) on exact scans of a corridor: walls 0.5 m
// to each side of the robot's line, a door jamb ahead, a person (radius
// 0.25 m).
struct Scene {
  std::vector<sim::Segment> walls{{{-2, 0.5}, {10, 0.5}},
                                  {{-2, -0.5}, {3, -0.5}},
                                  {{3, -0.5}, {3, -2}},
                                  {{3.9, -0.5}, {3.9, -2}},
                                  {{3.9, -0.5}, {10, -0.5}}};
  hal::LaserScan Scan(const hal::Pose& at, std::vector<sim::Circle> people = {}) const {
    return sim::Scan(at, walls, people, 30, 0, nullptr);
  }
};

std::vector<FieldPoint> Moving(hal::MovingEchoes& m, const hal::LaserScan& s, double t) {
  m.Add(s.origin, s.ranges, s.max_range, hal::LaserScan::kFirstAngle, hal::LaserScan::kStep, t,
        0.01);
  std::vector<FieldPoint> out;
  for (const hal::MovingEcho& e : m.Echoes()) {
    if (e.stamp == t) out.push_back(e.at);
  }
  return out;
}

TEST(MovingEchoes, WallsSeenFromWhereTheRobotDroveAreNotMoving) {
  const Scene scene;
  hal::MovingEchoes m;
  // Driving at 0.5 m/s past the door (its jambs come into view and go by),
  // turning a little: no echo moves.
  for (int i = 0; i <= 40; ++i) {
    const double t = 0.2 * i;
    const hal::Pose at{0.1 * i, 0.05 * std::sin(t), 0.1 * std::sin(0.7 * t)};
    EXPECT_TRUE(Moving(m, scene.Scan(at), t).empty()) << "t=" << t;
  }
}

TEST(MovingEchoes, AWallSeenEdgeOnFromTheDoorwayIsNotMovingWhenItsFaceComesIntoView) {
  // A wall across the way with a door (x = 2.4, gap |y| < 0.6), driven
  // through on a diagonal (Figure 20's box room door): from the doorway the
  // wall beside the jamb is seen edge-on, the old beams skim past it; from
  // inside the room its face shows. It stood there all along.
  const std::vector<sim::Segment> walls{{{2.4, 0.6}, {2.4, 5}}, {{2.4, -0.6}, {2.4, -5}}};
  hal::MovingEchoes m;
  const double c = std::cos(-0.7), s = std::sin(-0.7);
  for (int i = -20; i <= 20; ++i) {
    const double t = 0.2 * i, d = 0.06 * i;
    const hal::Pose at{2.4 + c * d, s * d, -0.7};
    EXPECT_TRUE(Moving(m, sim::Scan(at, walls, {}, 30, 0, nullptr), t).empty()) << "t=" << t;
  }
}

TEST(MovingEchoes, APersonWalkingAcrossIsSeenMovingWhereTheyStand) {
  const Scene scene;
  hal::MovingEchoes m;
  std::vector<FieldPoint> last;
  // The robot stands at the origin; a person walks across at 0.3 m/s, 2 m
  // ahead, in the corridor.
  for (int i = 0; i <= 7; ++i) {
    const double t = 0.2 * i;
    const sim::Vec2 person{2.0, -0.3 + 0.3 * t};
    last = Moving(m, scene.Scan({0, 0, 0}, {{person, 0.25}}), t);
    if (t < hal::MovingEchoes::kMinWindow) {
      EXPECT_TRUE(last.empty()) << "nothing to compare yet";
    }
  }
  ASSERT_FALSE(last.empty());
  const sim::Vec2 person{2.0, -0.3 + 0.3 * 1.4};
  for (const FieldPoint& p : last) {
    EXPECT_NEAR(std::hypot(p.x - person.x, p.y - person.y), 0.25, 0.01) << "on the person";
  }
  // Once they stand, nothing new moves, and soon they are an obstacle like
  // any other: nothing moving is left, not even remembered.
  for (double t = 1.6; t < 1.5 + hal::MovingEchoes::kMemory; t += 0.2) {
    const auto fresh = Moving(m, scene.Scan({0, 0, 0}, {{person, 0.25}}), t);
    if (t > 1.4 + hal::MovingEchoes::kWindow) {
      EXPECT_TRUE(fresh.empty()) << t;
    }
  }
  EXPECT_TRUE(m.Echoes().empty());
}

TEST(MovingEchoes, SomeoneWhoWalkedOutOfViewIsRememberedForAWhile) {
  const Scene scene;
  hal::MovingEchoes m;
  // Walking across 1 m ahead, then out of the scanner's view (it sees
  // x > 0 only): where they were seen is free now, but they are near.
  double t = 0;
  for (; t < 1.01; t += 0.2) Moving(m, scene.Scan({0, 0, 0}, {{{0.3, -0.3 + 0.5 * t}, 0.15}}), t);
  ASSERT_FALSE(m.Echoes().empty());
  Moving(m, scene.Scan({0, 0, 0}, {{{-1.0, 0.2}, 0.15}}), 1.2);
  Moving(m, scene.Scan({0, 0, 0}, {{{-1.0, 0.2}, 0.15}}), 1.4);
  EXPECT_FALSE(m.Echoes().empty()) << "out of view: remembered";
  // Past kMemory only those whose course is known are kept (for it), and
  // past kTrackedMemory none.
  Moving(m, scene.Scan({0, 0, 0}, {{{-1.0, 0.2}, 0.15}}), 1.0 + hal::MovingEchoes::kMemory + 0.3);
  for (const hal::MovingEcho& e : m.Echoes()) EXPECT_TRUE(e.tracked);
  Moving(m, scene.Scan({0, 0, 0}, {{{-1.0, 0.2}, 0.15}}),
         1.0 + hal::MovingEchoes::kTrackedMemory + 0.3);
  EXPECT_TRUE(m.Echoes().empty()) << "for kTrackedMemory s at most";
}

TEST(MovingEchoes, APersonSeenAgainReplacesWhereTheyWereAndIsTracked) {
  const Scene scene;
  hal::MovingEchoes m;
  // Walking along the corridor toward the robot for 3 s: what is
  // remembered is near where they are now, not the whole way behind them,
  // and their velocity is known.
  for (double t = 0; t < 3.01; t += 0.2)
    Moving(m, scene.Scan({0, 0, 0}, {{{3.5 - 0.5 * t, 0}, 0.2}}), t);
  ASSERT_FALSE(m.Echoes().empty());
  for (const hal::MovingEcho& e : m.Echoes()) {
    EXPECT_LT(e.at.x, 2.0) << "t=" << e.stamp;
    EXPECT_TRUE(e.tracked);
    EXPECT_NEAR(e.velocity.x, -0.5, 0.1);
    EXPECT_NEAR(e.velocity.y, 0, 0.1);
  }
}

// EchoMemory: what the scanner saw beside a door it drove through is still
// there when the robot reverses out with the scanner facing away; only what
// lies behind (or at the edge of) the newest scan's view is handed out, and
// old or far echoes are forgotten.
TEST(EchoMemory, KeepsTheJambsOfADoorDrivenThroughForAReverseOut) {
  const std::vector<sim::Segment> walls{{{2.4, 0.6}, {2.4, 5}}, {{2.4, -0.6}, {2.4, -5}}};
  hal::EchoMemory mem;
  // Towards the door and through it, 0.5 m per scan.
  for (int i = 0; i <= 8; ++i) {
    const hal::Pose at{0.5 * i - 1, 0, 0};
    const hal::LaserScan s = sim::Scan(at, walls, {}, 30, 0, nullptr);
    mem.Add(s.origin, s.ranges, s.max_range, hal::LaserScan::kFirstAngle, hal::LaserScan::kStep,
            0.2 * i, at);
  }
  ASSERT_GT(mem.size(), 50u);
  // In the room (x = 3), the scanner facing on into it: the jambs behind.
  std::vector<FieldPoint> behind;
  mem.Behind({3.0, 0, 0}, &behind);
  const bool jamb = std::any_of(behind.begin(), behind.end(), [](const FieldPoint& p) {
    return std::abs(p.x - 2.4) < 0.03 && std::abs(std::abs(p.y) - 0.62) < 0.05;
  });
  EXPECT_TRUE(jamb) << "the door's jambs are remembered";
  // Facing the door from the room's far side: in view, not handed out.
  std::vector<FieldPoint> ahead;
  mem.Behind({0.0, 0, 0}, &ahead);
  EXPECT_TRUE(std::none_of(ahead.begin(), ahead.end(),
                           [](const FieldPoint& p) { return p.x > 1.0 + 1e-9; }));
  // Far away or long after, forgotten.
  const std::vector<sim::Segment> nothing;
  const hal::LaserScan none = sim::Scan({40, 0, 0}, nothing, {}, 30, 0, nullptr);
  mem.Add(none.origin, none.ranges, none.max_range, hal::LaserScan::kFirstAngle,
          hal::LaserScan::kStep, 2.0, {40, 0, 0});
  EXPECT_EQ(mem.size(), 0u);
  mem.Clear();
  EXPECT_EQ(mem.size(), 0u);
}

// Echoes of cells mirrored through the frame's origin do not overwrite each
// other (the cell key once collided: (1, 0) and (-1, -2) were one cell).
TEST(EchoMemory, CellsEitherSideOfTheOriginAreKeptApart) {
  // Two walls either side of the origin, 1.02 m left and 1.07 m right.
  const std::vector<sim::Segment> walls{{{-3, 1.02}, {3, 1.02}}, {{-3, -1.07}, {3, -1.07}}};
  hal::EchoMemory both;
  const hal::LaserScan s = sim::Scan({-2.5, 0, 0}, walls, {}, 30, 0, nullptr);
  both.Add(s.origin, s.ranges, s.max_range, hal::LaserScan::kFirstAngle, hal::LaserScan::kStep, 1.0,
           {-2.5, 0, 0});
  std::vector<FieldPoint> all;
  both.Behind({10, 0, 0}, &all);
  int left = 0, right = 0;
  for (const FieldPoint& p : all) (p.y > 0 ? left : right) += (p.x > -1 && p.x < 1);
  EXPECT_GT(left, 20);
  EXPECT_GT(right, 20);
}

TEST(MovingEchoes, AfterClearNothingIsComparedWithTheOldFrame) {
  const Scene scene;
  hal::MovingEchoes m;
  Moving(m, scene.Scan({0, 0, 0}), 0);
  m.Clear();
  // The same place seen from a frame 1 m off (a locate moved the frame):
  // compared with the old one, every wall would seem to have moved.
  EXPECT_TRUE(Moving(m, scene.Scan({1, 0.2, 0.3}), 0.8).empty());
}

TEST(FieldGeometry, SomethingMovingLimitsTheSpeedByHowSoonItCouldReachTheBody) {
  FieldConfig c = Box();
  c.moving = 1.0;
  c.reaction = 0.1;
  c.brake = 0.75;
  double near = 0;
  auto now = [](std::vector<FieldPoint> pts, double stamp = 0) {
    std::vector<hal::MovingEcho> out;
    for (const FieldPoint& p : pts) out.push_back({p, stamp, {}, false});
    return out;
  };
  // 1.2 m to the left of the body, nothing ahead: the speed from which the
  // robot stops before a person at 1 m/s could cover the distance.
  const auto left = now({{0.5, 1.5}});
  const double v = hal::MovingAllowedSpeed(c, left, 0, 1, 0.3, 0.2, &near);
  EXPECT_NEAR(near, 1.2, 1e-9);
  EXPECT_NEAR(v, 0.75 * ((1.2 - 0.05) / 1.0 - 0.1 - 0.2), 1e-9);
  // Seen longer ago, it may have come nearer since.
  EXPECT_LT(hal::MovingAllowedSpeed(c, left, 0, 1, 0.3, 0.6, &near), v);
  // Nearer than the person covers in the reaction and the scan's age: stop.
  const auto close = now({{0.5, 0.6}});
  EXPECT_EQ(hal::MovingAllowedSpeed(c, close, 0, 1, 0.3, 0.2, &near), 0);
  // Ahead on the way: the swept body comes nearer than it stands.
  hal::MovingAllowedSpeed(c, now({{2.0, 0}}), 0, 1, 0.5, 0, &near);
  EXPECT_NEAR(near, 0.5, 1e-9);
  // Nothing moving, or field_moving_speed 0: no limit.
  EXPECT_TRUE(std::isinf(hal::MovingAllowedSpeed(c, {}, 0, 1, 0.3, 0, &near)));
  c.moving = 0;
  EXPECT_TRUE(std::isinf(hal::MovingAllowedSpeed(c, close, 0, 1, 0.3, 0, &near)));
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

// A person walking at 0.5 m/s across the line of a robot driving at
// 0.3 m/s, timed to walk into its side: the field sees the person move and
// stops the robot before they meet, on every vehicle; the person passes in
// front, the way clears and the movement completes.
class PersonCrossing : public ::testing::TestWithParam<std::tuple<const char*, int>> {};

TEST_P(PersonCrossing, TheFieldStopsTheRobotBeforeAPersonWalkingAtItsSide) {
  const auto [robot, seed] = GetParam();
  test::Rig rig("speed(0.3)\ng = goahead(8)\nwait(g)\n", robot);
  SourceManager sm;
  DiagnosticEngine diags;
  sim::World w =
      sim::ParseWorld(sm,
                      sm.Add("w.world",
                             "name cross\nstart 0 0 0\nwall -3 -6 12 -6 12 6 -3 6 -3 -6\n"
                             "person p1 red 3 -5 0.25 path 0.5 3 5\n"),
                      diags);
  ASSERT_FALSE(diags.HasErrors());
  rig.Rebuild(std::make_unique<sim::Simulator>(
      w, rig.model, sim::SimConfig{.seed = static_cast<uint64_t>(seed)}));
  ASSERT_TRUE(rig.Run(120)) << rig.Notes();
  EXPECT_EQ(rig.sim->CollisionCount(), 0u) << rig.Notes();
  EXPECT_EQ(rig.Ok("g"), Outcome::Done) << rig.Notes();
  const auto& r = rig.hal->Reports();
  EXPECT_TRUE(std::any_of(r.begin(), r.end(), [](const auto& x) {
    return x.id == DiagId::RunFieldMoving;
  })) << "stopped for the person moving, not for where they stood";
}

INSTANTIATE_TEST_SUITE_P(Robots, PersonCrossing,
                         ::testing::Combine(::testing::Values("moro", "workpartner", "diffdrive"),
                                            ::testing::Values(1, 2, 3)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param)) + "_seed" +
                                  std::to_string(std::get<1>(info.param));
                         });

}  // namespace
}  // namespace ilmr
