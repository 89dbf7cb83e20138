// Robot models fail closed, through ilmr-run and ilmrc (issue 27 item 4;
// BAD-INPUTS M-04, M-05, M-07, M-10): a bad or misspelt limit of
// Workpartner's file degrades the model — the run goes at most 0.2 m/s and
// its summary and report say why, at which line — a bad geometry or a
// device with min above max refuses it (exit 2, file:line:col), and an
// actuator the model lacks is a static error.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "model/robot_model.h"
#include "tests/reliability/run_fixture.h"
#include "tools/run/run_session.h"

namespace ilmr {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing_support::Exec;

std::string Ilmrc() {
  return std::string(ILMR_BINARY_DIR) + "/tools/ilmrc ";
}
std::string IlmrRun() {
  return std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q ";
}

class ModelFailsClosed : public testing_support::TempDirTest {
 protected:
  // Workpartner's bundled file with `from` (a regex) replaced by `to`.
  std::string Workpartner(const std::string& name, const std::string& from, const std::string& to) {
    const std::string text(*BundledRobotText("workpartner"));
    const std::string changed = std::regex_replace(text, std::regex(from), to);
    EXPECT_NE(changed, text) << from;
    return Write(name, changed);
  }
  // The line (1-based) of `file` that starts with `key`, as a model
  // diagnostic names it: the tests do not hard-code where a row of
  // Workpartner's file happens to be.
  static int LineOf(const std::string& file, const std::string& key) {
    std::ifstream in(file);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.rfind(key, 0) == 0) return n;
    }
    ADD_FAILURE() << "no line starting with `" << key << "` in " << file;
    return 0;
  }
  // The largest true speed of a run's --trace (its `v` column).
  double MaxSpeed(const std::string& csv) const {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    size_t col = 0;
    {
      std::stringstream h(line);
      size_t i = 0;
      for (std::string c; std::getline(h, c, ','); ++i) col = c == "v" ? i : col;
    }
    double most = 0;
    while (std::getline(in, line)) {
      std::stringstream ls(line);
      size_t i = 0;
      for (std::string c; std::getline(ls, c, ','); ++i) {
        if (i == col && !c.empty()) most = std::max(most, std::stod(c));
      }
    }
    return most;
  }
  std::string errors_;
};

// `max_speed -0.6` used to drive at Workpartner's typical speed; now the
// model is degraded: the run completes at most 0.2 m/s, and the summary and
// the report say so with the line, key and id.
TEST_F(ModelFailsClosed, ANegativeMaxSpeedDegradesTheModelAndTheRunSaysWhy) {
  tools::RunOptions o;
  o.robot = Workpartner("wp.ini", "max_speed           0.6", "max_speed -0.6");
  o.max_time = 60;
  o.trace_csv = Path("trace.csv");
  tools::RunSummary s = RunIn(o, "goahead(2)\n", &errors_);
  ASSERT_TRUE(s.loaded) << s.error << errors_;
  EXPECT_TRUE(s.completed) << s.why;
  const int at = LineOf(o.robot, "max_speed");
  EXPECT_THAT(errors_,
              HasSubstr(fmt::format("wp.ini:{}:11: warning: parameter `max_speed` = -0.6", at)));
  EXPECT_TRUE(s.model_degraded);
  EXPECT_LE(MaxSpeed(o.trace_csv), 0.2 + 1e-9);
  const std::string summary = tools::FormatSummary(s);
  EXPECT_EQ(summary.rfind("completed (robot model degraded)\n", 0), 0u) << summary;
  EXPECT_THAT(summary, HasSubstr("robot model " + o.robot + " is degraded: 1 problem"));
  EXPECT_THAT(summary, HasSubstr(fmt::format("line {}:11: parameter `max_speed` = -0.6", at)));
  auto j = nlohmann::json::parse(tools::FormatReportJson(s, o));
  EXPECT_EQ(j["robot"], "workpartner");
  EXPECT_EQ(j["model"]["file"], o.robot);
  EXPECT_EQ(j["model"]["degraded"], true);
  ASSERT_EQ(j["model"]["reasons"].size(), 1u);
  EXPECT_EQ(j["model"]["reasons"][0]["line"], at);
  EXPECT_EQ(j["model"]["reasons"][0]["key"], "max_speed");
  EXPECT_EQ(j["model"]["reasons"][0]["id"], "ModelValueOutOfRange");
  EXPECT_THAT(j["model"]["reasons"][0]["message"].get<std::string>(), HasSubstr("assuming 0.2"));
  // The fields the report had stay as they were.
  for (const char* key : {"completed", "why", "task", "world", "collisions", "notes"})
    EXPECT_TRUE(j.contains(key)) << key;
}

