// The protective field's geometry (protective_field.h).
#include "hal/protective_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/body.h"

namespace ilmr::hal {
namespace {
// Travel between two tested poses of the swept footprint (m of the
// reference point's arc): fine enough for the margin.
constexpr double kSweepStep = 0.01;
// An articulated body's swing is tested every this many radians; a point
// already within the margin counts when the swing brings the body this
// much nearer (m).
constexpr double kSwingStep = 0.02;
constexpr double kSwingCloser = 0.002;
// Below this curvature (1/m) the way ahead is straight.
constexpr double kStraight = 1e-6;
// Travel between two tested poses for moving echoes (their distance, not a
// contact, is what counts).
constexpr double kMovingStep = 0.05;
// Scans kept for differencing, at most (5 Hz: 2.4 s).
constexpr size_t kMaxFrames = 12;
// Echoes farther than this (m) from the scanner are not compared: nothing
// there can reach the robot within the field's horizons.
constexpr double kNear = 6.0;
// The sine of the smallest angle between a beam and the surface it meets
// for an echo farther than kGrazingFrom (m) to be compared (10°). Nearer,
// a person's edge is such a surface too.
constexpr double kGrazing = 0.17;
constexpr double kGrazingFrom = 3.0;
// A surface's direction at an echo is fitted to the echoes of the beams
// within kTangentBeams of it that lie within kTangentReach (m): a wider
// base than the two neighbours, whose noise at near range is as large as
// their spacing.
constexpr int kTangentBeams = 8;
constexpr double kTangentReach = 0.2;
// Neighbouring moving echoes farther apart than this (m) are two things.
constexpr double kGroupGap = 0.3;
// Two velocities of a group that differ by more than this (m/s) are no
// course to follow.
constexpr double kCourseAgree = 0.5;
// How near (m, beyond the margin) a predicted course may pass the body
// before it counts as meeting it: what its velocity's error makes of it.
constexpr double kCourseSlack = 0.1;
// The time step of a predicted course (s).
constexpr double kPredictStep = 0.1;
// Moving echoes remembered, at most (a few people over kMemory).
constexpr size_t kMaxEchoes = 2048;
}  // namespace

FieldConfig FieldConfigFrom(const RobotModel& m) {
  FieldConfig c;
  c.on = m.field != 0;
  c.margin = m.field_margin;
  c.side = m.field_side;
  c.reaction = m.field_reaction;
  c.hold = m.field_hold;
  c.moving = m.field_moving_speed;
  c.noise = m.scanner_noise;
  c.timeout = m.stall_timeout;
  c.accel = m.max_accel;
  // The vehicle brakes at max_decel (the simulator's default 1.5 x max_accel,
  // docs/SIMULATOR.md); the field never asks for more.
  auto it = m.parameters.find("max_decel");
  c.brake = it != m.parameters.end() && std::isfinite(it->second) && it->second > 0
                ? std::max(it->second, m.max_accel)
                : 1.5 * m.max_accel;
  const double front = FrontOffset(m);
  c.front = front;
  c.rear = m.robot_length - front;
  c.half_width = m.robot_width / 2;
  return c;
}

double StopDistance(const FieldConfig& c, double v) {
  v = std::abs(v);
  return v * c.reaction + v * v / (2 * c.brake) + c.margin;
}

double AllowedSpeed(const FieldConfig& c, double free) {
  const double room = free - c.margin;
  if (room <= 0) return 0;
  // v t + v^2 / 2a = room
  const double t = c.reaction, a = c.brake;
  return a * (-t + std::sqrt(t * t + 2 * room / a));
}

namespace {
bool Under(const FieldConfig& c, double side, double x, double y) {
  return x <= c.front + side && x >= -c.rear - side && std::abs(y) <= c.half_width + side;
}
}  // namespace

double FreeTravel(const FieldConfig& c, std::span<const FieldPoint> points, double curvature,
                  int dir, double reach) {
  if (dir == 0 || reach <= 0) return reach;
  const double sgn = dir > 0 ? 1.0 : -1.0;
  const double lead = dir > 0 ? c.front : c.rear;  // the body's end that leads
  const double w = c.half_width + c.side;
  // Farthest a point can be from the reference point and still be reached.
  const double far = reach + std::hypot(std::max(c.front, c.rear) + c.side, w);
  double free = reach;
  for (const FieldPoint& p : points) {
    if (std::hypot(p.x, p.y) > far) continue;
    // Beside the body already (under the widening only): it counts when the
    // body itself would reach it.
    const double side = Under(c, c.side, p.x, p.y) ? 0.0 : c.side;
    if (Under(c, 0, p.x, p.y)) return 0;
    if (std::abs(curvature) < kStraight) {
      // Straight: the leading edge meets the point after x - lead.
      if (std::abs(p.y) > c.half_width + side) continue;
      const double ahead = sgn * p.x - lead - side;
      if (ahead >= 0) free = std::min(free, ahead);
      continue;
    }
    // On an arc: the body turns about the centre (0, 1/k); test the point in
    // the body's frame at each step of travel up to what is already free.
    const double k = curvature;
    const double cy = 1 / k;
    const double r = std::hypot(p.x, p.y - cy);
    const double outer = std::hypot(std::max(c.front, c.rear) + side, std::abs(cy) + w);
    const double inner = std::max(0.0, std::abs(cy) - w);
    if (r > outer || (r < inner && std::abs(cy) > w)) continue;
    for (double s = kSweepStep; s < free; s += kSweepStep) {
      const double phi = k * sgn * s;
      // The point in the frame of the body after it turned by phi about the
      // centre: rotate by -phi about (0, cy).
      const double dx = p.x, dy = p.y - cy;
      const double cs = std::cos(phi), sn = std::sin(phi);
      const double bx = cs * dx + sn * dy;
      const double by = -sn * dx + cs * dy + cy;
      if (Under(c, side, bx, by)) {
        free = s;
        break;
      }
    }
  }
  return free;
}

namespace {
// Distance from (x, y) in the body's frame to the footprint (0 under it).
double ToFootprint(const FieldConfig& c, double x, double y) {
  const double dx = std::max({-c.rear - x, 0.0, x - c.front});
  const double dy = std::max(std::abs(y) - c.half_width, 0.0);
  return std::hypot(dx, dy);
}
}  // namespace

bool SwingMeets(const FieldConfig& c, std::span<const FieldPoint> points, double swing) {
  if (!(std::abs(swing) > kSwingStep / 2)) return false;
  const double far = std::hypot(std::max(c.front, c.rear), c.half_width) + c.margin;
  const int steps = static_cast<int>(std::ceil(std::abs(swing) / kSwingStep));
  for (const FieldPoint& p : points) {
    if (std::hypot(p.x, p.y) > far) continue;
    // A point already within the margin counts when the swing brings the
    // body nearer to it (one it swings away from does not hold the joint).
    const double d0 = ToFootprint(c, p.x, p.y);
    for (int i = 1; i <= steps; ++i) {
      // The point in the frame of the body turned by phi: rotate by -phi.
      const double phi = swing * i / steps;
      const double cs = std::cos(phi), sn = std::sin(phi);
      const double d = ToFootprint(c, cs * p.x + sn * p.y, -sn * p.x + cs * p.y);
      if (d <= c.margin && (d0 > c.margin || d < d0 - kSwingCloser)) return true;
    }
  }
  return false;
}

double MovingAllowedSpeed(const FieldConfig& c, std::span<const MovingEcho> moving,
                          double curvature, int dir, double reach, double now, double* nearest) {
  double d_near = std::numeric_limits<double>::infinity();
  double lim = std::numeric_limits<double>::infinity();
  const double sgn = dir >= 0 ? 1.0 : -1.0;
  const int steps = dir == 0 ? 0 : static_cast<int>(std::ceil(std::max(0.0, reach) / kMovingStep));
  for (const MovingEcho& e : moving) {
    if (now - e.stamp > MovingEchoes::kMemory) continue;
    const FieldPoint& p = e.at;
    double d = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= steps && d > 0; ++i) {
      const double s = std::min(reach, i * kMovingStep);
      double bx = p.x - sgn * s, by = p.y;
      if (std::abs(curvature) >= kStraight) {
        const double k = curvature, cy = 1 / k, phi = k * sgn * s;
        const double dx = p.x, dy = p.y - cy;
        const double cs = std::cos(phi), sn = std::sin(phi);
        bx = cs * dx + sn * dy;
        by = -sn * dx + cs * dy + cy;
      }
      d = std::min(d, ToFootprint(c, bx, by));
    }
    d_near = std::min(d_near, d);
    if (!(c.moving > 0)) continue;
    // moving · (reaction + age + v / brake) + margin <= d
    const double t = (d - c.margin) / c.moving - c.reaction - std::max(0.0, now - e.stamp);
    lim = std::min(lim, t > 0 ? c.brake * t : 0.0);
  }
  if (nearest != nullptr) *nearest = d_near;
  return lim;
}

