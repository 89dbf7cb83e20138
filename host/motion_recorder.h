// What the tools show of the motion, recorded by the host as the runtime's
// MotionObserver (runtime/commands/runtime_env.h): every plan a movement
// began to follow (for the plot), the latest controller step of the running
// movement (the trace's reference point and deviation), and the largest
// deviation from the running path — of the estimated pose the controller
// steered by, and, where the body has a ground truth, of the true pose.
// For reports only: nothing steers by it.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "host/body.h"
#include "runtime/commands/runtime_env.h"
#include "runtime/ref_path.h"

namespace ilmr::host {

// Plans kept for the plot; those beyond it are dropped.
inline constexpr size_t kMaxKeptPlans = 2000;

class MotionRecorder final : public runtime::MotionObserver {
 public:
  explicit MotionRecorder(const Body& body) : body_(body) {}

  // The latest controller step of the running movement.
  struct Sample {
    bool active = false;  // false: no movement steps a controller now
    double t = 0;
    motion::RefPoint ref;
    double deviation = 0;  // of the estimated pose
    // Of the true pose (NaN without a ground truth).
    double true_deviation = std::numeric_limits<double>::quiet_NaN();
  };

  void OnPlan(const motion::Plan& plan) override;
  void OnControl(double t, const motion::RefPath& segment,
                 const motion::PathProgress& progress) override;
  void OnControlEnded() override { sample_ = {}; }

  const std::vector<motion::Plan>& Plans() const { return plans_; }
  const Sample& Latest() const { return sample_; }
  double MaxDeviation() const { return max_deviation_; }
  // NaN without a ground truth.
  double MaxTrueDeviation() const;

 private:
  const Body& body_;
  std::vector<motion::Plan> plans_;
  Sample sample_;
  double max_deviation_ = 0;
  double max_true_deviation_ = 0;
};

}  // namespace ilmr::host
