// Reference path builders and operations (see ref_path.h).
#include "runtime/ref_path.h"

#include <algorithm>
#include <cmath>

namespace ilmr::motion {

double RefPath::MaxAbsCurvature() const {
  double m = 0;
  for (const RefPoint& p : points) m = std::max(m, std::abs(p.curvature));
  return m;
}

Point2 CubicBezier::At(double t) const {
  const double u = 1 - t;
  const double a = u * u * u, b = 3 * t * u * u, c = 3 * t * t * u, d = t * t * t;
  return {a * p[0].x + b * p[1].x + c * p[2].x + d * p[3].x,
          a * p[0].y + b * p[1].y + c * p[2].y + d * p[3].y};
}

Point2 CubicBezier::D1(double t) const {
  const double u = 1 - t;
  const double a = 3 * u * u, b = 6 * u * t, c = 3 * t * t;
  return {a * (p[1].x - p[0].x) + b * (p[2].x - p[1].x) + c * (p[3].x - p[2].x),
          a * (p[1].y - p[0].y) + b * (p[2].y - p[1].y) + c * (p[3].y - p[2].y)};
}

Point2 CubicBezier::D2(double t) const {
  const double u = 1 - t;
  return {6 * u * (p[2].x - 2 * p[1].x + p[0].x) + 6 * t * (p[3].x - 2 * p[2].x + p[1].x),
          6 * u * (p[2].y - 2 * p[1].y + p[0].y) + 6 * t * (p[3].y - 2 * p[2].y + p[1].y)};
}

double CubicBezier::CurvatureAt(double t) const {
  const Point2 d1 = D1(t), d2 = D2(t);
  const double n = std::hypot(d1.x, d1.y);
  if (n < 1e-12) return 0;
  return (d1.x * d2.y - d1.y * d2.x) / (n * n * n);
}

CubicBezier BezierBetween(const Pose2& start, const Pose2& end) {
  const double trajdist = Distance(start, end);
  const double k = kBezierHandle * trajdist;
  return {{{start.x, start.y},
           {start.x + k * std::cos(start.h), start.y + k * std::sin(start.h)},
           {end.x - k * std::cos(end.h), end.y - k * std::sin(end.h)},
           {end.x, end.y}}};
}

namespace {

// Samples of one curve's length table at most.
constexpr int kMaxTablePoints = 200000;

// A count of points (perhaps huge or not finite when a caller's geometry is
// noise) kept within [lo, hi] before it becomes an int: converting a double
// beyond int's range is undefined behaviour.
int ClampedCount(double count, int lo, int hi) {
  if (!(count >= lo)) return lo;
  return count >= hi ? hi : static_cast<int>(count);
}

// Dense samples of t and cumulative length of one curve.
struct LengthTable {
  std::vector<double> t;
  std::vector<double> len;
};

LengthTable Tabulate(const CubicBezier& b, double spacing) {
  const double chord = Distance(b.p[0].x, b.p[0].y, b.p[3].x, b.p[3].y) +
                       Distance(b.p[0].x, b.p[0].y, b.p[1].x, b.p[1].y) +
                       Distance(b.p[2].x, b.p[2].y, b.p[3].x, b.p[3].y);
  const int n = ClampedCount(chord / spacing * 8, 64, kMaxTablePoints);
  LengthTable tab;
  tab.t.reserve(n + 1);
  tab.len.reserve(n + 1);
  Point2 prev = b.At(0);
  double acc = 0;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const Point2 q = b.At(t);
    acc += Distance(prev.x, prev.y, q.x, q.y);
    tab.t.push_back(t);
    tab.len.push_back(acc);
    prev = q;
  }
  return tab;
}

double TAtLength(const LengthTable& tab, double l) {
  auto it = std::lower_bound(tab.len.begin(), tab.len.end(), l);
  if (it == tab.len.begin()) return 0;
  if (it == tab.len.end()) return 1;
  const size_t i = static_cast<size_t>(it - tab.len.begin());
  const double l0 = tab.len[i - 1], l1 = tab.len[i];
  const double f = l1 > l0 ? (l - l0) / (l1 - l0) : 0;
  return tab.t[i - 1] + f * (tab.t[i] - tab.t[i - 1]);
}

RefPoint CurvePoint(const CubicBezier& b, double t, double s, int direction) {
  const Point2 q = b.At(t), d = b.D1(t);
  double theta = std::atan2(d.y, d.x);
  const double kappa = b.CurvatureAt(t);
  if (direction < 0) theta += kPi;
  return {q.x, q.y, WrapAngle(theta), direction < 0 ? -kappa : kappa, s};
}

}  // namespace

