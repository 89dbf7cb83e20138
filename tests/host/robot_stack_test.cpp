// The host's RobotStack (host/robot_stack.h): each rule of its tick, through
// the simulator as ilmr-run runs it, and its one controlled stop.
#include "host/robot_stack.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bytecode/compile.h"
#include "host/sim_body.h"
#include "simulator/faults.h"
#include "simulator/world.h"
#include "tests/common/null_backend.h"
#include "vm/trace.h"

namespace ilmr::host {
namespace {

using ::testing::HasSubstr;

// A task on MoRo in a world given as text, with faults (`--fault` forms).
struct TaskRun {
  RobotModel model = DefaultRobotModel();
  Program program;
  std::unique_ptr<SimBody> body;
  std::unique_ptr<RobotStack> stack;
  TraceRecorder trace;

  // `field`: the model's protective field (off to let the body touch what
  // the field would stop it before).
  TaskRun(const std::string& source, const std::string& world_text,
          const std::vector<std::string>& faults = {}, bool field = true) {
    model.field = field ? 1 : 0;
    SourceManager sm;
    DiagnosticEngine diags;
    auto p = CompileSource(sm.Add("task.ilmr", source), CompileOptions{}, sm, diags);
    for (const auto& d : diags.All()) ADD_FAILURE() << FormatText(sm, d);
    if (p) program = *p;
    sim::World w = sim::ParseWorld(sm, sm.Add("w.world", world_text), diags);
    body = std::make_unique<SimBody>(w, model, sim::SimConfig{.seed = 1});
    for (const std::string& f : faults) {
      auto fault = sim::ParseFault(f);
      EXPECT_TRUE(fault.ok()) << f;
      if (fault) body->Sim().InjectFault(*fault);
    }
    stack = std::make_unique<RobotStack>(*body, model);
    stack->Machine().SetTrace(&trace);
    stack->Load(program);
  }
  // Steps until the stack halts, the task ends or `max_time` s.
  void StepUntilHalt(double max_time) {
    while (stack->Halt() == HaltCause::None && !stack->Machine().Finished() &&
           stack->Now() < max_time)
      stack->Step();
  }
  int Count(EventKind k, Outcome o) const {
    return static_cast<int>(
        std::count_if(trace.Events().begin(), trace.Events().end(),
                      [&](const Event& e) { return e.kind == k && e.outcome == o; }));
  }
  std::optional<uint64_t> FirstTick(EventKind k, Outcome o) const {
    for (const Event& e : trace.Events())
      if (e.kind == k && e.outcome == o) return e.tick;
    return std::nullopt;
  }
};

constexpr const char* kOpen = "name open\nstart 0 0 0\n";
// A movement and a concurrent block that would wait a long time.
constexpr const char* kTwoBlocks = "speed(0.3)\ng = goahead(5)\n\nwait(100)\n";

// Rule 1: the pressed e-stop halts every task before the VM ticks, so no
// command meets the latch and fails on it.
TEST(RobotStack, TheEStopHaltsEveryTaskBeforeTheTick) {
  TaskRun r(kTwoBlocks, kOpen, {"estop@1"});
  r.StepUntilHalt(10);
  EXPECT_EQ(r.stack->Halt(), HaltCause::EStop);
  EXPECT_NEAR(r.stack->Now(), 1.0, 0.02);
  EXPECT_TRUE(r.stack->Machine().Finished()) << "the waiting block is halted too";
  EXPECT_EQ(r.Count(EventKind::CommandEnded, Outcome::Failed), 0) << "halted, not failed";
  EXPECT_GE(r.Count(EventKind::CommandEnded, Outcome::Broken), 1);
}

// Rule 5: a contact halts every task.
TEST(RobotStack, AContactHaltsEveryTask) {
  TaskRun r(kTwoBlocks, "name w\nstart 0 0 0\nwall 1.5 -2 1.5 2\n", {}, /*field=*/false);
  r.StepUntilHalt(30);
  EXPECT_EQ(r.stack->Halt(), HaltCause::Contact);
  EXPECT_GE(r.body->Contacts(), 1u);
  EXPECT_EQ(r.Count(EventKind::BlockEnded, Outcome::Broken), 3) << "both blocks and main";
  r.stack->Step();
  EXPECT_TRUE(r.stack->Machine().Finished());
  EXPECT_EQ(r.Count(EventKind::CommandEnded, Outcome::Failed), 0);
}

// Rule 6: a protective stop (the drive does not follow) lets the running
// movement fail with the HAL's note in its control period, then halts
// every other task; the HAL refuses to speed up from the latch on.
TEST(RobotStack, AProtectiveStopLetsTheMovementFailThenHaltsEveryTask) {
  TaskRun r(kTwoBlocks, kOpen, {"drive-stuck@0.5"});
  r.StepUntilHalt(20);
  ASSERT_EQ(r.stack->Halt(), HaltCause::ProtectiveStop);
  const auto& cause = r.stack->Hal().ProtectiveStopCause();
  ASSERT_TRUE(cause.has_value());
  EXPECT_EQ(cause->id, DiagId::RunDriveNotFollowing);
  EXPECT_GT(r.stack->Now(), cause->stamp + runtime::kControlPeriod);
  EXPECT_LT(r.stack->Now(), cause->stamp + runtime::kControlPeriod + 0.03);
  const auto failed = r.FirstTick(EventKind::CommandEnded, Outcome::Failed);
  const auto broken = r.FirstTick(EventKind::BlockEnded, Outcome::Broken);
  ASSERT_TRUE(failed && broken);
  EXPECT_EQ(*broken - *failed, 10u) << "the movement fails first, with the HAL's note";
  r.stack->Step();
  EXPECT_TRUE(r.stack->Machine().Finished()) << "the waiting block is halted too";
  EXPECT_FALSE(r.stack->Hal().Drive(0.3, 0));
}

// After a halt nothing resumes by itself; the latch outlives the e-stop's
// release, a reset is refused while it is pressed, and lifts only the latch.
TEST(RobotStack, NothingResumesAfterAHaltAndOnlyAResetLiftsTheLatch) {
  TaskRun r(kTwoBlocks, kOpen, {"estop@1:until=2"});
  r.StepUntilHalt(10);
  ASSERT_EQ(r.stack->Halt(), HaltCause::EStop);
  hal::Verdict v = r.stack->ResetProtectiveStop();
  EXPECT_FALSE(v);
  EXPECT_THAT(v.reason, HasSubstr("still pressed"));
  while (r.stack->Now() < 2.5) r.stack->Step();
  EXPECT_EQ(r.stack->Halt(), HaltCause::EStop) << "the release lifts nothing";
  EXPECT_TRUE(r.stack->Hal().InEStop());
  EXPECT_TRUE(r.stack->ResetProtectiveStop());
  EXPECT_EQ(r.stack->Halt(), HaltCause::None);
  EXPECT_TRUE(r.stack->Machine().Finished()) << "the halted tasks stay halted";
  EXPECT_FALSE(r.stack->ResetProtectiveStop()) << "nothing left to reset";
}

// Rule 7 and the controlled stop: observers see every step, those of the
// stop included; the stop ramps within max_accel per control period and
// ends with the robot at rest.
class Counter : public StepObserver {
 public:
  void OnStep(const RobotStack& s) override {
    ++steps;
    commanded.push_back(s.Hal().LastDrive().speed);
  }
  int steps = 0;
  std::vector<double> commanded;
};

TEST(RobotStack, ObserversSeeEveryStepAndTheStopRampsToRest) {
  TaskRun r("speed(0.5)\ngoahead(20)\n", kOpen);
  Counter c;
  r.stack->AddObserver(&c);
  for (int i = 0; i < 500; ++i) r.stack->Step();
  EXPECT_EQ(c.steps, 500);
  ASSERT_GT(r.stack->Speed(), 0.4);
  const RestResult rest = BringToRest(*r.stack, nullptr, kMaxSettle);
  EXPECT_TRUE(rest.at_rest) << rest.note;
  EXPECT_EQ(rest.note, "");
  EXPECT_TRUE(r.stack->AtRest());
  EXPECT_GE(c.steps, 500 + 90) << "0.5 m/s at 0.5 m/s^2: ten ramp steps, the first at once";
  const double step = r.model.max_accel * runtime::kControlPeriod * 1.001 + 1e-9;
  for (size_t i = 1; i < c.commanded.size(); ++i)
    ASSERT_LE(std::abs(c.commanded[i] - c.commanded[i - 1]), step) << "step " << i;
  EXPECT_EQ(c.commanded.back(), 0.0);
  const uint64_t ticks = r.stack->Machine().TickCount();
  (void)BringToRest(*r.stack, nullptr, kMaxSettle);
  EXPECT_EQ(r.stack->Machine().TickCount(), ticks) << "the task does not tick during a stop";
  r.stack->RemoveObserver(&c);
}

// BAD-INPUTS T-13, an error while stopping: the ramp falls by max_accel per
// control period; an error inside it ends the ramp there, the immediate stop
// still follows, once, and the error is said. Cut short (a second signal):
// no ramp, the immediate stop at once.
class RampBackend : public testing_support::NullBackend {
 public:
  double now = 0;
  int throw_at = -1;  // the SetDrive call (0-based) that throws
  std::vector<double> speeds;
  double Now() const override { return now; }
  // Valid readings from the start: the ramp is under test, not the Hal's
  // start-up rule (no motion before the first valid readings, H-02).
  std::optional<hal::Reading<hal::Odometry>> LatestOdometry() const override {
    return hal::Reading<hal::Odometry>{{}, now, 1};
  }
  std::optional<hal::Reading<hal::LaserScan>> LatestScan() const override {
    return hal::Reading<hal::LaserScan>{{}, now, 2};
  }
  void SetDrive(const hal::DriveCommand& c) override {
    if (static_cast<int>(speeds.size()) == throw_at)
      throw std::runtime_error("the cmd_vel writer is gone");
    speeds.push_back(c.speed);
  }
};

class RampBody : public Body {
 public:
  RampBackend backend;
  int stops = 0;
  hal::RobotBackend& Backend() override { return backend; }
  void Advance(double dt) override { backend.now += dt; }
  bool HasTruth() const override { return false; }
  std::optional<BodyState> State() const override { return std::nullopt; }
  void StopNow() override { ++stops; }
};

TEST(BringToRest, AnErrorInsideTheRampStillEndsInTheImmediateStopAndIsSaid) {
  const RobotModel m = DefaultRobotModel();  // moro: max_accel 0.5 m/s^2
  for (int throw_at : {-1, 3}) {
    SCOPED_TRACE(throw_at);
    RampBody b;
    b.backend.throw_at = throw_at;
    RobotStack stack(b, m);
    ASSERT_TRUE(stack.Hal().Drive(0.5, 0));
    const RestResult r = BringToRest(stack, nullptr, kMaxSettle);
    EXPECT_EQ(b.stops, 1);
    if (throw_at < 0) {
      EXPECT_EQ(r.note, "");
      ASSERT_GE(b.backend.speeds.size(), 11u);  // 0.5, then 0.45 … 0 by 0.05 a period
      EXPECT_NEAR(b.backend.speeds[1], 0.45, 1e-9);
      EXPECT_EQ(b.backend.speeds.back(), 0);
    } else {
      EXPECT_THAT(r.note, HasSubstr("the stop ramp failed (the cmd_vel writer is gone)"));
      EXPECT_FALSE(r.at_rest);
      EXPECT_EQ(b.backend.speeds.size(), 3u);  // 0.5, 0.45, 0.40: the fourth threw
    }
  }
  RampBody b;
  RobotStack stack(b, m);
  ASSERT_TRUE(stack.Hal().Drive(0.5, 0));
  const RestResult r = BringToRest(stack, nullptr, kMaxSettle, [] { return true; });
  EXPECT_EQ(b.stops, 1);
  EXPECT_EQ(b.backend.speeds.size(), 1u);
  EXPECT_THAT(r.note, HasSubstr("cut short"));
}

}  // namespace
}  // namespace ilmr::host
