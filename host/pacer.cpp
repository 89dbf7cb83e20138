// The host's pacer (see pacer.h).
#include "host/pacer.h"

#include <algorithm>
#include <thread>

namespace ilmr::host {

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

namespace {

double WallPeriod(double period_s, double speedup) {
  return period_s / (speedup > 0 ? speedup : 1.0);
}

}  // namespace

Pacer::Pacer(double period_s, double speedup)
    : period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(WallPeriod(period_s, speedup)))),
      next_(Clock::now() + period_),
      lateness_(WallPeriod(period_s, speedup)) {}

void Pacer::Wait() {
  std::this_thread::sleep_until(next_);
  Started();
}

void Pacer::Started() {
  const Clock::time_point now = Clock::now();
  lateness_.Add(std::chrono::duration<double>(now - next_).count());
  next_ += period_;
  if (now - next_ > std::chrono::duration<double>(kResyncAfter)) next_ = now + period_;
}

}  // namespace ilmr::host
