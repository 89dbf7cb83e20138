// The parts RuntimeEnv composes, each on its own: the define commands'
// settings, who drives and the stop ramp, and the task's stores.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/commands/drive_arbiter.h"
#include "runtime/commands/motion_settings.h"
#include "runtime/commands/scan_features.h"
#include "runtime/commands/stores.h"
#include "tests/commands/rig.h"

namespace ilmr {
namespace {

using runtime::DriveArbiter;
using runtime::kControlPeriod;

// The rig's HAL at rest on a task that never drives.
struct StandingRig {
  test::Rig rig{"wait(100)"};
  StandingRig() {
    for (int i = 0; i < 20; ++i) rig.stack->Step();
  }
  void Advance(double seconds) {
    const int ticks = static_cast<int>(std::lround(seconds / rig.stack->Dt()));
    for (int i = 0; i < ticks; ++i) rig.stack->Step();
  }
};

TEST(DriveArbiter, TheStopRampFallsByMaxAccelOncePerControlPeriod) {
  StandingRig s;
  hal::Hal& hal = *s.rig.hal;
  const double accel = 0.5;
  DriveArbiter drive(hal, accel);
  ASSERT_TRUE(hal.Drive(0.3, 0.2));
  drive.BeginStop();
  EXPECT_TRUE(drive.Stopping());
  std::vector<double> steps;
  for (int i = 0; i < 10 && drive.Stopping(); ++i) {
    drive.Step();
    steps.push_back(hal.LastDrive().speed);
    drive.Step();  // the same instant: no second step
    EXPECT_EQ(hal.LastDrive().speed, steps.back());
    s.Advance(kControlPeriod);
  }
  const std::vector<double> want{0.25, 0.2, 0.15, 0.1, 0.05, 0.0};
  ASSERT_EQ(steps.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_NEAR(steps[i], want[i], 1e-9) << i;
  EXPECT_FALSE(drive.Stopping());
  EXPECT_NEAR(hal.LastDrive().curvature, 0.2, 1e-12);  // the curvature is kept
}

TEST(DriveArbiter, AMovementThatTakesTheDriveEndsTheRamp) {
  StandingRig s;
  hal::Hal& hal = *s.rig.hal;
  DriveArbiter drive(hal, 0.5);
  ASSERT_TRUE(hal.Drive(0.3, 0));
  const int a = 0, b = 0;
  drive.Take(&a);
  EXPECT_TRUE(drive.Owns(&a));
  EXPECT_TRUE(drive.Active());
  drive.Release(&b);  // not the owner: nothing changes
  EXPECT_TRUE(drive.Owns(&a));
  drive.BeginStop();  // the owner gives up the drive
  EXPECT_FALSE(drive.Active());
  drive.Take(&b);
  EXPECT_FALSE(drive.Stopping());
  drive.Step();
  EXPECT_EQ(hal.LastDrive().speed, 0.3);  // the ramp does not drive under a movement
  drive.Release(&b);
  EXPECT_FALSE(drive.Active());
}

TEST(DriveArbiter, TheRestOfALinkedPlanIsTakenOnce) {
  StandingRig s;
  DriveArbiter drive(*s.rig.hal, 0.5);
  EXPECT_FALSE(drive.TakeRest());
  drive.OfferRest(motion::Plan{}, 0.4);
  auto rest = drive.TakeRest();
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->second, 0.4);
  EXPECT_FALSE(drive.TakeRest());
}

TEST(MotionSettings, SpeedWithWTakesEffectWhenTheMovementEnds) {
  RobotModel model = DefaultRobotModel();
  runtime::MotionSettings m(model);
  EXPECT_EQ(m.SetSpeedValue(), model.default_speed);
  m.SetSpeed(0.4);
  m.SetSpeedAfterMovement(0.2);
  EXPECT_EQ(m.Speed(), 0.4);
  m.MovementEnded();
  EXPECT_EQ(m.Speed(), 0.2);
  m.SetSpeed(0.5);
  m.MovementEnded();  // nothing pending: the set speed stays
  EXPECT_EQ(m.Speed(), 0.5);
}

TEST(MotionSettings, TheModeCapLimitsTheSpeedButKeepsTheSetting) {
  runtime::MotionSettings m(DefaultRobotModel());
  m.SetSpeed(-0.5);
  m.SetSpeedCap(0.2);
  EXPECT_EQ(m.Speed(), -0.2);
  EXPECT_EQ(m.SetSpeedValue(), -0.5);
}

TEST(MotionSettings, AdvanceStopIsConsumedByOneMovement) {
  runtime::MotionSettings m(DefaultRobotModel());
  m.SetAdvanceStop(0.3);
  EXPECT_EQ(m.TakeAdvanceStop(), 0.3);
  EXPECT_FALSE(m.TakeAdvanceStop());
}

hal::Odometry Odo(double x, double y, double h, double speed) {
  hal::Odometry o;
  o.pose = {x, y, h};
  o.speed = speed;
  return o;
}

TEST(PathStore, ARecordingKeepsAPointEveryIntervalAndEndsWhereTheRobotStands) {
  runtime::PathStore paths(0.5);
  EXPECT_FALSE(paths.CloseRecording(Odo(0, 0, 0, 0)));  // none open
  paths.StartRecording("p", Odo(0, 0, 0, 0));
  EXPECT_TRUE(paths.Recording());
  for (int i = 1; i <= 21; ++i) paths.Step(Odo(0.1 * i, 0, 0, 0.3));
  const auto len = paths.CloseRecording(Odo(2.1, 0, 0, 0));
  ASSERT_TRUE(len);
  EXPECT_NEAR(*len, 2.1, 1e-9);
  EXPECT_FALSE(paths.Recording());
  const auto* pts = paths.FindPath("p");
  ASSERT_NE(pts, nullptr);
  ASSERT_EQ(pts->size(), 5u);  // 0, 0.5, 1.0, 1.5 and the end 2.1 (0.1 past 2.0 moves it)
  EXPECT_NEAR(pts->back().x, 2.1, 1e-9);
  EXPECT_EQ(paths.FindPathTravel("p").size(), pts->size());
  for (const auto& t : paths.FindPathTravel("p")) EXPECT_EQ(t.dir, 1);
}

TEST(PathStore, ACreatedPathHasNoTravelAndReplacesARecordedOne) {
  runtime::PathStore paths(0.5);
  paths.StartRecording("p", Odo(0, 0, 0, 0));
  paths.Step(Odo(1, 0, 0, 0.3));
  ASSERT_TRUE(paths.CloseRecording(Odo(1, 0, 0, 0)));
  EXPECT_FALSE(paths.FindPathTravel("p").empty());
  paths.SetPath("p", {{0, 0}, {0, 1}});
  EXPECT_TRUE(paths.FindPathTravel("p").empty());
  EXPECT_EQ(paths.FindPath("p")->size(), 2u);
  EXPECT_EQ(paths.FindPath("q"), nullptr);
}

TEST(DoorStore, AStatementSkipsItsOwnDoorsUntilTheRobotWasAway) {
  runtime::DoorStore doors(0.1);
  const SourcePos here{0, 3, 1}, other{0, 4, 1};
  doors.Report(here, {2, 1, 0});
  EXPECT_TRUE(doors.Reported(here, {2.05, 1, 0}));  // within the tolerance
  EXPECT_FALSE(doors.Reported(here, {2.3, 1, 0}));  // another door
  EXPECT_FALSE(doors.Reported(other, {2, 1, 0}));   // another statement
  doors.ForgetAway({2 + runtime::kDoorAwayDistance - 0.1, 1, 0});
  EXPECT_TRUE(doors.Reported(here, {2, 1, 0}));
  doors.ForgetAway({2 + runtime::kDoorAwayDistance + 0.1, 1, 0});
  EXPECT_FALSE(doors.Reported(here, {2, 1, 0}));
}

}  // namespace
}  // namespace ilmr
