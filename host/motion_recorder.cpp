// The host's record of the motion (motion_recorder.h).
#include "host/motion_recorder.h"

#include <algorithm>
#include <cmath>

namespace ilmr::host {

void MotionRecorder::OnPlan(const motion::Plan& plan) {
  if (plans_.size() < kMaxKeptPlans) plans_.push_back(plan);
}

void MotionRecorder::OnControl(double t, const motion::RefPath& segment,
                               const motion::PathProgress& progress) {
  sample_.active = true;
  sample_.t = t;
  sample_.ref = motion::PointAt(segment, progress.s);
  sample_.deviation = progress.deviation;
  sample_.true_deviation = std::numeric_limits<double>::quiet_NaN();
  if (const std::optional<hal::Pose> p = body_.TrueNavPose()) {
    sample_.true_deviation =
        motion::FindProgress(segment, {p->x, p->y, p->h}, progress.index).deviation;
  }
  max_deviation_ = std::max(max_deviation_, sample_.deviation);
  if (std::isfinite(sample_.true_deviation))
    max_true_deviation_ = std::max(max_true_deviation_, sample_.true_deviation);
}

double MotionRecorder::MaxTrueDeviation() const {
  return body_.HasTruth() ? max_true_deviation_ : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace ilmr::host
