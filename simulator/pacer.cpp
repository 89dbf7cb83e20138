// The realtime pacer (see pacer.h).
#include "simulator/pacer.h"

#include <algorithm>
#include <thread>

namespace ilmr::sim {

void LatenessRecorder::Add(double late_s) {
  // Kept as float (6,000 ticks a minute); the maximum is of the same values,
  // so p50 <= p99 <= max holds exactly.
  const auto us = static_cast<float>(std::max(0.0, late_s) * 1e6);
  us_.push_back(us);
  max_us_ = std::max(max_us_, static_cast<double>(us));
  if (late_s > period_s_) ++overruns_;
}

LatenessSummary LatenessRecorder::Summary() const {
  LatenessSummary s;
  s.ticks = us_.size();
  s.period_us = period_s_ * 1e6;
  s.overruns = overruns_;
  s.max_us = max_us_;
  if (us_.empty()) return s;
  std::vector<float> v = us_;
  auto at = [&](double q) {
    const auto k = static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return static_cast<double>(v[k]);
  };
  s.p50_us = at(0.50);
  s.p99_us = at(0.99);
  return s;
}

RealtimePacer::RealtimePacer(double speedup, double period_s)
    : start_(std::chrono::steady_clock::now()),
      speedup_(speedup > 0 ? speedup : 1.0),
      lateness_(period_s / (speedup > 0 ? speedup : 1.0)) {}

double RealtimePacer::Pace(double sim_time) {
  const auto due = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(sim_time / speedup_));
  std::this_thread::sleep_until(due);
  const double late = std::chrono::duration<double>(std::chrono::steady_clock::now() - due).count();
  lateness_.Add(late);
  return std::max(0.0, late);
}

}  // namespace ilmr::sim
