// BAD-INPUTS H-14, power loss or a crash mid-task: `ilmr-run --journal FILE`
// (tools/run/journal.h). A real ilmr-run is killed with SIGKILL mid-run (as
// a crash or a power loss would end it: nothing runs after it); the next
// ilmr-run with the same journal says so, keeps the crash record and runs
// only what it was given, from rest.
#include "tools/run/journal.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/reliability/run_fixture.h"

namespace {

namespace fs = std::filesystem;
using ilmr::testing_support::Exec;
using ::testing::HasSubstr;
using ::testing::Not;

std::string IlmrRun() {
  return std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q ";
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in, nullptr, false);
}

class Journal : public ilmr::testing_support::TempDirTest {};

TEST_F(Journal, ACrashedRunIsKeptAsTheCrashRecordAndNothingOfItResumes) {
  const std::string journal = Path("robot.journal");
  const std::string long_task = Write("long.ilmr", "speed(0.3)\ng = goahead(100)\nwait(g)\n");
  const std::string short_task = Write("short.ilmr", "speed(0.3)\ng = goahead(0.5)\nwait(g)\n");
  // Paced to the wall clock, killed once its journal says it has run 1 s
  // of robot time (polled: the machine may be loaded): a process that never
  // writes its end.
  const std::string script = Write("kill.sh",
                                   "\"$1\" -q --realtime --journal \"$2\" \"$3\" &\n"
                                   "pid=$!\n"
                                   "for i in $(seq 300); do\n"
                                   "  grep -q '\"t\":[1-9]' \"$2\" 2>/dev/null && break\n"
                                   "  sleep 0.1\n"
                                   "done\n"
                                   "kill -9 $pid; wait $pid; echo killed=$?\n");
  Exec killed = ilmr::testing_support::Sh("sh " + script + " " + std::string(ILMR_BINARY_DIR) +
                                              "/tools/run/ilmr-run " + journal + " " + long_task,
                                          60);
  EXPECT_THAT(killed.out, HasSubstr("killed=137"));
  nlohmann::json left = ReadJson(journal);
  ASSERT_TRUE(left.is_object()) << killed.out;
  EXPECT_EQ(left["state"], "running");
  EXPECT_EQ(left["task"], long_task);
  EXPECT_GE(left["t"].get<double>(), 1.0);  // rewritten about once a second
  const long pid = left["pid"].get<long>();

  // The next run: the warning names the run that did not end, the crash
  // record is kept, and this run does its own (short) task only.
  Exec next = ilmr::testing_support::Sh(
      IlmrRun() + "--journal " + journal + " --report " + Path("report.json") + " " + short_task,
      30);
  EXPECT_EQ(next.code, 0) << next.out;
  EXPECT_THAT(next.out, HasSubstr("[RunPreviousRunDidNotEnd]"));
  EXPECT_THAT(next.out, HasSubstr("the previous run of `" + long_task + "` (pid " +
                                  std::to_string(pid) + ","));
  EXPECT_THAT(next.out, HasSubstr("crash record `" + journal + ".crashed`"));
  nlohmann::json crashed = ReadJson(journal + ".crashed");
  EXPECT_EQ(crashed["state"], "running");
  EXPECT_EQ(crashed["pid"].get<long>(), pid);
  nlohmann::json ended = ReadJson(journal);
  EXPECT_EQ(ended["state"], "ended");
  EXPECT_EQ(ended["outcome"], "completed");
  EXPECT_EQ(ended["task"], short_task);
  // What ran is the short task from rest: 0.5 m, not the rest of the 100 m.
  nlohmann::json report = ReadJson(Path("report.json"));
  EXPECT_NEAR(report["distance_m"].get<double>(), 0.5, 0.1);
  EXPECT_THAT(report["notes"].dump(), HasSubstr("RunPreviousRunDidNotEnd"));

  // A run after a clean end has nothing to say.
  Exec third = ilmr::testing_support::Sh(IlmrRun() + "--journal " + journal + " " + short_task);
  EXPECT_EQ(third.code, 0) << third.out;
  EXPECT_THAT(third.out, Not(HasSubstr("RunPreviousRunDidNotEnd")));
}

