// The one pacer of the host: every loop that runs the robot on the wall
// clock (`ilmr-run --realtime` on the simulator, a ROS 2 robot, the live
// REPL and planner link, ilmr-mcp's sessions) paces its ticks with it. The
// only place in the host, the HAL and the simulator that reads a clock.
//
// Ticks are paced on the monotonic clock against absolute deadlines (start
// + n periods), so a tick that is a little late does not push the later ones
// back (no drift): the next ticks run back to back until the loop has caught
// up. A stall longer than kResyncAfter (a suspended process, an overloaded
// machine) is not caught up in a burst: pacing resumes from now. Every
// tick's lateness (when it could start, past its deadline) is recorded; a
// tick later than one period is an overrun, reported in the summaries.
#pragma once

#include <chrono>
#include <cstddef>
#include <vector>

namespace ilmr::host {

// A stall longer than this is not caught up: the next deadline is one
// period from now (at 100 Hz, at most 25 ticks run back to back).
inline constexpr double kResyncAfter = 0.25;  // s of wall clock

// What the paced ticks' lateness came to, in microseconds.
struct LatenessSummary {
  size_t ticks = 0;
  double period_us = 0;
  double p50_us = 0, p99_us = 0, max_us = 0;
  size_t overruns = 0;  // ticks later than one period
};

// Lateness samples (seconds, >= 0) and their summary.
class LatenessRecorder {
 public:
  explicit LatenessRecorder(double period_s) : period_s_(period_s) {}
  void Add(double late_s);
  LatenessSummary Summary() const;
  size_t Count() const { return us_.size(); }

 private:
  double period_s_;
  std::vector<float> us_;
  size_t overruns_ = 0;
  double max_us_ = 0;
};

class Pacer {
 public:
  using Clock = std::chrono::steady_clock;
  // `period_s` of robot time per tick; `speedup` > 1 runs that many times
  // faster than the wall clock. The first deadline is one period from now.
  explicit Pacer(double period_s, double speedup = 1.0);

  // The wall-clock deadline of the next tick.
  Clock::time_point Deadline() const { return next_; }
  bool Due(Clock::time_point now) const { return now >= next_; }
  // Blocks until the next tick's deadline, then Started().
  void Wait();
  // The next tick starts now: its lateness is recorded and the deadline
  // moves one period on (or, after a stall, one period from now).
  void Started();
  const LatenessRecorder& Lateness() const { return lateness_; }

 private:
  Clock::duration period_;
  Clock::time_point next_;
  LatenessRecorder lateness_;
};

}  // namespace ilmr::host
