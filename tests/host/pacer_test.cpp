// The host's pacer (host/pacer.h): absolute deadlines without drift, the
// lateness it records, and no burst after a stall.
#include "host/pacer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace ilmr::host {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(Pacer, WaitsForTheWallClock) {
  const auto t0 = Clock::now();
  Pacer pacer(0.02, 10);  // ten times real time: 2 ms of wall clock a tick
  for (int k = 0; k < 10; ++k) pacer.Wait();
  EXPECT_GE(SecondsSince(t0), 0.020);
}

// Absolute deadlines: a tick that stalls is late (an overrun when later than
// one period) but does not push the later deadlines back, so the loop
// catches up and the whole run takes its time, not more.
TEST(Pacer, AbsoluteDeadlinesDoNotDriftAndOverrunsAreCounted) {
  const double period = 0.01;
  const auto t0 = Clock::now();
  Pacer pacer(period);
  for (int k = 1; k <= 30; ++k) {
    if (k == 10) std::this_thread::sleep_for(std::chrono::milliseconds(35));  // a slow tick
    pacer.Wait();
  }
  const double elapsed = SecondsSince(t0);
  EXPECT_GE(elapsed, 0.30);
  EXPECT_LT(elapsed, 0.328);  // not 0.335+: the stall was absorbed by the next deadlines
  const LatenessSummary l = pacer.Lateness().Summary();
  EXPECT_EQ(l.ticks, 30u);
  EXPECT_GE(l.overruns, 1u);
  EXPECT_GE(l.max_us, 15000);  // the stalled tick was ~25 ms late
  EXPECT_LE(l.p50_us, l.p99_us);
  EXPECT_LE(l.p99_us, l.max_us);
  EXPECT_DOUBLE_EQ(l.period_us, 10000);
}

// A stall longer than kResyncAfter (a suspended process) is not caught up
// in a burst: after it, the ticks are paced one period apart again.
TEST(Pacer, ALongStallIsNotCaughtUpInABurst) {
  const double period = 0.01;
  Pacer pacer(period);
  pacer.Wait();
  std::this_thread::sleep_for(std::chrono::duration<double>(kResyncAfter + 0.15));
  pacer.Wait();  // the stalled tick: late, counted
  const auto t0 = Clock::now();
  for (int k = 0; k < 10; ++k) pacer.Wait();
  EXPECT_GE(SecondsSince(t0), 10 * period * 0.9) << "the missed ticks ran back to back";
  EXPECT_EQ(pacer.Lateness().Summary().overruns, 1u);
}

// Due/Started, for a loop that waits in poll() itself (the live host).
TEST(Pacer, DueAndStartedPaceALoopThatWaitsItself) {
  Pacer pacer(0.01);
  EXPECT_FALSE(pacer.Due(Clock::now()));
  std::this_thread::sleep_until(pacer.Deadline());
  EXPECT_TRUE(pacer.Due(Clock::now()));
  const auto before = pacer.Deadline();
  pacer.Started();
  EXPECT_EQ(pacer.Deadline() - before, std::chrono::milliseconds(10));
  EXPECT_EQ(pacer.Lateness().Count(), 1u);
}

TEST(Pacer, LatenessSummaryPercentiles) {
  LatenessRecorder r(0.01);
  for (int i = 1; i <= 100; ++i) r.Add(i * 1e-4);  // 100 µs … 10 ms
  r.Add(0.05);                                     // one 50 ms overrun
  const LatenessSummary l = r.Summary();
  EXPECT_EQ(l.ticks, 101u);
  EXPECT_EQ(l.overruns, 1u);
  EXPECT_NEAR(l.p50_us, 5100, 101);
  EXPECT_NEAR(l.p99_us, 10000, 101);
  EXPECT_NEAR(l.max_us, 50000, 1e-6);
}

}  // namespace
}  // namespace ilmr::host
