// The failure rule (ILMR-NOTES "Failures", issue 28 item 1), through
// ilmr-run's code path: a failed command whose variable the task reads (in
// a condition, a wait, a field) is the task's to handle, so the run goes on
// and a task that completes exits 0 with "completed, N failures handled";
// a failure nothing in the task can read ends the run; a protective stop
// ends it whatever the task reads.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "simulator/faults.h"
#include "tests/reliability/run_fixture.h"

namespace {

using namespace ilmr;
using ::testing::HasSubstr;
using ::testing::Not;

class Failures : public testing_support::TempDirTest {
 protected:
  tools::RunSummary Run(const std::string& task, const std::vector<std::string>& faults = {}) {
    tools::RunOptions o;
    o.world = "open";
    o.max_time = 60;
    for (const std::string& f : faults) {
      auto parsed = sim::ParseFault(f);
      EXPECT_TRUE(parsed.ok()) << f;
      if (parsed) o.faults.push_back(*parsed);
    }
    tools::RunSummary s = RunIn(o, task);
    EXPECT_TRUE(s.loaded) << s.error;
    return s;
  }
};

// In the open world there is no box: approach fails at once, "no target"
// (RunApproachNoTarget).
constexpr const char* kNoBox = "t = approach(box,0.5)\n";

TEST_F(Failures, AFailureTheTaskTestsInAConditionIsHandledAndTheRunGoesOn) {
  const tools::RunSummary s =
      Run(std::string(kNoBox) + "if(t.ok == 3)\nspeed(0.3)\ngoahead(1)\nendif\n");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_pose.x, 1.0, 0.1) << "the recovery drove";
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_TRUE(s.failures[0].handled);
  EXPECT_FALSE(s.failures[0].ended_run);
  EXPECT_EQ(s.failures[0].where, "1:1");
  EXPECT_EQ(s.failures[0].variable, "t");
  ASSERT_TRUE(s.failures[0].id.has_value());
  EXPECT_EQ(*s.failures[0].id, DiagId::RunApproachNoTarget);
  const std::string text = tools::FormatSummary(s);
  EXPECT_THAT(text, HasSubstr("completed, 1 failure handled at 1:1 [RunApproachNoTarget]\n"));
  EXPECT_THAT(text, HasSubstr("failed at 1:1 `approach` [RunApproachNoTarget]: handled by the "
                              "task (it reads `t`)"));
  const auto j = nlohmann::json::parse(tools::FormatReportJson(s, {}));
  EXPECT_EQ(j["failures_handled"], 1);
  ASSERT_EQ(j["failures"].size(), 1u);
  EXPECT_EQ(j["failures"][0]["id"], "RunApproachNoTarget");
  EXPECT_EQ(j["failures"][0]["handled"], true);
}

TEST_F(Failures, AWaitOnTheVariableHandlesTheFailure) {
  const tools::RunSummary s = Run(std::string(kNoBox) + "wait(t)\nspeed(0.3)\ngoahead(1)\n");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_pose.x, 1.0, 0.1);
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_TRUE(s.failures[0].handled);
}

// The seed's `Ok=Turn(right)` / `If(Ok)`: the guard reads the value, which
// a failed command never makes true; its body does not run, the guard is
// dropped when nothing else is pending, and the task completes.
TEST_F(Failures, TheSeedsIfOkPatternSkipsItsBodyAndTheTaskCompletes) {
  const tools::RunSummary s =
      Run("ok = approach(box,0.5)\nif(ok)\nspeed(0.3)\ngoahead(1)\nendif\n");
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_NEAR(s.final_pose.x, 0.0, 0.02) << "the body did not run";
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_TRUE(s.failures[0].handled);
  EXPECT_EQ(s.unfired_guards.size(), 1u);
}

// The case: in `lcorridor` a `turn(right)` toward the dead end is
// refused (RunTurnNoRoom); the recovery backs up and turns left into the
// corridor going north, and the run completes (it used to end at 26.1 s,
// cutting the recovery).
TEST_F(Failures, ARefusedTurnInTheLCorridorIsRecoveredByTheTask) {
  tools::RunOptions o;
  o.world = "lcorridor";
  o.max_time = 120;
  const tools::RunSummary s =
      RunIn(o,
            "speed(0.3)\nok = turn(right)\nif(ok.ok == 3)\nspeed(-0.3)\ngoahead(2)\nspeed(0.3)\n"
            "turn(left)\nendif\n");
  ASSERT_TRUE(s.loaded) << s.error;
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_EQ(s.collisions, 0u);
  ASSERT_EQ(s.failures.size(), 1u);
  EXPECT_EQ(s.failures[0].id, DiagId::RunTurnNoRoom);
  EXPECT_TRUE(s.failures[0].handled);
  EXPECT_GT(s.final_pose.y, 0.5) << "into the corridor going north";
  EXPECT_NEAR(s.final_pose.h, kPi / 2, 0.1);
}

