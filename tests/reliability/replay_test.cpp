// Record and replay (issue 10 deliverable 5): a recorded run replays bit
// for bit — the trace and the events of the replay are byte-for-byte the
// original run's — from the record alone (its inputs are copied in, so the
// original files may change or vanish), and a replay that differs says
// where it first differs. Through the library (tools::RecordTask,
// ReplayTask) and the real `ilmr-run --record / --replay`.
#include "tools/run/replay.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "simulator/faults.h"
#include "tests/reliability/run_fixture.h"

namespace ilmr::tools {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class Replay : public testing_support::TempDirTest {
 protected:
  static std::string Slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // A run that exercises every recorded input: a task file that uses a
  // user skill, a robot model file, a world file, a seed and two faults.
  RunOptions Original() {
    fs::create_directories(dir_ / "skills");
    Write("skills/hop.ilmr", "Hop(d):\ng = goahead(d)\nwait(g)\n");
    RunOptions o;
    o.task = Write("task.ilmr", "obsavoid(on)\nspeed(0.4)\nHop(3)\nt = turn(left)\nwait(t)\n");
    o.robot = Write("slow.ini", "[ROBOT]\nname slow\n[PARAMETERS]\nmax_speed 0.5\n[END]\n");
    o.world = Write("room.world",
                    "name room\nstart 0 0 0\nbox 6 0.5 0.5 0.5\n"
                    "wall -2 -4 12 -4 12 4 -2 4 -2 -4\n");
    o.skill_dirs = {Path("skills")};
    o.seed = 99;
    o.max_time = 60;
    for (const char* f : {"scanner-nan@1:until=2", "wheel-slip@0:1.02"})
      o.faults.push_back(*sim::ParseFault(f));
    o.trace_csv = Path("original.csv");
    o.events_jsonl = Path("original.jsonl");
    return o;
  }
};

TEST_F(Replay, AReplayIsBitForBitTheRecordedRunEvenWhenTheInputsAreGone) {
  std::ostringstream err;
  RunOptions o = Original();
  RunSummary s = RecordTask(o, Path("run.ilmrlog"), err);
  ASSERT_TRUE(s.loaded) << err.str() << s.error;
  ASSERT_TRUE(s.output_error.empty()) << s.output_error;
  // The inputs change after the recording: the replay does not read them.
  Write("task.ilmr", "speed(0.1)\n");
  fs::remove(Path("slow.ini"));
  fs::remove_all(dir_ / "skills");
  RunOptions out;
  out.trace_csv = Path("replay.csv");
  out.events_jsonl = Path("replay.jsonl");
  ReplayResult r = ReplayTask(Path("run.ilmrlog"), out, err);
  ASSERT_TRUE(r.ok) << r.error << err.str();
  EXPECT_TRUE(r.identical) << r.difference;
  EXPECT_GT(r.trace_rows, 1000u);
  EXPECT_GT(r.events, 10u);
  // Byte for byte: the trace (the events compare with their file paths cut
  // to the base name, as `identical` says).
  EXPECT_EQ(Slurp(Path("replay.csv")), Slurp(Path("original.csv")));
  EXPECT_EQ(r.summary.completed, s.completed);
  EXPECT_EQ(r.summary.final_pose.x, s.final_pose.x);
  EXPECT_EQ(r.summary.final_pose.y, s.final_pose.y);
  EXPECT_EQ(r.summary.distance, s.distance);
  EXPECT_EQ(r.options.seed, 99u);
  EXPECT_EQ(r.options.faults.size(), 2u);
}

TEST_F(Replay, AReplayThatDiffersSaysWhereFirst) {
  std::ostringstream err;
  RunOptions o = Original();
  o.faults.clear();
  ASSERT_TRUE(RecordTask(o, Path("run.ilmrlog"), err).loaded) << err.str();
  auto rec = nlohmann::json::parse(Slurp(Path("run.ilmrlog")));
  // Another seed: the odometry noise differs from the first ticks.
  rec["inputs"]["seed"] = 100;
  Write("seed.ilmrlog", rec.dump());
  ReplayResult a = ReplayTask(Path("seed.ilmrlog"), {}, err);
  ASSERT_TRUE(a.ok) << a.error;
  EXPECT_FALSE(a.identical);
  EXPECT_THAT(a.difference, HasSubstr("trace line "));
  EXPECT_THAT(a.difference, HasSubstr("differs"));
  // One recorded row changed: that row is named.
  rec = nlohmann::json::parse(Slurp(Path("run.ilmrlog")));
  rec["check"]["trace"][500] = "0000000000000000";
  Write("row.ilmrlog", rec.dump());
  ReplayResult b = ReplayTask(Path("row.ilmrlog"), {}, err);
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_FALSE(b.identical);
  EXPECT_THAT(b.difference, HasSubstr("trace line 501 "));
  // A check of the wrong shape or a hash of the wrong type differs, and is
  // said; reading it unchecked threw (nlohmann's type_error) and ended the
  // process.
  rec = nlohmann::json::parse(Slurp(Path("run.ilmrlog")));
  rec["check"]["trace"][3] = 7;
  Write("type.ilmrlog", rec.dump());
  ReplayResult t = ReplayTask(Path("type.ilmrlog"), {}, err);
  ASSERT_TRUE(t.ok) << t.error;
  EXPECT_THAT(t.difference, HasSubstr("trace line 4 "));
  rec["check"]["trace"] = 5;
  Write("shape.ilmrlog", rec.dump());
  ReplayResult sh = ReplayTask(Path("shape.ilmrlog"), {}, err);
  ASSERT_TRUE(sh.ok) << sh.error;
  EXPECT_THAT(sh.difference, HasSubstr("not a list of hashes"));
  // A fault that was not recorded: the events differ too.
  rec = nlohmann::json::parse(Slurp(Path("run.ilmrlog")));
  rec["inputs"]["faults"] = {"drive-stuck@2"};
  Write("fault.ilmrlog", rec.dump());
  ReplayResult c = ReplayTask(Path("fault.ilmrlog"), {}, err);
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_FALSE(c.identical);
}

TEST_F(Replay, BadRecordsAreRefused) {
  std::ostringstream err;
  for (const std::string& text :
       {std::string("not json"), std::string("{}"),
        std::string(R"({"format":"ilmr-run-record","version":99})"),
        // Fields of another type (read unchecked, they threw and ended ilmr-run).
        std::string(R"({"format":3})"), std::string(R"({"format":["ilmr-run-record"]})"),
        std::string(R"({"format":"ilmr-run-record","version":"1"})"),
        std::string(R"({"format":"ilmr-run-record","version":1.5})"),
        std::string(R"({"format":"ilmr-run-record","version":1,"inputs":{"task":{}}})"),
        std::string(R"({"format":"ilmr-run-record","version":1,"inputs":{"task":{"path":"t.ilmr",)"
                    R"("bytes":"7"},"robot":{"name":"moro"},"world":{"name":"open"},"skills":[],)"
                    R"("seed":1,"max_time":10,"faults":[]}})")}) {
    ReplayResult r = ReplayTask(Write("bad.ilmrlog", text), {}, err);
    EXPECT_FALSE(r.ok) << text;
    EXPECT_FALSE(r.error.empty()) << text;
  }
  EXPECT_FALSE(ReplayTask(Path("missing.ilmrlog"), {}, err).ok);
}

// A record field of the wrong type is refused naming the field and what
// it holds, never with nlohmann-json's exception text (until 2026-12-25:
// "malformed record: [json.exception.type_error.302] type must be number,
// but is string").
TEST_F(Replay, AFieldOfTheWrongTypeIsNamed) {
  std::ostringstream err;
  RunOptions o = Original();
  o.faults.clear();
  ASSERT_TRUE(RecordTask(o, Path("run.ilmrlog"), err).loaded) << err.str();
  const auto good = nlohmann::json::parse(Slurp(Path("run.ilmrlog")));
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string said;
  };
  const std::vector<Case> cases = {
      {[](auto& j) { j["inputs"]["seed"] = "99"; },
       "`inputs.seed` is the string \"99\", not a whole number >= 0"},
      {[](auto& j) { j["inputs"]["seed"] = -1; }, "`inputs.seed` is the number -1, not a whole"},
      {[](auto& j) { j["inputs"]["max_time"] = "60"; },
       "`inputs.max_time` is the string \"60\", not a number"},
      {[](auto& j) { j["inputs"]["faults"] = {7}; },
       "`inputs.faults[0]` is the number 7, not a string"},
      {[](auto& j) { j["inputs"]["faults"] = "drive-stuck@1"; },
       "`inputs.faults` is the string \"drive-stuck@1\", not a list"},
      {[](auto& j) { j["inputs"]["skills"][0]["files"] = nlohmann::json::object(); },
       "`inputs.skills[0].files` is an object, not a list"},
      {[](auto& j) { j["inputs"]["task"]["path"] = 3; },
       "`inputs.task.path` is the number 3, not a string"},
      {[](auto& j) { j["inputs"]["robot"] = 3; }, "`inputs.robot` is the number 3, not a file"},
      {[](auto& j) { j["inputs"].erase("seed"); }, "`inputs.seed` is missing"},
  };
  for (const Case& c : cases) {
    auto rec = good;
    c.edit(rec);
    ReplayResult r = ReplayTask(Write("bad.ilmrlog", rec.dump()), {}, err);
    EXPECT_FALSE(r.ok) << c.said;
    EXPECT_THAT(r.error, HasSubstr(c.said));
    EXPECT_THAT(r.error, ::testing::Not(HasSubstr("json.exception")));
  }
}