// A bundled robot is not degraded, and the report says that too.
TEST_F(ModelFailsClosed, ABundledModelIsNotDegraded) {
  tools::RunOptions o;
  o.robot = "workpartner";
  o.max_time = 10;
  tools::RunSummary s = RunIn(o, "speed(0.5)\ngoahead(1)\n", &errors_);
  ASSERT_TRUE(s.loaded) << errors_;
  EXPECT_FALSE(s.model_degraded);
  EXPECT_THAT(tools::FormatSummary(s), Not(HasSubstr("degraded")));
  auto j = nlohmann::json::parse(tools::FormatReportJson(s, o));
  EXPECT_EQ(j["model"]["file"], "model/models/workpartner.ini");
  EXPECT_EQ(j["model"]["degraded"], false);
  EXPECT_TRUE(j["model"]["reasons"].empty());
}

// `max_sped 0.3` used to leave speed(0.7) at 0.70 m/s; now the typo counts
// as a missing max_speed: its conservative 0.2, and speed(0.7) is refused
// statically, naming the model's file.
TEST_F(ModelFailsClosed, AMisspeltMaxSpeedCanOnlyMakeTheRobotSlower) {
  tools::RunOptions o;
  o.robot = Workpartner("wp.ini", "max_speed           0.6", "max_sped 0.3");
  tools::RunSummary s = RunIn(o, "speed(0.7)\ngoahead(2)\n", &errors_);
  EXPECT_FALSE(s.loaded);
  EXPECT_THAT(errors_, HasSubstr("did you mean `max_speed`?"));
  EXPECT_THAT(errors_, HasSubstr("speed 0.7 m/s is beyond the maximum ±0.2 m/s of workpartner (" +
                                 o.robot + ") [CheckSpeedAboveMax]"));
}

// M-04 through the binaries: a zero wheelbase refuses the model, exit 2,
// at its file:line:col; nothing runs.
TEST_F(ModelFailsClosed, AZeroWheelbaseIsRefusedByIlmrRunAndIlmrc) {
  const std::string ini = Workpartner("wp.ini", "\\[END\\]", "wheelbase 0\n[END]");
  const std::string task = Write("t.ilmr", "goahead(1)\n");
  for (const std::string& cmd :
       {IlmrRun() + "--robot " + ini + " " + task, Ilmrc() + "check --robot " + ini + " " + task}) {
    Exec r = testing_support::Sh(cmd, 30);
    EXPECT_EQ(r.code, 2) << cmd << "\n" << r.out;
    EXPECT_THAT(r.out,
                HasSubstr(fmt::format("wp.ini:{}:11: error: parameter `wheelbase` = 0 is outside "
                                      "0.01…100; no value of `wheelbase` is safe to assume, so the "
                                      "robot model is refused [ModelRefused]",
                                      LineOf(ini, "wheelbase"))));
  }
}

// M-10: a device with min above max refuses the model at check time
// (`brake 13 1 0` is no longer swapped); an actuator the task uses but the
// model lacks is a static error.
TEST_F(ModelFailsClosed, ActuatorRangeAndAbsentActuatorAreStaticErrors) {
  const std::string ini = Workpartner("wp.ini", "\nnavi ", "\nbrake 13 1 0 1 actuator\nnavi ");
  const std::string task = Write("t.ilmr", "actuator(leg1,90)\n");
  Exec c = testing_support::Sh(Ilmrc() + "check --robot " + ini + " " + task, 30);
  EXPECT_EQ(c.code, 2) << c.out;
  EXPECT_THAT(c.out,
              HasSubstr(fmt::format("wp.ini:{}:1: error: device `brake` has min 1 above max 0",
                                    LineOf(ini, "brake"))));
  EXPECT_THAT(c.out, HasSubstr("[ModelDeviceRange]"));
  const std::string absent = Write("absent.ilmr", "// robot: workpartner\nactuator(brake,on)\n");
  Exec a = testing_support::Sh(Ilmrc() + "check " + absent, 30);
  EXPECT_EQ(a.code, 1) << a.out;
  EXPECT_THAT(a.out, HasSubstr("absent.ilmr:2:10: error: the robot model defines no sensor or "
                               "actuator `brake`"));
  Exec r = testing_support::Sh(IlmrRun() + absent, 30);
  EXPECT_EQ(r.code, 2) << r.out;
}

// ilmrc check names each degradation with file:line:col and its id.
TEST_F(ModelFailsClosed, IlmrcCheckWarnsOfEveryDegradationAtItsLine) {
  // `body_roll_min 5` above `body_roll_max 0`: one point, not ±30°.
  const std::string ini =
      Workpartner("wp.ini", "body_roll_min       -30([^\n]*)\nbody_roll_max       30",
                  "body_roll_min 5$1\nbody_roll_max 0");
  const std::string task = Write("t.ilmr", "goahead(1)\n");
  Exec c = testing_support::Sh(Ilmrc() + "check --robot " + ini + " " + task, 30);
  EXPECT_EQ(c.code, 0) << c.out;
  EXPECT_THAT(c.out, HasSubstr(fmt::format("wp.ini:{}:1: warning: parameter `body_roll_min` = 5 "
                                           "is outside -90…0; assuming 0 for both",
                                           LineOf(ini, "body_roll_min"))));
  EXPECT_THAT(c.out, HasSubstr("[ModelValueOutOfRange]"));
}

}  // namespace
}  // namespace ilmr