namespace {
// The direction (a unit vector) of the surface at echo i of a scan
// (`ranges`, `at` its echoes' places, `beam` the beam's direction): the
// principal axis of the echoes near it. Both neighbours (i - 1, i + 1)
// must be echoes.
FieldPoint Tangent(std::span<const double> ranges, double max_range, std::span<const FieldPoint> at,
                   int i, double beam) {
  const int n = static_cast<int>(ranges.size());
  double sx = 0, sy = 0;
  int count = 0;
  auto near = [&](int j) {
    return j >= 0 && j < n && ranges[j] < max_range &&
           std::hypot(at[j].x - at[i].x, at[j].y - at[i].y) <= kTangentReach;
  };
  for (int j = i - kTangentBeams; j <= i + kTangentBeams; ++j) {
    if (!near(j)) continue;
    sx += at[j].x;
    sy += at[j].y;
    ++count;
  }
  if (count < 2) {
    // Its neighbours are far off: the surface met so slantwise that they
    // lie far apart along it, or no surface. Through them, as far as they
    // go; across the beam when they coincide.
    const double tx = at[i + 1].x - at[i - 1].x, ty = at[i + 1].y - at[i - 1].y;
    const double tl = std::hypot(tx, ty);
    return tl > 0 ? FieldPoint{tx / tl, ty / tl} : FieldPoint{-std::sin(beam), std::cos(beam)};
  }
  const double mx = sx / count, my = sy / count;
  double xx = 0, xy = 0, yy = 0;
  for (int j = i - kTangentBeams; j <= i + kTangentBeams; ++j) {
    if (!near(j)) continue;
    const double dx = at[j].x - mx, dy = at[j].y - my;
    xx += dx * dx;
    xy += dx * dy;
    yy += dy * dy;
  }
  const double phi = 0.5 * std::atan2(2 * xy, xx - yy);
  return {std::cos(phi), std::sin(phi)};
}
}  // namespace

