// The three-curvature position controller (see position_controller.h).
#include "runtime/position_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ilmr::motion {

double ChooseCurvature(double c_now, double step, double err_curr, double err_left,
                       double err_right) {
  const auto ratio = [](double a, double b) { return a + b > 0 ? a / (a + b) : 0.5; };
  if (err_curr < err_left && err_curr < err_right) {
    // (6a) / (6b): the current curvature is best; lean towards the better side.
    if (err_left < err_right) return c_now + 0.5 * step * ratio(err_curr, err_left);
    if (err_right < err_left) return c_now - 0.5 * step * ratio(err_curr, err_right);
    return c_now;
  }
  // (7) / (8): a side is best; ties between the sides keep c_now.
  if (err_left < err_right) return c_now + step * (1 - 0.5 * ratio(err_left, err_curr));
  if (err_right < err_left) return c_now - step * (1 - 0.5 * ratio(err_right, err_curr));
  return c_now;
}

double LookaheadDistance(double speed, double curvature_gap, const ControllerConfig& cfg) {
  const double rate = std::max(cfg.curinc, 1e-6);
  const double l = std::abs(speed) * (cfg.lookahead_time + std::abs(curvature_gap) / rate);
  return std::clamp(l, cfg.min_lookahead, cfg.max_lookahead);
}

VehicleState PredictForward(const VehicleState& s, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) return s;
  VehicleState out = s;
  out.pose = AdvanceOnArc(s.pose, s.curvature, s.speed * dt);
  return out;
}

double PredictionError(const RefPath& path, size_t first, size_t last, const Pose2& pose,
                       double c_start, double c, double rate, double length, int travel,
                       int segments) {
  segments = std::max(segments, 1);
  std::vector<Pose2> arc(static_cast<size_t>(segments) + 1);
  arc[0] = pose;
  const double ds = length / segments;
  for (int i = 0; i < segments; ++i) {
    // The curvature in the middle of the chord, on its way from c_start to c.
    const double reach = rate * (i + 0.5) * ds;
    const double ci = std::isfinite(reach) ? c_start + std::clamp(c - c_start, -reach, reach) : c;
    arc[static_cast<size_t>(i) + 1] = AdvanceOnArc(arc[static_cast<size_t>(i)], ci, travel * ds);
  }
  double sum = 0;
  for (size_t j = first; j <= last && j < path.points.size(); ++j) {
    const RefPoint& r = path.points[j];
    double best = 1e300;
    for (size_t i = 0; i + 1 < arc.size(); ++i) {
      best = std::min(
          best,
          ProjectOnSegment(r.x, r.y, arc[i].x, arc[i].y, arc[i + 1].x, arc[i + 1].y).distance);
    }
    sum += best;
  }
  return sum;
}

namespace {

// The last reference index within `lookahead` metres of arc length after k.
size_t LastIndexWithin(const RefPath& path, size_t k, double lookahead) {
  size_t j = k;
  const double s_end = path.points[k].s + lookahead;
  while (j + 1 < path.points.size() && path.points[j + 1].s <= s_end) ++j;
  return j;
}

// The three sums are equal when every reference point is nearest to the
// arcs' common start (the robot faces away from the path): (6)–(8) then keep
// c_now for ever. Our addition: steer towards the farthest reference point.
bool Uninformative(const ControlDecision& d) {
  const double scale = 1e-9 * (1 + d.err_curr);
  return std::abs(d.err_curr - d.err_left) <= scale &&
         std::abs(d.err_curr - d.err_right) <= scale && d.err_curr > 0;
}

// +1 when turning the curvature up brings the travel direction towards `r`.
double SideOf(const RefPoint& r, const Pose2& pose, int travel) {
  const double th = pose.h + (travel < 0 ? kPi : 0.0);
  const double lateral = -std::sin(th) * (r.x - pose.x) + std::cos(th) * (r.y - pose.y);
  if (std::abs(lateral) < 1e-9) return 0;
  return (lateral > 0 ? 1.0 : -1.0) * travel;
}

}  // namespace

ControlDecision ControlStep(const RefPath& path, size_t k, const VehicleState& state,
                            const ControllerConfig& cfg) {
  return ControlStep(path, k, state, state.curvature, cfg);
}

ControlDecision ControlStep(const RefPath& path, size_t k, const VehicleState& state, double c_now,
                            const ControllerConfig& cfg) {
  ControlDecision d;
  const double c_meas = state.curvature;
  const double windup = std::max(cfg.curinc, 0.0) * std::max(cfg.windup_time, cfg.dt);
  const double c = std::clamp(std::clamp(c_now, c_meas - windup, c_meas + windup),
                              -cfg.max_curvature, cfg.max_curvature);
  d.curvature = c;
  if (path.points.empty()) return d;
  k = std::min(k, path.points.size() - 1);
  const int travel = std::abs(state.speed) > 1e-6 ? (state.speed < 0 ? -1 : 1) : path.direction;
  const RefPoint ahead = PointAt(path, path.points[k].s + cfg.min_lookahead);
  d.lookahead = LookaheadDistance(state.speed, ahead.curvature - c, cfg);
  const size_t last = LastIndexWithin(path, k, d.lookahead);
  d.points = last - k + 1;
  const double step = cfg.curinc * cfg.dt;
  const double len = d.lookahead * cfg.prediction_overshoot;
  const int n = cfg.prediction_segments;
  // Δc per metre at the current speed: the vehicle's curvature moves from the
  // measured value to each candidate at the rate limit.
  const double v = std::abs(state.speed);
  const double rate =
      v > 1e-3 ? std::max(cfg.curinc, 1e-6) / v : std::numeric_limits<double>::infinity();
  const Pose2& p = state.pose;
  d.err_curr = PredictionError(path, k, last, p, c_meas, c, rate, len, travel, n);
  d.err_left = PredictionError(path, k, last, p, c_meas, c + step, rate, len, travel, n);
  d.err_right = PredictionError(path, k, last, p, c_meas, c - step, rate, len, travel, n);
  double raw = ChooseCurvature(c, step, d.err_curr, d.err_left, d.err_right);
  if (Uninformative(d)) raw = c + step * SideOf(path.points[last], state.pose, travel);
  d.curvature = std::clamp(raw, -cfg.max_curvature, cfg.max_curvature);
  d.clipped = d.curvature != raw;
  return d;
}

}  // namespace ilmr::motion
