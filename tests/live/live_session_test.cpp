// The live interpreter's engine (tools/live/live_session.h): lines typed
// into a running task join the current block, an empty line starts a
// concurrent block, every line gets an immediate accept / pending / reject.
#include "tools/live/live_session.h"

#include <gtest/gtest.h>

#include "tests/vm/fakes.h"

namespace ilmr::test {
namespace {

RobotModel Moro() {
  SourceManager sm;
  DiagnosticEngine d;
  auto m = LoadRobotModel("moro", sm, d);
  EXPECT_TRUE(m.has_value());
  return m.value_or(RobotModel{});
}

struct Live {
  Script script;
  CommandRegistry registry = FakeRegistry(script);
  TraceRecorder trace;
  LiveSession session{registry, Moro(), SkillTable{}};
  Live() { session.Machine().SetTrace(&trace); }
  LineStatus Feed(std::string_view line) { return session.Feed(line).status; }
  double Value(const std::string& v) {
    auto i = session.Machine().FindVariable(v);
    return i ? session.Machine().Variable(*i).Get(Field::Value) : -1;
  }
  void Ticks(int n) {
    for (int i = 0; i < n; ++i) session.Tick();
  }
};

TEST(LiveSession, AcceptedLineRunsOnTheNextTick) {
  Live l;
  EXPECT_EQ(l.Feed("x = 1"), LineStatus::Accepted);
  l.Ticks(1);
  EXPECT_EQ(l.Value("x"), 1);
  EXPECT_EQ(l.Feed("x = x + 1"), LineStatus::Accepted);
  l.Ticks(1);
  EXPECT_EQ(l.Value("x"), 2);
  EXPECT_FALSE(l.session.Machine().Finished());  // a live VM never ends by itself
}

TEST(LiveSession, LineJoinsTheCurrentBlockAndWaitsForItsCursor) {
  Live l;
  EXPECT_EQ(l.Feed("wait(1)"), LineStatus::Accepted);
  EXPECT_EQ(l.Feed("a = 1"), LineStatus::Accepted);
  l.Ticks(50);
  EXPECT_NE(l.Value("a"), 1);  // behind the wait in the same block
  l.Ticks(60);
  EXPECT_EQ(l.Value("a"), 1);
}

TEST(LiveSession, EmptyLineStartsAConcurrentBlock) {
  Live l;
  EXPECT_EQ(l.Feed("wait(1)"), LineStatus::Accepted);
  EXPECT_EQ(l.Feed(""), LineStatus::Accepted);
  EXPECT_EQ(l.Feed("b = 1"), LineStatus::Accepted);
  l.Ticks(1);
  EXPECT_EQ(l.Value("b"), 1);  // not behind the wait
}

TEST(LiveSession, LineAfterACompletedBlockStillRuns) {
  Live l;
  EXPECT_EQ(l.Feed("x = 1"), LineStatus::Accepted);
  l.Ticks(5);
  EXPECT_EQ(l.Feed("x = 7"), LineStatus::Accepted);
  l.Ticks(1);
  EXPECT_EQ(l.Value("x"), 7);
}

TEST(LiveSession, BadLinesAreRejectedWithDiagnostics) {
  Live l;
  LineResult syntax = l.session.Feed("goahead(");
  EXPECT_EQ(syntax.status, LineStatus::Rejected);
  EXPECT_FALSE(syntax.diagnostics.empty());
  LineResult range = l.session.Feed("speed(5)");
  ASSERT_EQ(range.status, LineStatus::Rejected);
  EXPECT_EQ(range.diagnostics.at(0).id, DiagId::CheckSpeedAboveMax);
  EXPECT_EQ(l.Feed("x = 1"), LineStatus::Accepted);  // the session goes on
}

TEST(LiveSession, OpenBlockIsPendingUntilClosed) {
  Live l;
  EXPECT_EQ(l.Feed("x = 0"), LineStatus::Accepted);
  EXPECT_EQ(l.Feed("if(x > 0)"), LineStatus::Pending);
  EXPECT_EQ(l.Feed("y = 1"), LineStatus::Pending);
  EXPECT_EQ(l.Feed("endif"), LineStatus::Accepted);
  l.Ticks(2);
  EXPECT_NE(l.Value("y"), 1);
  EXPECT_EQ(l.Feed("x = 1"), LineStatus::Accepted);
  l.Ticks(2);
  EXPECT_EQ(l.Value("y"), 1);
}

TEST(LiveSession, VariablesOfEarlierLinesAreKnown) {
  Live l;
  EXPECT_EQ(l.Feed("g = goahead(1)"), LineStatus::Accepted);
  EXPECT_EQ(l.Feed(""), LineStatus::Accepted);
  EXPECT_EQ(l.Feed("wait(g)"), LineStatus::Accepted);
  EXPECT_EQ(l.Feed("done = 1"), LineStatus::Accepted);
  l.Ticks(5);
  EXPECT_NE(l.Value("done"), 1);
  l.Ticks(10);
  EXPECT_EQ(l.Value("done"), 1);
}

TEST(LiveSession, StopContAndBreakActAtOnce) {
  Live l;
  l.script.by_name["followwall"].metres = 100;
  EXPECT_EQ(l.Feed("f = followwall(middle)"), LineStatus::Accepted);
  EXPECT_EQ(l.Feed("wait(100)"), LineStatus::Accepted);
  l.Ticks(3);
  EXPECT_EQ(l.Feed("stop"), LineStatus::Accepted);
  EXPECT_TRUE(l.session.Machine().Stopped());
  EXPECT_EQ(l.Feed("cont"), LineStatus::Accepted);
  EXPECT_FALSE(l.session.Machine().Stopped());
  EXPECT_EQ(l.Feed("break(followwall)"), LineStatus::Accepted);
  auto f = l.session.Machine().FindVariable("f");
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(l.session.Machine().Variable(*f).Ok(), Outcome::Broken);
}

TEST(LiveSession, InputIsRefusedWhileAPriorityBlockRuns) {
  Live l;
  l.script.by_name["goahead"].metres = 1;
  EXPECT_EQ(l.Feed("x = 1"), LineStatus::Accepted);
  EXPECT_EQ(l.Feed("if(x == 1)"), LineStatus::Pending);
  EXPECT_EQ(l.Feed("priority = highest"), LineStatus::Pending);
  EXPECT_EQ(l.Feed("g = goahead(1)"), LineStatus::Pending);
  EXPECT_EQ(l.Feed("endif"), LineStatus::Accepted);
  l.Ticks(2);
  LineResult r = l.session.Feed("y = 1");
  ASSERT_EQ(r.status, LineStatus::Rejected);
  EXPECT_EQ(r.diagnostics.at(0).id, DiagId::RunInputRefused);
  l.Ticks(20);
  EXPECT_EQ(l.Feed("y = 1"), LineStatus::Accepted);
}

TEST(LiveSession, AWholeTaskIsCheckedAsOneAndStartsAsNewBlocks) {
  Live l;
  EXPECT_EQ(l.Feed("wait(1)"), LineStatus::Accepted);
  LineResult r = l.session.FeedTask("a = 1\nb = a + 1\n");
  ASSERT_EQ(r.status, LineStatus::Accepted) << r.message;
  EXPECT_TRUE(r.sites.empty());  // assignments are not commands
  l.Ticks(1);
  EXPECT_EQ(l.Value("b"), 2);  // not behind the wait: a new block
  // An open if is an error in a whole task, not held.
  LineResult open = l.session.FeedTask("if(a > 0)\nc = 1\n");
  EXPECT_EQ(open.status, LineStatus::Rejected);
  EXPECT_TRUE(l.session.Held().empty());
}

TEST(LiveSession, AcceptedLinesNameTheCallSitesTheyAdded) {
  Live l;
  LineResult r = l.session.Feed("g = goahead(1)");
  ASSERT_EQ(r.status, LineStatus::Accepted);
  ASSERT_EQ(r.sites.size(), 1u);
  EXPECT_EQ(l.session.Prog().sites[r.sites[0]].command, CommandId::Goahead);
  LineResult held = l.session.Feed("if(g)");
  EXPECT_EQ(held.status, LineStatus::Pending);
  EXPECT_NE(held.message.find("endif"), std::string::npos);  // says what closes it
  EXPECT_EQ(l.Feed("speed(0.2)"), LineStatus::Pending);
  LineResult closed = l.session.Feed("endif");
  ASSERT_EQ(closed.status, LineStatus::Accepted);
  ASSERT_EQ(closed.sites.size(), 1u);
  EXPECT_EQ(l.session.Prog().sites[closed.sites[0]].command, CommandId::Speed);
}

}  // namespace
}  // namespace ilmr::test