void EchoMemory::Add(const Pose& origin, std::span<const double> ranges, double max_range,
                     double first, double step, double stamp, const Pose& robot,
                     std::span<const FieldPoint> moving) {
  if (stamp <= last_stamp_) return;
  last_stamp_ = stamp;
  auto key = [](double x, double y) {
    const auto ix = static_cast<int64_t>(std::floor(x / kCell)),
               iy = static_cast<int64_t>(std::floor(y / kCell));
    return static_cast<int64_t>((static_cast<uint64_t>(static_cast<uint32_t>(ix)) << 32) |
                                static_cast<uint32_t>(iy));
  };
  for (size_t i = 0; i < ranges.size(); ++i) {
    const double r = ranges[i];
    if (!std::isfinite(r) || r < 0) continue;
    const double a = origin.h + first + static_cast<double>(i) * step;
    const double c = std::cos(a), sn = std::sin(a);
    if (!(r < max_range) || !(r <= kSeenRange + 1.0)) continue;
    const FieldPoint p{origin.x + r * c, origin.y + r * sn};
    if (std::hypot(p.x - robot.x, p.y - robot.y) > kSeenRange) continue;
    if (std::any_of(moving.begin(), moving.end(), [&](const FieldPoint& m) {
          return std::hypot(m.x - p.x, m.y - p.y) < kMovingGap;
        }))
      continue;
    cells_[key(p.x, p.y)] = {p, stamp};
  }
  for (auto it = cells_.begin(); it != cells_.end();) {
    const Echo& e = it->second;
    if (e.stamp < stamp - kMemory || std::hypot(e.at.x - robot.x, e.at.y - robot.y) > kKeepRange) {
      it = cells_.erase(it);
    } else {
      ++it;
    }
  }
}

