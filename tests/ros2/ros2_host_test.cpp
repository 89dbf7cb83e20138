// The host's RobotStack over a ROS 2 robot (host::BusBody on Ros2Backend,
// what `ilmr-run --robot-bus ros2` runs), against the fake robot over real
// DDS in the suite's network namespace: the rules of the tick that the
// simulator's tests (tests/host) check, here on the wall clock, and the one
// controlled stop as the robot's /cmd_vel sees it.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "bytecode/compile.h"
#include "host/bus_body.h"
#include "host/pacer.h"
#include "host/robot_stack.h"
#include "ros2/ros2_backend.h"
#include "tests/ros2/fake_robot.h"

namespace ilmr::ros2 {
namespace {

// A task on a ROS 2 robot, paced to the wall clock as ilmr-run paces it.
struct BusRun {
  RobotModel model = DefaultRobotModel();
  Program program;
  FakeRobot robot;
  Ros2Backend bus{model, {}};
  host::BusBody body{bus};
  std::unique_ptr<host::RobotStack> stack;
  host::Pacer pacer{0.01};

  // The fake robot stands (whatever /cmd_vel says: its wheels do not turn).
  explicit BusRun(const std::string& source) {
    robot.v = 0;
    robot.omega = 0;
    SourceManager sm;
    DiagnosticEngine diags;
    auto p = CompileSource(sm.Add("task.ilmr", source), CompileOptions{}, sm, diags);
    for (const auto& d : diags.All()) ADD_FAILURE() << FormatText(sm, d);
    if (p) program = *p;
    std::string missing;
    EXPECT_TRUE(bus.WaitForRobot(5, &missing)) << missing;
    hal::HalConfig config;
    config.max_odometry_age = bus.SensorTimeout();
    config.max_scan_age = bus.SensorTimeout();
    stack = std::make_unique<host::RobotStack>(body, model, host::StackOptions{.hal = config});
    stack->Load(program);
  }
  // Paced steps for `seconds` of the wall clock, or until the stack halts.
  void StepFor(double seconds) {
    const double until = stack->Now() + seconds;
    while (stack->Now() < until && stack->Halt() == host::HaltCause::None) {
      stack->Step();
      pacer.Wait();
    }
  }
};

// Rule 1 on the bus: the robot's e-stop halts every task before the tick;
// the latch outlives the release and only a reset lifts it.
TEST(Ros2Host, TheEStopHaltsEveryTaskAndOnlyAResetLiftsIt) {
  BusRun r("wait(100)\n");
  r.StepFor(0.3);
  ASSERT_EQ(r.stack->Halt(), host::HaltCause::None);
  EStopButton button;
  const auto t0 = std::chrono::steady_clock::now();
  while (r.stack->Halt() == host::HaltCause::None && std::chrono::steady_clock::now() - t0 < 3s) {
    button.Publish(true);
    r.StepFor(0.05);
  }
  ASSERT_EQ(r.stack->Halt(), host::HaltCause::EStop);
  r.stack->Step();
  EXPECT_TRUE(r.stack->Machine().Finished()) << "the waiting task is halted";
  EXPECT_FALSE(r.stack->ResetProtectiveStop()) << "refused while pressed";
  while (r.bus.EStopPressed() && std::chrono::steady_clock::now() - t0 < 6s) {
    button.Publish(false);
    r.stack->Step();
    r.pacer.Wait();
  }
  r.stack->Step();
  EXPECT_TRUE(r.stack->Hal().InEStop()) << "the release lifts nothing";
  EXPECT_TRUE(r.stack->ResetProtectiveStop());
  EXPECT_EQ(r.stack->Halt(), host::HaltCause::None);
}

// Rule 6 on the bus: the wheels do not follow (the fake robot stands
// whatever /cmd_vel says): the HAL latches the protective stop, the movement
// fails with its note, and then every task is halted.
TEST(Ros2Host, ADriveThatDoesNotFollowIsAProtectiveStopThatHaltsEveryTask) {
  BusRun r("speed(0.3)\ng = goahead(5)\n\nwait(100)\n");
  r.StepFor(5);
  ASSERT_EQ(r.stack->Halt(), host::HaltCause::ProtectiveStop);
  ASSERT_TRUE(r.stack->Hal().ProtectiveStopCause().has_value());
  EXPECT_EQ(r.stack->Hal().ProtectiveStopCause()->id, DiagId::RunDriveNotFollowing);
  EXPECT_FALSE(r.stack->Hal().Drive(0.3, 0)) << "nothing speeds the robot up after the latch";
  r.stack->Step();
  EXPECT_TRUE(r.stack->Machine().Finished());
}

// The one controlled stop on the bus: /cmd_vel falls by max_accel per
// control period to zero, and the stop ends in the immediate zero.
TEST(Ros2Host, TheControlledStopRampsTheCmdVelToZero) {
  BusRun r("wait(100)\n");
  r.StepFor(0.2);
  ASSERT_TRUE(r.stack->Hal().Drive(0.5, 0));
  r.StepFor(0.2);
  r.robot.ClearCommands();
  const host::RestResult rest = host::BringToRest(*r.stack, &r.pacer, host::kMaxSettle);
  EXPECT_TRUE(rest.at_rest) << rest.note;
  ASSERT_TRUE(r.robot.WaitFor([](const FakeRobot::Cmd& c) { return c.v == 0; }));
  const auto cmds = r.robot.Commands();
  ASSERT_GE(cmds.size(), 5u);
  EXPECT_LE(cmds.front().v, 0.5);
  const double step = r.model.max_accel * runtime::kControlPeriod + 1e-6;
  for (size_t i = 1; i < cmds.size(); ++i) {
    EXPECT_LE(cmds[i].v, cmds[i - 1].v + 1e-9) << i;
    EXPECT_LE(cmds[i - 1].v - cmds[i].v, step) << "no jump to zero at " << i;
  }
  EXPECT_EQ(cmds.back().v, 0);
}

}  // namespace
}  // namespace ilmr::ros2
