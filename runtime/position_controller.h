// The predictive three-curvature position controller (seed 4.5.2.2,
// equations 4–8), vehicle-independent. Every controller period Δt it predicts
// where the robot goes on three constant-curvature arcs, c1 = c_now,
// c2 = c_now + ΔcΔt and c3 = c_now − ΔcΔt (4), sums the distances from the
// reference points ahead to each predicted arc (5) and moves the curvature by
// (6a)/(6b)/(7)/(8). c_now is the controller's own last command, not the
// measured curvature: the measurement lags the command by the steering lag
// and the reading's age, and stepping from it would only ever ask for ΔcΔt
// more than a lagging value (an underdamped loop). The predicted arcs start
// from the measured curvature and move to their candidate at the rate limit
// Δc, as the vehicle will. It knows a robot only through ControllerConfig
// (Δc, Δt, maximum curvature) and works for negative speeds (predictions run
// backwards). docs/MOTION.md explains the choices the seed leaves open.
#pragma once

#include <cstddef>

#include "model/robot_model.h"
#include "runtime/pose2.h"
#include "runtime/ref_path.h"

namespace ilmr::motion {

struct ControllerConfig {
  double dt = 0.1;               // Δt: controller period (s); the seed's 100 ms
  double curinc = 1.0;           // Δc: maximum curvature rate (1/m/s)
  double max_curvature = 1.333;  // output clip (1/m)
  // Look-ahead (m) = clamp(|v|·(lookahead_time + |c_ref − c_now|/Δc), min, max).
  double min_lookahead = 0.5;
  double max_lookahead = 3.0;
  double lookahead_time = 1.5;  // s
  // The predicted arcs are this much longer than the look-ahead, so the last
  // reference points are not penalised for the arc ending early.
  double prediction_overshoot = 1.25;
  int prediction_segments = 24;
  // Anti-windup: the controller's current curvature stays within
  // Δc·windup_time of the measured one (a vehicle that cannot follow its
  // command does not wind the command up to the limit).
  double windup_time = 0.6;  // s
};

// The controller parameters of a robot model.
inline ControllerConfig ControllerConfigFrom(const RobotModel& m) {
  ControllerConfig c;
  c.curinc = m.curinc;
  c.max_curvature = m.max_curvature;
  return c;
}

struct VehicleState {
  Pose2 pose;
  double speed = 0;      // m/s, negative = reversing
  double curvature = 0;  // measured vehicle curvature (1/m)
};

// The state `dt` seconds after it was measured, driving on at its speed and
// curvature (brings a reading forward to the control instant).
VehicleState PredictForward(const VehicleState& s, double dt);

struct ControlDecision {
  double curvature = 0;  // the command, within ±max_curvature
  double err_curr = 0, err_left = 0, err_right = 0;
  double lookahead = 0;  // m
  size_t points = 0;     // reference points in the sums (n + 1)
  bool clipped = false;  // the unclipped choice was beyond ±max_curvature
};

// Equations (6a)–(8): the curvature from the three error sums. `step` is ΔcΔt.
// (6b) uses err_right in its denominator (the seed prints err_left; see
// docs/MOTION.md). When all three are equal c_now is kept.
double ChooseCurvature(double c_now, double step, double err_curr, double err_left,
                       double err_right);

// The look-ahead distance for a speed and the curvature difference ahead.
double LookaheadDistance(double speed, double curvature_gap, const ControllerConfig& cfg);

// Equation (5) for one candidate: the sum over reference points [first, last]
// of the distance to the predicted trajectory from `pose`, `length` metres
// long, driven in `travel` (+1 forwards, −1 backwards). The trajectory's
// curvature starts at `c_start` and moves towards `c` by at most `rate` per
// metre travelled (Δc/|v|; infinity: the arc of c from the start).
double PredictionError(const RefPath& path, size_t first, size_t last, const Pose2& pose,
                       double c_start, double c, double rate, double length, int travel,
                       int segments);

// One controller period: reference points from index k (the closest one) up to
// the look-ahead distance. `c_now` is the controller's current curvature (its
// last command); state.curvature the measured one the predictions start from.
ControlDecision ControlStep(const RefPath& path, size_t k, const VehicleState& state, double c_now,
                            const ControllerConfig& cfg);
// The same with c_now = the measured curvature (a single step from rest).
ControlDecision ControlStep(const RefPath& path, size_t k, const VehicleState& state,
                            const ControllerConfig& cfg);

}  // namespace ilmr::motion