TEST_F(Failures, AFailureNothingCanReadEndsTheRun) {
  // Not bound: the goahead after it never gets far.
  const tools::RunSummary s = Run("approach(box,0.5)\nspeed(0.3)\ngoahead(3)\n");
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("1:1 `approach` failed"));
  EXPECT_EQ(s.why_id, DiagId::RunApproachNoTarget);
  EXPECT_LT(s.final_pose.x, 0.5);
  ASSERT_FALSE(s.failures.empty());
  EXPECT_FALSE(s.failures[0].handled);
  EXPECT_TRUE(s.failures[0].ended_run);
  EXPECT_THAT(tools::FormatSummary(s),
              HasSubstr("the task cannot read it (not bound), so the run ended on it; to handle "
                        "it, bind it (`ok = approach(...)`) and read `ok`"));
}

TEST_F(Failures, ABoundVariableTheTaskNeverReadsDoesNotHandleTheFailure) {
  const tools::RunSummary s = Run(std::string(kNoBox) + "speed(0.3)\ngoahead(3)\n");
  EXPECT_FALSE(s.completed);
  EXPECT_LT(s.final_pose.x, 0.5);
  ASSERT_FALSE(s.failures.empty());
  EXPECT_FALSE(s.failures[0].handled);
  EXPECT_THAT(tools::FormatSummary(s), HasSubstr("the task never reads `t`, so the run ended"));
  EXPECT_THAT(tools::FormatSummary(s), Not(HasSubstr("handled at")));
}

// A protective stop is no task failure: the e-stop ends the run although
// the task reads the movement's outcome and has a recovery for it.
TEST_F(Failures, AProtectiveStopEndsTheRunWhateverTheTaskReads) {
  const tools::RunSummary s =
      Run("speed(0.3)\ng = goahead(5)\nif(g.ok == 3)\ngoahead(1)\nendif\nwait(g)\n", {"estop@1"});
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("[RunEStop]"));
  EXPECT_LT(s.final_pose.x, 0.6);
}

}  // namespace

namespace {

// A one-shot reading under a watching guard stays live (ILMR-NOTES
// "Failures"; seed Figures 20 and 27: `Battery=sensor(battery)` /
// `If(Battery<24)` is a battery watch). MoRo's battery starts at 26.4 V
// (1.1 × lowbattery 24 V); `battery-drop@1:0.5` takes 0.5 V/s off it from
// t = 1 s: below 24 V from 5.8 s, at the critical 21.6 V (a protective
// stop) at 10.6 s, after the 2 m drive.
class LiveReadings : public Failures {};

constexpr const char* kWatch =
    "b = sensor(battery)\nif(b < 24)\nbreak(goahead)\nendif\nspeed(0.3)\ng = goahead(2)\nwait(g)\n";

TEST_F(LiveReadings, ABatteryWatchFiresWhenTheBatteryDrops) {
  const tools::RunSummary s = Run(kWatch, {"battery-drop@1:0.5"});
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_TRUE(s.unfired_guards.empty()) << "the watch fired";
  // Below 24 V from t = 5.8 s (a reading a second): the goahead was broken
  // on its way, before its 2 m.
  EXPECT_GT(s.final_pose.x, 0.5);
  EXPECT_LT(s.final_pose.x, 1.9);
}

TEST_F(LiveReadings, WithoutTheDropTheWatchNeverFires) {
  const tools::RunSummary s = Run(kWatch);
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_EQ(s.unfired_guards.size(), 1u);
  EXPECT_NEAR(s.final_pose.x, 2.0, 0.1);
}

// The variable assigned after the reading is the task's value: the sensor
// no longer writes it.
TEST_F(LiveReadings, AnAssignedVariableIsNoLongerTheReadings) {
  const tools::RunSummary s =
      Run("b = sensor(battery)\nwait(b)\nb = 30\nif(b < 24)\nbreak(goahead)\nendif\nspeed(0.3)\n"
          "g = goahead(2)\nwait(g)\n",
          {"battery-drop@1:0.5"});
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_EQ(s.unfired_guards.size(), 1u);
  EXPECT_NEAR(s.final_pose.x, 2.0, 0.1);
}

}  // namespace