// SIGINT (Ctrl-C) mid-run: a controlled stop, the outputs written and the
// journal ended ("interrupted by SIGINT"), so it is no crash for the next run.
TEST_F(Journal, AnInterruptedRunStopsWritesItsReportAndEndsItsJournal) {
  const std::string journal = Path("j");
  const std::string task = Write("long.ilmr", "speed(0.3)\ng = goahead(100)\nwait(g)\n");
  const std::string script =
      Write("int.sh",
            "\"$1\" -q --realtime --journal \"$2\" --report \"$4\" \"$3\" &\n"
            "pid=$!\n"
            "for i in $(seq 300); do\n"
            "  grep -q '\"t\":[1-9]' \"$2\" 2>/dev/null && break\n"
            "  sleep 0.1\n"
            "done\n"
            "kill -INT $pid; wait $pid; echo exit=$?\n");
  Exec r = ilmr::testing_support::Sh("sh " + script + " " + std::string(ILMR_BINARY_DIR) +
                                         "/tools/run/ilmr-run " + journal + " " + task + " " +
                                         Path("report.json"),
                                     60);
  EXPECT_THAT(r.out, HasSubstr("exit=1"));
  EXPECT_THAT(r.out, HasSubstr("interrupted by SIGINT; the robot was stopped"));
  nlohmann::json j = ReadJson(journal);
  EXPECT_EQ(j["state"], "ended");
  EXPECT_THAT(j["outcome"].get<std::string>(), HasSubstr("interrupted by SIGINT"));
  nlohmann::json report = ReadJson(Path("report.json"));
  ASSERT_TRUE(report.is_object());
  EXPECT_LT(std::abs(report["final_speed_mps"].get<double>()), 1e-3);
}

TEST_F(Journal, AFailedRunEndsItsJournalWithWhy) {
  const std::string journal = Path("j");
  const std::string task = Write("t.ilmr", "speed(0.5)\ng = goahead(20)\nwait(g)\n");
  Exec r =
      ilmr::testing_support::Sh(IlmrRun() + "--fault estop@2 --journal " + journal + " " + task);
  EXPECT_EQ(r.code, 1) << r.out;
  nlohmann::json j = ReadJson(journal);
  EXPECT_EQ(j["state"], "ended");
  EXPECT_THAT(j["outcome"].get<std::string>(), HasSubstr("[RunEStop]"));
  EXPECT_NEAR(j["t"].get<double>(), 2.0, 2.0);
}

// Only a journal is ever moved aside: a file that is not one, a directory or
// a FIFO at the path is refused (exit 2) and left as it was; a path that
// cannot be written is an error too.
TEST_F(Journal, WhatIsNotAJournalIsRefusedAndLeftAlone) {
  const std::string task = Write("t.ilmr", "speed(0.3)\ng = goahead(0.3)\nwait(g)\n");
  const std::string junk = Write("junk", "\x01\x02 not json");
  Exec r = ilmr::testing_support::Sh(IlmrRun() + "--journal " + junk + " " + task);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("is not an ilmr-run journal"));
  EXPECT_FALSE(fs::exists(junk + ".crashed"));
  std::ifstream in(junk);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "\x01\x02 not json");
  fs::create_directories(Path("adir"));
  Exec d = ilmr::testing_support::Sh(IlmrRun() + "--journal " + Path("adir") + " " + task);
  EXPECT_EQ(d.code, 2) << d.out;
  EXPECT_THAT(d.out, HasSubstr("is a directory, not a journal file"));
  EXPECT_TRUE(fs::is_directory(Path("adir")));
  EXPECT_FALSE(fs::exists(Path("adir.crashed")));
  ASSERT_EQ(::mkfifo(Path("fifo").c_str(), 0600), 0);
  Exec f = ilmr::testing_support::Sh(IlmrRun() + "--journal " + Path("fifo") + " " + task);
  EXPECT_EQ(f.code, 2) << f.out;
  EXPECT_THAT(f.out, HasSubstr("is a FIFO"));
  Exec w = ilmr::testing_support::Sh(IlmrRun() + "--journal " + Path("no/such/dir/j") + " " + task);
  EXPECT_EQ(w.code, 2) << w.out;
  EXPECT_THAT(w.out, HasSubstr("cannot write the journal"));
}