RefPath SampleCurves(std::span<const CubicBezier> curves, int direction, double spacing) {
  RefPath path;
  path.direction = direction < 0 ? -1 : 1;
  double s0 = 0;
  for (const CubicBezier& b : curves) {
    const LengthTable tab = Tabulate(b, spacing);
    const double total = tab.len.back();
    if (total < 1e-9) continue;
    const int n = ClampedCount(std::ceil(total / spacing - 1e-9), 1, kMaxPathPoints);
    // Each curve's first point is the previous curve's last one: skip it.
    for (int k = path.points.empty() ? 0 : 1; k <= n; ++k) {
      const double l = total * k / n;
      path.points.push_back(CurvePoint(b, TAtLength(tab, l), s0 + l, path.direction));
    }
    s0 += total;
  }
  return path;
}

RefPath ArcPath(const Pose2& start, double c, double length, int direction, double spacing) {
  RefPath path;
  path.direction = direction < 0 ? -1 : 1;
  length = std::max(0.0, length);
  const int n = ClampedCount(std::ceil(length / spacing - 1e-9), 1, kMaxPathPoints);
  for (int k = 0; k <= n; ++k) {
    const double s = length * k / n;
    const Pose2 p = AdvanceOnArc(start, c, path.direction * s);
    path.points.push_back({p.x, p.y, p.h, c, s});
  }
  return path;
}

RefPath PolylinePath(std::span<const Point2> pts, int direction, double spacing) {
  std::vector<Point2> p;
  for (const Point2& q : pts) {
    if (p.empty() || Distance(p.back().x, p.back().y, q.x, q.y) > 1e-6) p.push_back(q);
  }
  if (p.size() < 2) return RefPath{{}, direction < 0 ? -1 : 1};
  std::vector<double> tangent(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const Point2& a = p[i == 0 ? 0 : i - 1];
    const Point2& b = p[i + 1 == p.size() ? i : i + 1];
    tangent[i] = std::atan2(b.y - a.y, b.x - a.x);
  }
  std::vector<CubicBezier> curves;
  for (size_t i = 0; i + 1 < p.size(); ++i) {
    curves.push_back(
        BezierBetween({p[i].x, p[i].y, tangent[i]}, {p[i + 1].x, p[i + 1].y, tangent[i + 1]}));
  }
  return SampleCurves(curves, direction, spacing);
}

RefPath PolylinePath(std::span<const Point2> pts, std::span<const double> tangents, int direction,
                     double spacing) {
  std::vector<Point2> p;
  std::vector<double> t;
  for (size_t i = 0; i < pts.size() && i < tangents.size(); ++i) {
    if (!p.empty() && Distance(p.back().x, p.back().y, pts[i].x, pts[i].y) <= 1e-6) continue;
    p.push_back(pts[i]);
    t.push_back(tangents[i]);
  }
  if (p.size() < 2) return RefPath{{}, direction < 0 ? -1 : 1};
  std::vector<CubicBezier> curves;
  for (size_t i = 0; i + 1 < p.size(); ++i) {
    // Handles of a circular arc between the two tangents (the driven arc of
    // a turn between two recorded points): (4/3)·tan(Δ/4)·r with r =
    // chord / (2·sin(Δ/2)); chord/3 as Δ → 0. The seed's 0.4·trajdist
    // overshoots the arc's curvature by ~40% on a 0.5 m piece at 1.2 1/m.
    const double chord = Distance(p[i].x, p[i].y, p[i + 1].x, p[i + 1].y);
    const double turn = std::min(std::abs(WrapAngle(t[i + 1] - t[i])), kMaxArcHandleTurn);
    const double k =
        turn < 1e-6 ? chord / 3 : 2.0 / 3.0 * chord * std::tan(turn / 4) / std::sin(turn / 2);
    curves.push_back({{{p[i].x, p[i].y},
                       {p[i].x + k * std::cos(t[i]), p[i].y + k * std::sin(t[i])},
                       {p[i + 1].x - k * std::cos(t[i + 1]), p[i + 1].y - k * std::sin(t[i + 1])},
                       {p[i + 1].x, p[i + 1].y}}});
  }
  return SampleCurves(curves, direction, spacing);
}

