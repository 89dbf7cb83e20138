// The realtime pacer (`ilmr-run --realtime`): sleeps so that virtual time
// does not run ahead of the wall clock. The only place in hal and the
// simulator that reads a clock.
//
// Ticks are paced on the monotonic clock against absolute deadlines (start
// + virtual time), so a late tick does not push the later ones back (no
// drift), and every tick's lateness (when it could start, past its
// deadline) is recorded. A tick later than one period is an overrun: the
// next ticks run back to back until the loop has caught up, virtual time
// stays what it is (the simulation is the same whatever the pacing), and
// the summary reports the overruns.
#pragma once

#include <chrono>
#include <cstddef>
#include <vector>

namespace ilmr::sim {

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

class RealtimePacer {
 public:
  // `speedup` > 1 runs that many times faster than real time; `period_s` is
  // one tick (what an overrun is measured against).
  explicit RealtimePacer(double speedup = 1.0, double period_s = 0.01);
  // Blocks until the wall clock has caught up with virtual time `sim_time`
  // (seconds since the pacer was made, scaled by speedup): the deadline of
  // the next tick. Returns and records how late the wake-up was (0 when on
  // time; a tick that took longer than the time left is late by the rest).
  double Pace(double sim_time);
  const LatenessRecorder& Lateness() const { return lateness_; }

 private:
  std::chrono::steady_clock::time_point start_;
  double speedup_;
  LatenessRecorder lateness_;
};

}  // namespace ilmr::sim
