// The realtime pacer (`ilmr-run --realtime`): sleeps so that virtual time
// does not run ahead of the wall clock. The only place in hal and the
// simulator that reads a clock.
#pragma once

#include <chrono>

namespace ilmr::sim {

class RealtimePacer {
 public:
  // `speedup` > 1 runs that many times faster than real time.
  explicit RealtimePacer(double speedup = 1.0);
  // Blocks until the wall clock has caught up with virtual time `sim_time`
  // (seconds since the pacer was made, scaled by speedup).
  void Pace(double sim_time);

 private:
  std::chrono::steady_clock::time_point start_;
  double speedup_;
};

}  // namespace ilmr::sim