void EchoMemory::Behind(const Pose& origin, std::vector<FieldPoint>* out) const {
  const double ch = std::cos(origin.h), sh = std::sin(origin.h);
  for (const auto& [key, e] : cells_) {
    if ((e.at.x - origin.x) * ch + (e.at.y - origin.y) * sh < kViewEdge) out->push_back(e.at);
  }
}

void EchoMemory::ForgetUnder(const Pose& robot, double front, double rear, double half_width) {
  const double ch = std::cos(robot.h), sh = std::sin(robot.h);
  for (auto it = cells_.begin(); it != cells_.end();) {
    const double dx = it->second.at.x - robot.x, dy = it->second.at.y - robot.y;
    const double ax = ch * dx + sh * dy, ay = -sh * dx + ch * dy;
    if (ax < front && ax > -rear && std::abs(ay) < half_width) {
      it = cells_.erase(it);
    } else {
      ++it;
    }
  }
}

void MovingEchoes::Clear() {
  frames_.clear();
  echoes_.clear();
  groups_.clear();
}

bool MovingEchoes::StandsAt(const Frame& f, FieldPoint p, double tol) {
  const double dx = p.x - f.origin.x, dy = p.y - f.origin.y;
  const double rho = std::hypot(dx, dy);
  const double j = (WrapAngle(std::atan2(dy, dx) - f.origin.h) - f.first) / f.step;
  const int m = static_cast<int>(f.ranges.size());
  if (j < -0.5 || j > m - 0.5) return false;
  const double r = f.ranges[static_cast<int>(std::lround(j))];
  return r < f.max_range && std::abs(r - rho) <= tol;
}