PathProgress FindProgress(const RefPath& path, const Pose2& pose, size_t hint, double window) {
  PathProgress pr;
  const size_t n = path.points.size();
  if (n == 0) return pr;
  if (n == 1) {
    pr.deviation = Distance(pose.x, pose.y, path.points[0].x, path.points[0].y);
    pr.passed_end = true;
    return pr;
  }
  hint = std::min(hint, n - 2);
  const double s_hint = path.points[hint].s;
  size_t lo = hint;
  while (lo > 0 && s_hint - path.points[lo].s < 0.5) --lo;
  double best = 1e300;
  for (size_t i = lo; i + 1 < n && path.points[i].s - s_hint <= window; ++i) {
    const RefPoint &a = path.points[i], &b = path.points[i + 1];
    const SegmentProjection sp = ProjectOnSegment(pose.x, pose.y, a.x, a.y, b.x, b.y);
    if (sp.distance < best - 1e-12) {
      best = sp.distance;
      pr.index = i;
      pr.s = a.s + sp.u * (b.s - a.s);
    }
  }
  pr.deviation = best;
  pr.remaining = path.points.back().s - pr.s;
  const RefPoint& e = path.points.back();
  const double th = e.h + (path.direction < 0 ? kPi : 0.0);
  const bool on_last = pr.index + 2 >= n;
  pr.passed_end = on_last && (pose.x - e.x) * std::cos(th) + (pose.y - e.y) * std::sin(th) > 0;
  return pr;
}

double DeviationFrom(const RefPath& path, double x, double y) {
  if (path.points.empty()) return 0;
  double best = Distance(x, y, path.points[0].x, path.points[0].y);
  for (size_t i = 0; i + 1 < path.points.size(); ++i) {
    const RefPoint &a = path.points[i], &b = path.points[i + 1];
    best = std::min(best, ProjectOnSegment(x, y, a.x, a.y, b.x, b.y).distance);
  }
  return best;
}

RefPoint PointAt(const RefPath& path, double s) {
  if (path.points.empty()) return {};
  const auto& pts = path.points;
  if (s <= pts.front().s) return pts.front();
  if (s >= pts.back().s) return pts.back();
  auto it = std::lower_bound(pts.begin(), pts.end(), s,
                             [](const RefPoint& p, double v) { return p.s < v; });
  const RefPoint& b = *it;
  const RefPoint& a = *(it - 1);
  const double f = b.s > a.s ? (s - a.s) / (b.s - a.s) : 0;
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y), WrapAngle(a.h + f * WrapAngle(b.h - a.h)),
          a.curvature + f * (b.curvature - a.curvature), s};
}

RefPath Tail(const RefPath& path, double s) {
  RefPath out{{}, path.direction};
  if (path.points.empty()) return out;
  RefPoint first = PointAt(path, s);
  const double s0 = first.s;
  first.s = 0;
  out.points.push_back(first);
  for (const RefPoint& p : path.points) {
    if (p.s > s0 + 1e-9) out.points.push_back({p.x, p.y, p.h, p.curvature, p.s - s0});
  }
  return out;
}

RefPath TrimEnd(const RefPath& path, double d) {
  RefPath out{{}, path.direction};
  if (path.points.empty()) return out;
  const double end_s = std::max(path.points.front().s, path.points.back().s - std::max(0.0, d));
  for (const RefPoint& p : path.points) {
    if (p.s < end_s - 1e-9) out.points.push_back(p);
  }
  out.points.push_back(PointAt(path, end_s));
  return out;
}

RefPath JoinPaths(const RefPath& first, const RefPath& second) {
  if (first.points.empty()) return second;
  RefPath out = first;
  if (second.points.empty()) return out;
  const RefPoint last = first.points.back();
  const RefPoint& head = second.points.front();
  const double gap = Distance(head.x, head.y, last.x, last.y);
  const bool same = gap < 1e-6;
  const double s0 = last.s - head.s + (same ? 0.0 : gap);
  for (size_t i = same ? 1 : 0; i < second.points.size(); ++i) {
    RefPoint p = second.points[i];
    p.s += s0;
    out.points.push_back(p);
  }
  return out;
}

}  // namespace ilmr::motion
