// The seed's tasks end to end (issue 8 item 7): each example of examples/
// runs in ilmr-run's session (RunTask, the code path of the tool) in the
// world its directive names, and the test asserts what the seed describes —
// the outcome and its key figure — not just the exit code. The seed's own
// figures are quoted beside each bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "simulator/trace.h"
#include "tests/common/temp_dir.h"
#include "tools/run/run_session.h"

namespace ilmr::tools {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = 180.0 / 3.141592653589793;

std::string Example(const std::string& name) {
  return std::string(ILMR_SOURCE_DIR) + "/examples/" + name;
}

// `name` in the test process's folder, removed at exit.
fs::path Temp(const std::string& name) {
  static const test::TempDir dir("ilmr-seed-examples");
  return dir.Path() / name;
}

struct ExampleRun {
  RunSummary s;
  std::vector<nlohmann::json> events;      // the VM's trace (--events)
  std::vector<std::vector<double>> trace;  // t,x,y,h,v,curvature,... per tick (--trace)
};

ExampleRun RunExample(const std::string& name, const std::string& path = "",
                      const std::string& world = "", uint64_t seed = 1) {
  RunOptions o;
  o.task = path.empty() ? Example(name) : path;
  if (!world.empty()) o.world = world;
  o.seed = seed;
  o.events_jsonl = Temp(name + ".jsonl").string();
  o.trace_csv = Temp(name + ".csv").string();
  std::ostringstream err;
  ExampleRun r;
  r.s = RunTask(o, err);
  EXPECT_TRUE(r.s.loaded) << err.str();
  std::ifstream ev(o.events_jsonl);
  for (std::string line; std::getline(ev, line);) r.events.push_back(nlohmann::json::parse(line));
  // Every run-time failure and note names its registry id (issue 7, item 9).
  for (const auto& e : r.events) {
    const std::string kind = e.value("event", "");
    if (kind == "runtime_error" || kind == "command_note") {
      EXPECT_TRUE(e.contains("id")) << name << ": emitted without an id: " << e.dump();
    }
  }
  r.trace = sim::ReadTraceRows(o.trace_csv);
  return r;
}

int Started(const ExampleRun& r, const std::string& command) {
  int n = 0;
  for (const auto& e : r.events) {
    if (e.value("event", "") == "command_started" && e.value("subject", "") == command) ++n;
  }
  return n;
}

std::string Why(const ExampleRun& r) {
  std::string out = r.s.why;
  for (const auto& n : r.s.notes) out += "\n  " + n;
  return out;
}

// Test 1 (5.6.1, Table 10): turn(d=90,c=0.6) on MoRo; the seed's maximum
// deviation over 8 trials was 0.08 m.
TEST(SeedExamples, Test1TurnTracksWithinTheSeedsBound) {
  ExampleRun r = RunExample("test1_turn.ilmr");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_LE(r.s.max_deviation, 0.08);
  EXPECT_NEAR(r.s.final_pose.x, 1 / 0.6, 0.15);
  EXPECT_NEAR(r.s.final_pose.y, 1 / 0.6, 0.15);
  EXPECT_NEAR(r.s.final_pose.h * kDeg, 90, 8);
  RecordProperty("max_deviation_m", std::to_string(r.s.max_deviation));
}

// Test 3 (5.6.2, Table 12): followwall(left,1) from 2 m beside the wall;
// the seed reached the desired distance within three metres and then kept
// it within 0.02–0.05 m.
TEST(SeedExamples, Test3FollowwallReachesTheDistanceWithinThreeMetres) {
  ExampleRun r = RunExample("test3_followwall.ilmr");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_EQ(r.s.collisions, 0u);
  ASSERT_FALSE(r.trace.empty());
  double worst = 0;
  for (const auto& row : r.trace) {
    const double x = row[1], y = row[2];
    // The wall is at y = 2: 1 m from it is y = 1.
    if (x > 3.5 && x < 12) worst = std::max(worst, std::abs(y - 1.0));
  }
  EXPECT_LT(worst, 0.1) << "deviation from 1 m after 3 m of driving";
  EXPECT_GT(r.s.final_pose.x, 11);
  RecordProperty("deviation_after_3m_m", std::to_string(worst));
}

// The largest |x − ref_x| and |y − ref_y| of the true pose from the
// controller's reference point while a reference is given (Table 11's
// "maximum deviation on x-axis, y-axis").
std::pair<double, double> AxisDeviation(const ExampleRun& r) {
  double dx = 0, dy = 0;
  for (const auto& row : r.trace) {
    if (row.size() < 8 || std::isnan(row[6]) || std::isnan(row[7])) continue;
    dx = std::max(dx, std::abs(row[1] - row[6]));
    dy = std::max(dy, std::abs(row[2] - row[7]));
  }
  return {dx, dy};
}

// Test 2 (5.6.1, Table 11, Figure 47): turn(left) along the L-corridor:
// along the left wall until the corner shows, then into the corridor north.
// The seed's maximum deviations over 4 trials: 0.04 m on x, 0.01 m on y.
TEST(SeedExamples, Test2TurnLeftTakesTheCornerWithinTheSeedsDeviation) {
  ExampleRun r = RunExample("test2_turnleft.ilmr");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_EQ(r.s.collisions, 0u);
  EXPECT_EQ(r.s.commands_failed, 0u);
  // In the corridor north (x 7…9), heading north.
  EXPECT_NEAR(r.s.final_pose.x, 8.0, 0.35);
  EXPECT_GT(r.s.final_pose.y, 0.7);
  EXPECT_NEAR(r.s.final_pose.h * kDeg, 90, 5);
  // It kept along the corridor until the corner: the turn began past x = 5.
  double turn_from = 0;
  for (const auto& row : r.trace) {
    if (std::abs(row[3]) > 10) {
      turn_from = row[1];
      break;
    }
  }
  EXPECT_GT(turn_from, 5.0);
  const auto [dx, dy] = AxisDeviation(r);
  EXPECT_LE(dx, 0.08) << "x-axis (seed 0.04 m)";
  EXPECT_LE(dy, 0.08) << "y-axis (seed 0.01 m)";
  EXPECT_LE(r.s.max_deviation, 0.08);
  RecordProperty("max_deviation_x_m", std::to_string(dx));
  RecordProperty("max_deviation_y_m", std::to_string(dy));
}

// Test 4 (5.6.3, Figure 50): goahead(5) with a 0.5 m box 2.75–3.25 m ahead:
// obstacle avoidance drives around it and the movement ends at its goal.
// The seed gives no figure ("tested successfully with MoRo several times").
TEST(SeedExamples, Test4DrivesAroundTheBoxToTheGoal) {
  ExampleRun r = RunExample("test4_obsavoid.ilmr");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_EQ(r.s.collisions, 0u);
  EXPECT_EQ(r.s.commands_failed, 0u);
  EXPECT_NEAR(r.s.final_pose.x, 5.0, 0.15);
  EXPECT_NEAR(r.s.final_pose.y, 0.0, 0.15);
  bool around = false;
  for (const auto& n : r.s.notes) around |= n.find("drives around") != std::string::npos;
  EXPECT_TRUE(around) << Why(r);
  // Beside the box the robot's side cleared it (box half 0.25 m, MoRo half
  // width 0.3 m): the largest sideways offset of the true pose while it
  // passed x = 2.75…3.25.
  double beside = 0;
  for (const auto& row : r.trace) {
    if (row[1] > 2.75 && row[1] < 3.25) beside = std::max(beside, std::abs(row[2]));
  }
  EXPECT_GT(beside, 0.25 + 0.3);
  EXPECT_LT(beside, 1.5);
  RecordProperty("offset_beside_box_m", std::to_string(beside));
}

// Test 7 (5.6.6, Figures 58–59): the way out of the laboratory given with
// abstract parameters, in the `lab` world (tables on the robot's left at the
// start, the door in the north wall at x 2.41…3.59). The seed: "the task
// execution was successful" and the path was learnt (path_1).
TEST(SeedExamples, Figure58FindsTheWayOutOfTheLabWithAbstractParameters) {
  ExampleRun r = RunExample("fig58_abstract_task.ilmr");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_EQ(r.s.collisions, 0u);
  EXPECT_EQ(r.s.commands_failed, 0u);
  EXPECT_EQ(Started(r, "turn"), 5);
  EXPECT_EQ(Started(r, "gotoxy"), 1);
  EXPECT_EQ(Started(r, "followwall"), 1);
  EXPECT_EQ(Started(r, "goahead"), 1);
  int broken = 0;
  for (const auto& e : r.events)
    broken += e.value("event", "") == "break" && e.value("subject", "") == "followwall";
  EXPECT_EQ(broken, 1);
  ASSERT_FALSE(r.trace.empty());
  // The first turn(left) kept along the tables (x 0…5) and turned past
  // their end.
  double turn_from = 0;
  for (const auto& row : r.trace) {
    if (std::abs(row[3]) > 10) {
      turn_from = row[1];
      break;
    }
  }
  EXPECT_GT(turn_from, 5.0);
  // Out through the door: where the robot crossed the north wall (y = 6).
  double door_x = -1;
  for (size_t i = 1; i < r.trace.size(); ++i) {
    if (r.trace[i - 1][2] < 6 && r.trace[i][2] >= 6) {
      door_x = r.trace[i][1];
      break;
    }
  }
  EXPECT_GT(door_x, 2.41 + 0.3);
  EXPECT_LT(door_x, 3.59 - 0.3);
  // Round the lab's south-west corner: in the hall south of the lab,
  // heading east, 1 m on.
  EXPECT_GT(r.s.final_pose.x, 0.0);
  EXPECT_LT(r.s.final_pose.x, 2.0);
  EXPECT_LT(r.s.final_pose.y, -0.5);
  EXPECT_GT(r.s.final_pose.y, -2.3);
  EXPECT_NEAR(r.s.final_pose.h * kDeg, 0, 10);
  // path_1 is closed at the end (its record(close) after the last movement).
  uint64_t closed = 0, last_end = 0;
  for (const auto& e : r.events) {
    if (e.value("event", "") == "command_ended") {
      if (e.value("subject", "") == "record") closed = e.value("tick", uint64_t{0});
      if (e.value("subject", "") == "goahead") last_end = e.value("tick", uint64_t{0});
    }
  }
  EXPECT_GE(closed, last_end);
  EXPECT_GT(r.s.distance, 25.0);
  RecordProperty("distance_m", std::to_string(r.s.distance));
  RecordProperty("door_crossing_x_m", std::to_string(door_x));
}

// 5.6.7 on the diffdrive robot: a box found by the scanner's shapes, taken
// onto the robot (it leaves the world) and carried to the charger, where the
// robot docks (Go_Charger) and charges.
TEST(SeedExamples, TakeBoxCarriesTheBoxAndDocks) {
  ExampleRun r = RunExample("take_box.ilmr");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_EQ(r.s.collisions, 0u);
  EXPECT_EQ(r.s.boxes_carried, 1u);
  EXPECT_TRUE(r.s.boxes.empty());
  EXPECT_EQ(Started(r, "manipulate"), 1);
  bool charging = false;
  for (const auto& e : r.s.sim_events) charging |= e.kind == sim::SimEvent::Kind::Charging;
  EXPECT_TRUE(charging);
  // Docked square to the charger's face at (9.7, 2.5): the front (0.225 m
  // ahead of the axle) 0.1 m from it, facing it.
  EXPECT_NEAR(r.s.final_pose.x, 9.7 - 0.225 - 0.1, 0.1);
  EXPECT_NEAR(r.s.final_pose.y, 2.5, 0.1);
  EXPECT_NEAR(r.s.final_pose.h * kDeg, 0, 10);
}

// The distance of (x, y) from a polyline.
double FromPolyline(const std::vector<std::pair<double, double>>& pts, double x, double y) {
  double best = 1e9;
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    const auto [ax, ay] = pts[i];
    const auto [bx, by] = pts[i + 1];
    const double dx = bx - ax, dy = by - ay;
    const double u = std::clamp(((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
    best = std::min(best, std::hypot(x - ax - u * dx, y - ay - u * dy));
  }
  return best;
}

// Separate visits of the true pose within `r` of (x, y) after time `after`.
int Visits(const ExampleRun& r, double x, double y, double radius, double after = 0) {
  int n = 0;
  bool in = false;
  for (const auto& row : r.trace) {
    if (row[0] < after) continue;
    const bool now = std::hypot(row[1] - x, row[2] - y) < radius;
    n += now && !in;
    in = now;
  }
  return n;
}

// Test 6 (5.6.5, Figures 56–57): Workpartner drives the taught path forwards
// and backwards twice, with the reverse turns TURN1 and TURN2 between; after
// each reverse turn followpath joins the path from beside it. The seed gives
// no deviation figure ("the performance in this test was good").
TEST(SeedExamples, Figure56DrivesTheTaughtPathForwardsAndBackwardsTwice) {
  ExampleRun r = RunExample("fig56_loop_test.ilmr");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_EQ(r.s.collisions, 0u);
  EXPECT_EQ(r.s.commands_failed, 0u);
  EXPECT_EQ(Started(r, "followpath"), 4);
  EXPECT_EQ(Started(r, "turn"), 4);
  // The path (createpath(PATH, 0,0, 8,0, 16,2)): both ends reached twice.
  EXPECT_EQ(Visits(r, 16, 2, 0.3), 2);
  EXPECT_EQ(Visits(r, 0, 0, 0.3, 20), 2);
  EXPECT_GT(r.s.distance, 4 * 16.1);
  // While the reference is on the taught path (not on a join or a turn),
  // the robot keeps to it.
  const std::vector<std::pair<double, double>> path{{0, 0}, {8, 0}, {16, 2}};
  double worst = 0;
  int on_path = 0;
  for (const auto& row : r.trace) {
    if (std::isnan(row[6]) || FromPolyline(path, row[6], row[7]) > 0.02) continue;
    ++on_path;
    worst = std::max(worst, row[9]);
  }
  EXPECT_GT(on_path, 2000);  // ticks of 0.01 s: most of the 4 × 16 m at 0.4 m/s
  EXPECT_LT(worst, 0.1);
  RecordProperty("deviation_on_path_m", std::to_string(worst));
}

// Figure 27 (4.3): along the corridor in the middle, a clap at each of the
// first five doors on the left (left1…left5, 6 m apart from x = 5), a shake
// past 10 m, at the fifth door followwall and the loop end and the robot
// drives into that door (left5, centre (29, 1)) and bows.
TEST(SeedExamples, Figure27ClapsAtFiveDoorsAndGoesIntoTheFifth) {
  ExampleRun r = RunExample("fig27_concurrent_doors.ilmr");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_EQ(r.s.collisions, 0u);
  EXPECT_EQ(r.s.commands_failed, 0u);
  int claps = 0, shakes = 0, bows = 0;
  for (const auto& e : r.events) {
    if (e.value("event", "") != "block_started") continue;
    const std::string subject = e.value("subject", "");
    claps += subject == "clap";
    shakes += subject == "shake";
    bows += subject == "bow";
  }
  EXPECT_EQ(claps, 5);
  EXPECT_EQ(shakes, 1);
  EXPECT_EQ(bows, 1);
  // In the fifth door (x 28.5…29.5 on y = 1), heading through it.
  EXPECT_NEAR(r.s.final_pose.x, 29.0, 0.15);
  EXPECT_GT(r.s.final_pose.y, 1.0);
  EXPECT_LT(r.s.final_pose.y, 2.5);
  EXPECT_NEAR(r.s.final_pose.h * kDeg, 90, 10);
}

// Crossings of the vertical line x = `x` within y0…y1: +1 eastwards, −1
// westwards, in the order the robot made them.
std::vector<int> Crossings(const ExampleRun& r, double x, double y0, double y1) {
  std::vector<int> out;
  for (size_t i = 1; i < r.trace.size(); ++i) {
    const auto& a = r.trace[i - 1];
    const auto& b = r.trace[i];
    if ((a[1] < x) == (b[1] < x) || b[2] < y0 || b[2] > y1) continue;
    out.push_back(b[1] > a[1] ? 1 : -1);
  }
  return out;
}

// Figure 20 (4.1): bring two boxes from another room, watching the battery,
// in the boxroom world with the four departures the example names (the
// recording starts in the box room's door; the reverse turn out of it is
// d=90, c=0.6; Break(Followwall) at the lab door). Each round: out of the
// lab door, right along the corridor, in at the box room's door, a box
// taken, backwards along the recorded path to that door, reversed out into
// the corridor facing back, along it to the lab door (`Door == MyDoor`),
// into the lab and turned round. The battery watch never fires. Seeds 1–3:
// the blind reverse turn leaves the jambs 0.02–0.14 m (the example's
// comment), so a run that completes on one seed only would not say much.
TEST(SeedExamples, Figure20BringsTwoBoxesAndWatchesTheBattery) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    ExampleRun r = RunExample("fig20_bring_two_boxes.ilmr", "", "", seed);
    ASSERT_TRUE(r.s.completed) << "seed " << seed << ": " << Why(r);
    EXPECT_EQ(r.s.collisions, 0u);
    EXPECT_EQ(r.s.commands_failed, 0u);
    EXPECT_EQ(r.s.boxes_carried, 2u) << "seed " << seed;
    EXPECT_TRUE(r.s.boxes.empty()) << "seed " << seed;
    EXPECT_EQ(Started(r, "manipulate"), 2);
    EXPECT_EQ(Started(r, "followpath"), 2);
    double turns = -1;
    for (const auto& e : r.events) {
      if (e.value("event", "") == "variable_written" && e.value("subject", "") == "turns")
        turns = e.value("value", -1.0);
    }
    EXPECT_EQ(turns, 2);
    // The battery watch (`If(Battery <lowbattery)`) never fired.
    EXPECT_EQ(r.s.unfired_guards.size(), 1u);
    // Twice into the box room and out again (x = 2.4, the door y −8.6…−7.4),
    // and twice out of the lab and back in (x = 0, y −0.6…0.6).
    EXPECT_EQ(Crossings(r, 2.4, -8.6, -7.4), (std::vector<int>{1, -1, 1, -1})) << "seed " << seed;
    EXPECT_EQ(Crossings(r, 0, -0.6, 0.6), (std::vector<int>{1, -1, 1, -1})) << "seed " << seed;
    // In the lab at the end, turned round by the reverse Turn(d=180,c=1).
    EXPECT_LT(r.s.final_pose.x, -0.5);
    EXPECT_GT(r.s.final_pose.x, -5.5);
    EXPECT_LT(std::abs(r.s.final_pose.y), 2.5);
    EXPECT_GT(r.s.distance, 80.0);
    if (seed == 1) RecordProperty("distance_m", std::to_string(r.s.distance));
  }
}

// Figure 20's blind reverse turn out of the box room's door swept the
// robot's front corner into the north jamb at 0.30 m/s on seeds 12 and 42
// (the scanner faced into the room; the field only looked at the newest
// scan). The field now remembers the jambs it saw on the way in and allows
// for the steering turning on while it stops (hal/protective_field.h,
// EchoMemory): the robot stops short; whatever follows, nothing is touched.
TEST(SeedExamples, Figure20sReverseTurnOutOfTheDoorTouchesNoJamb) {
  for (uint64_t seed : {12, 42}) {
    ExampleRun r = RunExample("fig20_bring_two_boxes.ilmr", "", "", seed);
    EXPECT_EQ(r.s.collisions, 0u) << "seed " << seed << ": " << Why(r);
    EXPECT_TRUE(r.s.contacts.empty()) << "seed " << seed;
  }
}

// Figure 27 and the while example of 4.5.5 as written in grammar/examples/valid/
// (issue 7, item 3; their scripted-double golden traces are
// tests/vm/golden/fig27_as_written.trace and while_4_5_5.trace) in the
// simulator's corridor (doors on the left at x = 5, 11, 17, 23, 29, 35): five
// doors counted, followwall ended at the fifth, the robot into that door.
std::string AsWritten(const std::string& file) {
  return std::string(ILMR_SOURCE_DIR) + "/grammar/examples/valid/" + file;
}

int Count(const ExampleRun& r, const std::string& event, const std::string& subject) {
  int n = 0;
  for (const auto& e : r.events)
    n += e.value("event", "") == event && e.value("subject", "") == subject;
  return n;
}

void ExpectInTheFifthDoor(const ExampleRun& r) {
  EXPECT_NEAR(r.s.final_pose.x, 29.0, 0.15);
  EXPECT_GT(r.s.final_pose.y, 1.0);
  EXPECT_LT(r.s.final_pose.y, 2.5);
  EXPECT_NEAR(r.s.final_pose.h * kDeg, 90, 10);
}

// Both start a new sensor(scanner,door,left) each iteration right after the
// previous one found a door, with the robot still beside it: the door-search
// rule (docs/LANGUAGE.md, "Doors") keeps that statement from reporting the
// same door again until the robot has been away from it (between e9bd693
// and that rule Figure 27 counted five doors at x = 5).
TEST(SeedExamples, Figure27AsWrittenRunsToItsEndInTheCorridor) {
  ExampleRun r =
      RunExample("fig27_as_written", AsWritten("fig27_concurrent_doors.ilmr"), "corridor");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_FALSE(r.s.stalled);
  EXPECT_EQ(r.s.collisions, 0u);
  EXPECT_EQ(r.s.commands_failed, 0u);
  EXPECT_EQ(Count(r, "block_started", "clap"), 5);
  EXPECT_EQ(Count(r, "block_started", "shake"), 1);
  EXPECT_EQ(Count(r, "block_started", "bow"), 1);
  EXPECT_EQ(Count(r, "break", "followwall"), 1);
  EXPECT_EQ(Count(r, "break", "loop"), 1);
  // `if(doors == 5)` is dropped in iterations 1-4 and fires in the fifth: the
  // summary does not call it a guard that never fired; the battery watch is one.
  EXPECT_EQ(r.s.unfired_guards.size(), 1u);
  ExpectInTheFifthDoor(r);
}

TEST(SeedExamples, While455AsWrittenCountsFiveDoorsInTheCorridor) {
  ExampleRun r = RunExample("while_4_5_5", AsWritten("cmd_while.ilmr"), "corridor");
  ASSERT_TRUE(r.s.completed) << Why(r);
  EXPECT_EQ(r.s.collisions, 0u);
  EXPECT_EQ(r.s.commands_failed, 0u);
  EXPECT_EQ(Count(r, "guard_fired", "if"), 5);  // cnt = cnt + 1 at each door
  EXPECT_EQ(Count(r, "command_started", "sensor"), 5);
  EXPECT_EQ(Count(r, "break", "followwall"), 1);  // after wait(loop)
  EXPECT_TRUE(r.s.unfired_guards.empty());
  ExpectInTheFifthDoor(r);
}

}  // namespace
}  // namespace ilmr::tools