void MovingEchoes::Add(const Pose& origin, std::span<const double> ranges, double max_range,
                       double first, double step, double stamp, double noise) {
  if (!frames_.empty() && stamp <= frames_.back().stamp) return;  // not a new scan
  if (step <= 0) return;
  Frame f;
  f.origin = origin;
  f.ranges.assign(ranges.begin(), ranges.end());
  f.max_range = max_range;
  f.first = first;
  f.step = step;
  f.stamp = stamp;
  frames_.push_back(std::move(f));
  while (frames_.size() > kMaxFrames) frames_.pop_front();
  const Frame& now = frames_.back();
  // What the noise cannot explain (m): of the range, and between an echo
  // and an older one near it.
  const double tol = 0.06 + 3 * std::max(0.0, noise);
  // The newest scan at least kWindow older; right after start the oldest
  // one kMinWindow older will do.
  const Frame* ref = nullptr;
  for (const Frame& g : frames_) {
    if (g.stamp <= stamp - kWindow + 1e-9) ref = &g;
  }
  if (ref == nullptr && frames_.front().stamp <= stamp - kMinWindow + 1e-9) ref = &frames_.front();
  if (ref == nullptr) return;
  const int n = static_cast<int>(now.ranges.size());
  const int m = static_cast<int>(ref->ranges.size());
  std::vector<FieldPoint> at(n);
  std::vector<char> moved(n, 0);
  for (int i = 0; i < n; ++i) {
    const double r = now.ranges[i];
    if (!(r < now.max_range)) continue;
    const double a = now.origin.h + now.first + i * now.step;
    at[i] = {now.origin.x + r * std::cos(a), now.origin.y + r * std::sin(a)};
  }
  for (int i = 1; i + 1 < n; ++i) {
    const double r = now.ranges[i];
    if (!(r < kNear) || !(now.ranges[i - 1] < now.max_range) ||
        !(now.ranges[i + 1] < now.max_range)) {
      continue;
    }
    const FieldPoint p = at[i];
    // A surface the beam meets at a grazing angle (a wall along the way,
    // far off) shifts its echoes along itself with the smallest turn: not
    // something moving.
    const double a = now.origin.h + now.first + i * now.step;
    const FieldPoint t = Tangent(now.ranges, now.max_range, at, i, a);
    if (r > kGrazingFrom && std::abs(t.x * std::sin(a) - t.y * std::cos(a)) < kGrazing) continue;
    const double dx = p.x - ref->origin.x, dy = p.y - ref->origin.y;
    const double rho = std::hypot(dx, dy);
    // Nor is a surface the older beams met edge-on (the wall beside a door,
    // seen from the doorway): they skim past it and go further, which says
    // nothing of whether it stood there.
    if (rho > 0 && std::abs(t.x * dy - t.y * dx) < kGrazing * rho) continue;
    const double beta = WrapAngle(std::atan2(dy, dx) - ref->origin.h);
    const double j = (beta - ref->first) / ref->step;
    if (j < -0.5 || j > m - 0.5) continue;  // the older scan did not look there
    // The older beams toward the echo all went further (free space then),
    // and none of the older echoes lies near it.
    const int jc = static_cast<int>(std::lround(j));
    const int w = 1 + static_cast<int>(std::ceil(tol / std::max(rho, 0.1) / ref->step));
    bool free = true;
    for (int k = std::max(0, jc - w); k <= std::min(m - 1, jc + w) && free; ++k) {
      const double rk = ref->ranges[k];
      if (!(rk < ref->max_range)) continue;  // no echo: free as far as it reached
      if (std::abs(k - jc) <= 1 && rk <= rho + tol) free = false;
      const double b = ref->origin.h + ref->first + k * ref->step;
      const double qx = ref->origin.x + rk * std::cos(b), qy = ref->origin.y + rk * std::sin(b);
      if (std::hypot(qx - p.x, qy - p.y) < tol) free = false;
    }
    moved[i] = free;
  }
  std::vector<FieldPoint> fresh;
  std::vector<int> group_of;  // per fresh echo
  std::vector<Group> groups;
  for (int i = 0; i < n; ++i) {
    if (!(moved[i] && ((i > 0 && moved[i - 1]) || (i + 1 < n && moved[i + 1])))) continue;
    // A new group where the last echo was another beam's or far off.
    if (fresh.empty() || !moved[i - 1] ||
        std::hypot(at[i].x - fresh.back().x, at[i].y - fresh.back().y) > kGroupGap) {
      groups.push_back({});
    }
    fresh.push_back(at[i]);
    group_of.push_back(static_cast<int>(groups.size()) - 1);
  }
  // Each group's centre, and its velocity from the nearest group of the
  // last scan it could have come from (smoothed: one scan's centre shifts
  // with what the scanner sees of it).
  std::vector<int> count(groups.size(), 0);
  for (size_t k = 0; k < fresh.size(); ++k) {
    Group& g = groups[group_of[k]];
    g.centre.x += fresh[k].x;
    g.centre.y += fresh[k].y;
    ++count[group_of[k]];
  }
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    Group& g = groups[gi];
    g.centre = {g.centre.x / count[gi], g.centre.y / count[gi]};
    g.stamp = stamp;
    const Group* from = nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (const Group& h : groups_) {
      const double dt = stamp - h.stamp;
      const double d = std::hypot(g.centre.x - h.centre.x, g.centre.y - h.centre.y);
      if (dt > 0 && dt <= kWindow + 1e-9 && d <= kFastest * dt && d < best) {
        best = d;
        from = &h;
      }
    }
    if (from == nullptr) continue;
    // A course is known from the third sighting on (two velocities that
    // agree); one jump of a centre is not a course.
    const double dt = stamp - from->stamp;
    const FieldPoint v{(g.centre.x - from->centre.x) / dt, (g.centre.y - from->centre.y) / dt};
    g.velocity = from->seen > 0
                     ? FieldPoint{0.5 * (v.x + from->velocity.x), 0.5 * (v.y + from->velocity.y)}
                     : v;
    g.seen = from->seen + 1;
    g.tracked =
        g.seen >= 2 && std::hypot(v.x - from->velocity.x, v.y - from->velocity.y) <= kCourseAgree;
  }
  Forget(now, fresh, tol);
  for (size_t k = 0; k < fresh.size() && echoes_.size() < kMaxEchoes; ++k) {
    const Group& g = groups[group_of[k]];
    echoes_.push_back({fresh[k], stamp, g.velocity, g.tracked});
  }
  // Groups not seen again this scan are kept a little (a scan may miss one).
  std::erase_if(groups_, [&](const Group& h) { return stamp - h.stamp > kWindow; });
  groups_.insert(groups_.end(), groups.begin(), groups.end());
}

