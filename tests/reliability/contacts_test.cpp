// Targets and people are solid (issue 27 item 1), measured through ilmr-run's
// code path and binary: a person standing on the path is a collision the
// run fails on (it used to report "completed, collisions 0" after driving
// through), a person walking into the parked robot is listed under
// `contacts` and ends the run too (rule 5 of RobotStack::Step halts every
// task on a new contact), and the summary and the JSON report show each
// contact with its time, what was touched and the robot's speed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "model/robot_model.h"
#include "tests/reliability/run_fixture.h"

namespace {

using namespace ilmr;
using ::testing::HasSubstr;
using testing_support::Exec;

class Contacts : public testing_support::TempDirTest {
 protected:
  tools::RunSummary RunInWorld(const std::string& world, const std::string& task,
                               const std::string& robot = "moro") {
    tools::RunOptions o;
    o.world = Write("w.world", world);
    o.robot = robot;
    o.max_time = 60;
    return RunIn(o, task);
  }
  // A bundled robot's model file with the protective field turned off, so
  // that the body can touch what the field would stop it before.
  std::string FieldOff(const std::string& robot) {
    std::string text(*BundledRobotText(robot));
    const size_t at = text.find("[PARAMETERS]\n");
    text.insert(at + 13, "field 0\n");
    return Write(robot + "_nofield.ini", text);
  }
};

constexpr const char* kPersonOnPath = "name person_on_path\nstart 0 0 0\nperson p1 red 5 0\n";

// Obstacle avoidance off: the protective field stops the robot before the
// person, on every vehicle; the stop zone never clears, so the run ends in
// the protective stop (RunFieldHeld), touching nothing.
TEST_F(Contacts, APersonStandingOnThePathIsNeverTouched) {
  for (const char* robot : {"moro", "workpartner", "diffdrive"}) {
    tools::RunSummary s = RunInWorld(kPersonOnPath, "speed(0.5)\ngoahead(8)\n", robot);
    ASSERT_TRUE(s.loaded) << s.error;
    EXPECT_FALSE(s.completed) << robot;
    EXPECT_EQ(s.collisions, 0u) << robot;
    EXPECT_TRUE(s.contacts.empty()) << robot;
    EXPECT_THAT(s.why, HasSubstr("protective field")) << robot;
    const std::string text = tools::FormatSummary(s);
    EXPECT_THAT(text, HasSubstr("[RunFieldStop]")) << robot;
    EXPECT_LT(s.final_pose.x, 4.75) << robot;
  }
}

TEST_F(Contacts, APersonStandingOnThePathIsACollisionTheRunFailsOn) {
  for (const char* robot : {"moro", "workpartner", "diffdrive"}) {
    tools::RunOptions o;
    o.world = Write("w.world", kPersonOnPath);
    o.robot = FieldOff(robot);
    o.max_time = 60;
    tools::RunSummary s = RunIn(o, "speed(0.5)\ngoahead(8)\n");
    ASSERT_TRUE(s.loaded) << s.error;
    EXPECT_FALSE(s.completed) << robot;
    EXPECT_EQ(s.collisions, 1u) << robot;
    ASSERT_EQ(s.contacts.size(), 1u) << robot;
    EXPECT_EQ(s.contacts[0].what, "person p1");
    EXPECT_NEAR(s.contacts[0].speed, 0.5, 0.05) << robot;
    EXPECT_THAT(s.why, HasSubstr("collision at t="));
    EXPECT_THAT(s.why, HasSubstr("with person p1 at 0.5"));
    // It stopped at the person: the front never passed x = 4.75.
    EXPECT_LT(s.final_pose.x, 4.75) << robot;
    const std::string text = tools::FormatSummary(s);
    EXPECT_THAT(text, HasSubstr("collisions 1\n"));
    EXPECT_THAT(text, HasSubstr(": person p1, robot at 0.5"));
    EXPECT_THAT(text, HasSubstr("m/s (a collision)\n"));
    EXPECT_THAT(text, HasSubstr("[RunFieldOff]")) << "the summary says the field is off";
  }
}

TEST_F(Contacts, APersonWalkingIntoTheParkedRobotIsListedAndEndsTheRun) {
  const std::string world = "name parked\nstart 0 0 0\ntarget p2 red 0.3 -3 0.25 path 0.5 0.3 3\n";
  tools::RunSummary s = RunInWorld(world, "wait(15)\n");
  ASSERT_TRUE(s.loaded) << s.error;
  EXPECT_EQ(s.collisions, 0u);
  ASSERT_EQ(s.contacts.size(), 1u);
  EXPECT_EQ(s.contacts[0].kind, sim::SimEvent::Kind::Contact);
  EXPECT_EQ(s.contacts[0].what, "person p2");
  EXPECT_EQ(s.contacts[0].speed, 0);
  EXPECT_NEAR(s.contacts[0].t, 4.9, 0.05);
  // The host halted the task on the contact: the wait never ended.
  EXPECT_FALSE(s.completed);
  EXPECT_THAT(s.why, HasSubstr("contact at t=4.9"));
  EXPECT_THAT(s.why, HasSubstr("with person p2 while the robot stood"));
  EXPECT_LT(s.sim_time, 6);
  EXPECT_THAT(tools::FormatSummary(s), HasSubstr(": person p2, robot standing\n"));
}

TEST_F(Contacts, IlmrRunShowsThemInTheSummaryAndTheReport) {
  const std::string world = Write("p.world", kPersonOnPath);
  const std::string task = Write("go.ilmr", "speed(0.5)\ngoahead(8)\n");
  const std::string report = Path("r.json");
  Exec r = testing_support::Sh(std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q --robot " +
                                   FieldOff("moro") + " --world " + world + " --report " + report +
                                   " " + task,
                               30);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("not completed: collision at t="));
  EXPECT_THAT(r.out, HasSubstr("collisions 1\n"));
  EXPECT_THAT(r.out, HasSubstr(": person p1, robot at 0.50 m/s (a collision)"));
  std::ifstream in(report);
  std::stringstream text;
  text << in.rdbuf();
  const auto j = nlohmann::json::parse(text.str());
  EXPECT_EQ(j["collisions"], 1);
  ASSERT_EQ(j["contacts"].size(), 1u);
  EXPECT_EQ(j["contacts"][0]["what"], "person p1");
  EXPECT_EQ(j["contacts"][0]["collision"], true);
  EXPECT_NEAR(j["contacts"][0]["speed_mps"].get<double>(), 0.5, 0.01);
  EXPECT_GT(j["contacts"][0]["t"].get<double>(), 5);
}

TEST_F(Contacts, ARunWithoutContactsReportsAnEmptyList) {
  tools::RunSummary s = RunInWorld("start 0 0 0\nperson p1 red 5 2\n", "speed(0.5)\ngoahead(8)\n");
  ASSERT_TRUE(s.loaded) << s.error;
  EXPECT_TRUE(s.completed) << s.why;
  EXPECT_TRUE(s.contacts.empty());
  tools::RunOptions o;
  o.task = "t.ilmr";
  const auto j = nlohmann::json::parse(tools::FormatReportJson(s, o));
  EXPECT_TRUE(j["contacts"].is_array());
  EXPECT_TRUE(j["contacts"].empty());
}

}  // namespace
