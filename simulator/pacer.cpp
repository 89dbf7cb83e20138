// The realtime pacer (see pacer.h).
#include "simulator/pacer.h"

#include <thread>

namespace ilmr::sim {

RealtimePacer::RealtimePacer(double speedup)
    : start_(std::chrono::steady_clock::now()), speedup_(speedup > 0 ? speedup : 1.0) {}

void RealtimePacer::Pace(double sim_time) {
  const auto due = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(sim_time / speedup_));
  std::this_thread::sleep_until(due);
}

}  // namespace ilmr::sim