double MeetingHorizon(const FieldConfig& c, double speed) {
  const double v = std::abs(speed);
  const double length = c.front + c.rear;
  return v * MovingEchoes::kPredictMax <= length
             ? MovingEchoes::kPredictMax
             : std::min(MovingEchoes::kPredictMax, MovingEchoes::kPredict + length / v);
}

double PredictedMeeting(const FieldConfig& c, std::span<const MovingEcho> moving, double speed,
                        double curvature, double now, double horizon) {
  double first = std::numeric_limits<double>::infinity();
  for (const MovingEcho& e : moving) {
    if (!e.tracked) continue;
    const double age = std::max(0.0, now - e.stamp);
    for (double t = 0; t <= horizon + 1e-9 && t < first; t += kPredictStep) {
      // The echo then, and the body after travelling speed · t.
      const double px = e.at.x + e.velocity.x * (age + t), py = e.at.y + e.velocity.y * (age + t);
      const double s = speed * t;
      double bx = px - s, by = py;
      if (std::abs(curvature) >= kStraight) {
        const double k = curvature, cy = 1 / k, phi = k * s;
        const double dy = py - cy;
        const double cs = std::cos(phi), sn = std::sin(phi);
        bx = cs * px + sn * dy;
        by = -sn * px + cs * dy + cy;
      }
      if (ToFootprint(c, bx, by) <= c.margin + kCourseSlack) first = t;
    }
  }
  return first;
}

void MovingEchoes::Forget(const Frame& now, std::span<const FieldPoint> fresh, double tol) {
  // A remembered echo goes when it is too old; when this scan saw it move
  // on (a fresh echo within reach of it: the same person, seen again); or
  // when something stands at its place now (it stopped there, and is an
  // obstacle like any other). Its place seen free is not enough: it walked
  // somewhere, perhaps out of view.
  std::erase_if(echoes_, [&](const MovingEcho& e) {
    const double age = now.stamp - e.stamp;
    if (age > (e.tracked ? kTrackedMemory : kMemory)) return true;
    const double reach = kFastest * age + tol;
    for (const FieldPoint& q : fresh) {
      if (std::hypot(q.x - e.at.x, q.y - e.at.y) <= reach) return true;
    }
    return StandsAt(now, e.at, tol);
  });
}

}  // namespace ilmr::hal
