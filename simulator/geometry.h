// Planar geometry of the simulator, as pure functions: vectors, segments, ray
// casts against segments and circles, and the overlap of the robot's
// rectangular footprint with a segment. No state, no world, testable alone.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace ilmr::sim {

struct Vec2 {
  double x = 0;
  double y = 0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.y + b.y};
}
inline Vec2 operator-(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
inline Vec2 operator*(double k, Vec2 a) {
  return {k * a.x, k * a.y};
}
inline double Dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
inline double Cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}
inline double Norm(Vec2 a) {
  return std::hypot(a.x, a.y);
}

struct Segment {
  Vec2 a;
  Vec2 b;
  double Length() const { return Norm(b - a); }
};

// Distance along the ray from `origin` in unit direction `dir` to `s`, or
// nullopt when the ray misses it.
inline std::optional<double> RaySegment(Vec2 origin, Vec2 dir, const Segment& s) {
  const Vec2 e = s.b - s.a;
  const double den = Cross(dir, e);
  if (std::abs(den) < 1e-12) return std::nullopt;
  const Vec2 w = s.a - origin;
  const double t = Cross(w, e) / den;
  const double u = Cross(w, dir) / den;
  if (t < 0 || u < 0 || u > 1) return std::nullopt;
  return t;
}

// Distance along the ray to a circle of radius r at c, or nullopt.
inline std::optional<double> RayCircle(Vec2 origin, Vec2 dir, Vec2 c, double r) {
  const Vec2 w = c - origin;
  const double along = Dot(w, dir);
  const double d2 = Dot(w, w) - along * along;
  if (d2 > r * r) return std::nullopt;
  const double half = std::sqrt(r * r - d2);
  const double t = along - half >= 0 ? along - half : along + half;
  if (t < 0) return std::nullopt;
  return t;
}

// Whether segments p and q share a point.
inline bool SegmentsIntersect(const Segment& p, const Segment& q) {
  const Vec2 r = p.b - p.a, s = q.b - q.a;
  const double den = Cross(r, s);
  const Vec2 w = q.a - p.a;
  if (std::abs(den) < 1e-12) {
    // Parallel: they meet only when collinear and overlapping.
    if (std::abs(Cross(w, r)) > 1e-12) return false;
    const double rr = Dot(r, r);
    if (rr == 0) return Norm(w) < 1e-12;
    const double t0 = Dot(w, r) / rr, t1 = Dot(q.b - p.a, r) / rr;
    return std::max(t0, t1) >= 0 && std::min(t0, t1) <= 1;
  }
  const double t = Cross(w, s) / den, u = Cross(w, r) / den;
  return t >= 0 && t <= 1 && u >= 0 && u <= 1;
}

// A rectangle: centre, heading of its length axis, half length and width.
struct Rect {
  Vec2 center;
  double h = 0;
  double half_length = 0;
  double half_width = 0;

  std::array<Vec2, 4> Corners() const {
    const Vec2 ax{std::cos(h), std::sin(h)}, ay{-std::sin(h), std::cos(h)};
    const Vec2 l = half_length * ax, w = half_width * ay;
    return {center + l + w, center - l + w, center - l - w, center + l - w};
  }
  std::array<Segment, 4> Edges() const {
    const auto c = Corners();
    return {Segment{c[0], c[1]}, Segment{c[1], c[2]}, Segment{c[2], c[3]}, Segment{c[3], c[0]}};
  }
  bool Contains(Vec2 p) const {
    const Vec2 d = p - center;
    const double lx = d.x * std::cos(h) + d.y * std::sin(h);
    const double ly = -d.x * std::sin(h) + d.y * std::cos(h);
    return std::abs(lx) <= half_length && std::abs(ly) <= half_width;
  }
};

// Whether segment s touches the rectangle (crosses an edge or lies inside).
inline bool RectTouchesSegment(const Rect& r, const Segment& s) {
  if (r.Contains(s.a) || r.Contains(s.b)) return true;
  for (const Segment& e : r.Edges()) {
    if (SegmentsIntersect(e, s)) return true;
  }
  return false;
}

// Distance from p to segment s.
inline double PointSegmentDistance(Vec2 p, const Segment& s) {
  const Vec2 e = s.b - s.a;
  const double len2 = Dot(e, e);
  double u = len2 > 0 ? Dot(p - s.a, e) / len2 : 0;
  u = std::clamp(u, 0.0, 1.0);
  return Norm(p - (s.a + u * e));
}

// Whether the circle of radius r at c touches the rectangle (overlaps an
// edge or lies inside it).
inline bool RectTouchesCircle(const Rect& rect, Vec2 c, double r) {
  const Vec2 d = c - rect.center;
  const double lx = d.x * std::cos(rect.h) + d.y * std::sin(rect.h);
  const double ly = -d.x * std::sin(rect.h) + d.y * std::cos(rect.h);
  // The nearest point of the rectangle, in its own frame.
  const double ox = std::max(std::abs(lx) - rect.half_length, 0.0);
  const double oy = std::max(std::abs(ly) - rect.half_width, 0.0);
  return ox * ox + oy * oy <= r * r;
}

}  // namespace ilmr::sim