// Replayed events, notes and the report name the task's own path (as
// recorded), not the replay's private folder (until 2026-12-25 they named
// /tmp/ilmr-replay-XXXXXX/task/task.ilmr).
TEST_F(Replay, ReplayedEventsNameTheTasksOwnPath) {
  std::ostringstream err;
  RunOptions o = Original();
  ASSERT_TRUE(RecordTask(o, Path("run.ilmrlog"), err).loaded) << err.str();
  RunOptions out;
  out.events_jsonl = Path("replay.jsonl");
  ReplayResult r = ReplayTask(Path("run.ilmrlog"), out, err);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.identical) << r.difference;
  const std::string events = Slurp(Path("replay.jsonl"));
  EXPECT_THAT(events, HasSubstr("\"file\":\"" + o.task + "\""));
  EXPECT_THAT(events, HasSubstr("\"file\":\"" + Path("skills/hop.ilmr") + "\""));
  EXPECT_THAT(events, ::testing::Not(HasSubstr("ilmr-replay-")));
  EXPECT_EQ(nlohmann::json::parse(FormatReportJson(r.summary, r.options))["task"], o.task);
}

using testing_support::Exec;
using testing_support::Sh;

TEST_F(Replay, IlmrRunRecordsAndReplays) {
  const std::string run = std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q ";
  const std::string task = std::string(ILMR_SOURCE_DIR) + "/examples/square.ilmr";
  Exec rec = Sh(run + "--seed 5 --fault odometry-jump@20:2 --record " + Path("r.ilmrlog") +
                " --trace " + Path("a.csv") + " " + task);
  EXPECT_EQ(rec.code, 1) << rec.out;  // the jump is a protective stop, reported with its own id
  EXPECT_THAT(rec.out, HasSubstr("[RunOdometryJump]"));
  Exec rep = Sh(run + "--replay " + Path("r.ilmrlog") + " --trace " + Path("b.csv"));
  EXPECT_EQ(rep.code, 0) << rep.out;
  EXPECT_THAT(rep.out, HasSubstr("replay: identical to the recording"));
  EXPECT_EQ(Slurp(Path("a.csv")), Slurp(Path("b.csv")));
  Exec mixed = Sh(run + "--replay " + Path("r.ilmrlog") + " --seed 6");
  EXPECT_EQ(mixed.code, 2) << mixed.out;
  Exec bad = Sh(run + "--replay " + Write("x.ilmrlog", "{}"));
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_THAT(bad.out, HasSubstr("[CliBadReplay]"));
}

}  // namespace
}  // namespace ilmr::tools