// Two runs on one journal: the second is refused while the first goes (its
// lock), so neither calls the other's journal a crash.
TEST_F(Journal, ASecondRunOnTheSameJournalIsRefusedWhileTheFirstGoes) {
  std::string previous;
  ilmr::tools::JournalRecord a, b;
  a.task = "a";
  b.task = "b";
  auto first = ilmr::tools::RunJournal::Begin(Path("j"), a, &previous);
  ASSERT_TRUE(first) << first.error();
  auto second = ilmr::tools::RunJournal::Begin(Path("j"), b, &previous);
  ASSERT_FALSE(second);
  EXPECT_THAT(second.error(), HasSubstr("belongs to a run still going"));
  EXPECT_EQ(ilmr::tools::RunJournal::Read(Path("j"))->task, "a");
}

// Crashes in a row: each keeps its own record (until 2026-12-25 the second
// overwrote the first's FILE.crashed), the newest at FILE.crashed and the
// earlier ones numbered, bounded at kCrashRecordsKept. A run that begins
// and never ends (its RunJournal dropped without End) is a crash for the
// next.
TEST_F(Journal, EachCrashKeepsItsOwnRecordUpToTheBound) {
  namespace t = ilmr::tools;
  const std::string j = Path("robot.journal");
  ASSERT_EQ(t::kCrashRecordsKept, 5);
  std::string previous;
  for (int run = 1; run <= 7; ++run) {
    t::JournalRecord r;
    r.task = "run" + std::to_string(run);
    auto journal = t::RunJournal::Begin(j, r, &previous);
    ASSERT_TRUE(journal) << journal.error();
    if (run == 1) {
      EXPECT_TRUE(previous.empty());
    } else {
      EXPECT_THAT(previous, HasSubstr("the previous run of `run" + std::to_string(run - 1) + "`"));
      EXPECT_THAT(previous, HasSubstr("crash record `" + j + ".crashed`"));
    }
    if (run == 2) {
      // Two crashes in a row: both records are there.
      EXPECT_EQ(t::RunJournal::Read(j + ".crashed")->task, "run1");
    }
    if (run == 3) {
      EXPECT_EQ(t::RunJournal::Read(j + ".crashed")->task, "run2");
      EXPECT_EQ(t::RunJournal::Read(j + ".crashed.1")->task, "run1");
    }
  }  // run 7 "crashes" too; nothing has moved it yet
  // Runs 1…6 crashed and were found: the last five are kept, newest first.
  for (int n = 0; n < t::kCrashRecordsKept; ++n) {
    const std::string path = t::CrashRecordPath(j, n);
    EXPECT_EQ(path, n == 0 ? j + ".crashed" : j + ".crashed." + std::to_string(n));
    auto rec = t::RunJournal::Read(path);
    ASSERT_TRUE(rec) << path;
    EXPECT_EQ(rec->task, "run" + std::to_string(6 - n)) << path;
    EXPECT_EQ(rec->state, "running");
  }
  EXPECT_FALSE(fs::exists(j + ".crashed.5"));
  EXPECT_EQ(t::RunJournal::Read(j)->task, "run7");
}

TEST_F(Journal, ReadRefusesWhatIsNotAJournal) {
  EXPECT_FALSE(ilmr::tools::RunJournal::Read(Write("a", "{\"state\":\"running\"}")));
  EXPECT_FALSE(ilmr::tools::RunJournal::Read(Write("b", "[1,2]")));
  EXPECT_FALSE(ilmr::tools::RunJournal::Read(Path("missing")));
  // A version of another type (read unchecked, it threw and ended ilmr-run).
  EXPECT_FALSE(
      ilmr::tools::RunJournal::Read(Write("v", R"({"ilmr_journal":"1","state":"running"})")));
  EXPECT_FALSE(
      ilmr::tools::RunJournal::Read(Write("w", R"({"ilmr_journal":[1],"state":"ended"})")));
  EXPECT_FALSE(
      ilmr::tools::RunJournal::Read(Write("x", R"({"ilmr_journal":1.5,"state":"ended"})")));
  auto ok = ilmr::tools::RunJournal::Read(
      Write("c", R"({"ilmr_journal":1,"state":"ended","task":"x","pid":7,"t":"soon"})"));
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->pid, 7);
  EXPECT_EQ(ok->t, 0);  // a field of the wrong type reads as not given
}

}  // namespace
