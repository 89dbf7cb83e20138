// Ray casting for the simulated laser scanner (see scanner.h).
#include "simulator/scanner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace ilmr::sim {

double CastRay(Vec2 origin, double angle, std::span<const Segment> segments,
               std::span<const Circle> circles, double max_range) {
  const Vec2 dir{std::cos(angle), std::sin(angle)};
  double best = max_range;
  for (const Segment& s : segments) {
    if (auto t = RaySegment(origin, dir, s); t && *t < best) best = *t;
  }
  for (const Circle& c : circles) {
    if (auto t = RayCircle(origin, dir, c.center, c.radius); t && *t < best) best = *t;
  }
  return best;
}

SegmentIndex::SegmentIndex(std::vector<Segment> segments) : segments_(std::move(segments)) {
  seen_.assign(segments_.size(), 0);
  if (segments_.empty()) return;
  double x1 = -1e300, y1 = -1e300;
  x0_ = y0_ = 1e300;
  for (const Segment& s : segments_) {
    x0_ = std::min({x0_, s.a.x, s.b.x});
    y0_ = std::min({y0_, s.a.y, s.b.y});
    x1 = std::max({x1, s.a.x, s.b.x});
    y1 = std::max({y1, s.a.y, s.b.y});
  }
  x0_ -= 2 * kPad;
  y0_ -= 2 * kPad;
  x1 += 2 * kPad;
  y1 += 2 * kPad;
  // Cells half the side of one segment's share of the area (measured best in
  // the office world), no smaller than 0.25 m, at most 256 a side.
  const double w = x1 - x0_, h = y1 - y0_;
  const double n = static_cast<double>(segments_.size());
  cell_ = std::max({0.25, 0.5 * std::sqrt(w * h / std::max(1.0, n)), std::max(w, h) / 256});
  nx_ = std::max(1, static_cast<int>(std::ceil(w / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil(h / cell_)));
  std::vector<std::vector<uint32_t>> cells(static_cast<size_t>(nx_) * ny_);
  auto clampx = [&](double x) {
    return std::clamp(static_cast<int>(std::floor((x - x0_) / cell_)), 0, nx_ - 1);
  };
  auto clampy = [&](double y) {
    return std::clamp(static_cast<int>(std::floor((y - y0_) / cell_)), 0, ny_ - 1);
  };
  for (uint32_t i = 0; i < segments_.size(); ++i) {
    const Segment& s = segments_[i];
    const int cx0 = clampx(std::min(s.a.x, s.b.x) - kPad),
              cx1 = clampx(std::max(s.a.x, s.b.x) + kPad);
    const int cy0 = clampy(std::min(s.a.y, s.b.y) - kPad),
              cy1 = clampy(std::max(s.a.y, s.b.y) + kPad);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) cells[static_cast<size_t>(cy) * nx_ + cx].push_back(i);
  }
  start_.reserve(cells.size() + 1);
  for (const auto& c : cells) {
    start_.push_back(static_cast<uint32_t>(items_.size()));
    items_.insert(items_.end(), c.begin(), c.end());
  }
  start_.push_back(static_cast<uint32_t>(items_.size()));
}

namespace {

// A division-free pre-test of RaySegment(origin, dir, s) < best: false only
// when RaySegment would miss or return t >= best (its t = c/den and u =
// v/den, compared here through products with margins far above rounding),
// so skipping those segments leaves the nearest distance bit for bit.
inline bool MayHit(Vec2 origin, Vec2 dir, const Segment& s, double best) {
  const Vec2 e = s.b - s.a;
  double den = Cross(dir, e);
  if (std::abs(den) < 1e-12) return false;  // RaySegment's own parallel test
  const Vec2 w = s.a - origin;
  double c = Cross(w, e), v = Cross(w, dir);
  if (den < 0) den = -den, c = -c, v = -v;  // the same quotients
  constexpr double kTiny = 1e-300, kMargin = 1 + 1e-9;
  if (c < -kTiny * den || v < -kTiny * den) return false;  // t < 0 or u < 0
  if (v > den * kMargin) return false;                     // u > 1
  if (c > best * den * kMargin) return false;              // t > best
  return true;
}

}  // namespace

// Amanatides & Woo's grid walk from where the ray enters the grid.
double SegmentIndex::Nearest(Vec2 origin, Vec2 dir, double best) const {
  if (segments_.empty()) return best;
  if (++ray_ == 0) {  // the stamps wrapped: forget them
    std::fill(seen_.begin(), seen_.end(), 0);
    ray_ = 1;
  }
  const double x1 = x0_ + nx_ * cell_, y1 = y0_ + ny_ * cell_;
  // Clip the ray [0, best] to the grid's box (slabs).
  double t0 = 0, t1 = best;
  const double o[2] = {origin.x, origin.y}, d[2] = {dir.x, dir.y};
  const double lo[2] = {x0_, y0_}, hi[2] = {x1, y1};
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (o[k] < lo[k] || o[k] > hi[k]) return best;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return best;
  const double px = origin.x + t0 * dir.x, py = origin.y + t0 * dir.y;
  int cx = std::clamp(static_cast<int>(std::floor((px - x0_) / cell_)), 0, nx_ - 1);
  int cy = std::clamp(static_cast<int>(std::floor((py - y0_) / cell_)), 0, ny_ - 1);
  const int sx = dir.x > 0 ? 1 : (dir.x < 0 ? -1 : 0);
  const int sy = dir.y > 0 ? 1 : (dir.y < 0 ? -1 : 0);
  const double inf = std::numeric_limits<double>::infinity();
  // t at which the ray crosses the next vertical / horizontal cell line.
  auto next_line = [&](int c, int step, double org, double dd, double base) {
    if (step == 0) return inf;
    const double edge = base + (c + (step > 0 ? 1 : 0)) * cell_;
    return (edge - org) / dd;
  };
  double tx = next_line(cx, sx, origin.x, dir.x, x0_);
  double ty = next_line(cy, sy, origin.y, dir.y, y0_);
  const double dtx = sx != 0 ? cell_ / std::abs(dir.x) : inf;
  const double dty = sy != 0 ? cell_ / std::abs(dir.y) : inf;
  for (;;) {
    const size_t c = static_cast<size_t>(cy) * nx_ + cx;
    for (uint32_t k = start_[c]; k < start_[c + 1]; ++k) {
      const uint32_t i = items_[k];
      if (seen_[i] == ray_) continue;
      seen_[i] = ray_;
      if (!MayHit(origin, dir, segments_[i], best)) continue;
      if (auto t = RaySegment(origin, dir, segments_[i]); t && *t < best) best = *t;
    }
    const double exit = std::min(tx, ty);
    // Nothing in a later cell can be nearer than this cell's exit.
    if (best < exit - kPad || exit > t1 + kPad) return best;
    if (tx < ty) {
      cx += sx;
      tx += dtx;
      if (cx < 0 || cx >= nx_) return best;
    } else {
      cy += sy;
      ty += dty;
      if (cy < 0 || cy >= ny_) return best;
    }
  }
}

double CastRay(Vec2 origin, double angle, const SegmentIndex& index,
               std::span<const Circle> circles, double max_range) {
  const Vec2 dir{std::cos(angle), std::sin(angle)};
  double best = index.Nearest(origin, dir, max_range);
  for (const Circle& c : circles) {
    if (auto t = RayCircle(origin, dir, c.center, c.radius); t && *t < best) best = *t;
  }
  return best;
}

namespace {

double CastDir(Vec2 origin, Vec2 dir, std::span<const Segment> segments,
               std::span<const Circle> circles, double max_range) {
  double best = max_range;
  for (const Segment& s : segments) {
    if (auto t = RaySegment(origin, dir, s); t && *t < best) best = *t;
  }
  for (const Circle& c : circles) {
    if (auto t = RayCircle(origin, dir, c.center, c.radius); t && *t < best) best = *t;
  }
  return best;
}

double CastDir(Vec2 origin, Vec2 dir, const SegmentIndex& index, std::span<const Circle> circles,
               double max_range) {
  double best = index.Nearest(origin, dir, max_range);
  for (const Circle& c : circles) {
    if (auto t = RayCircle(origin, dir, c.center, c.radius); t && *t < best) best = *t;
  }
  return best;
}

// The beams' directions from a heading: cos/sin of (heading + beam angle),
// computed as CastRay computes them, and kept for the next scan from the
// same heading, bit for bit (a robot standing or driving straight scans
// from one heading again and again): the 361 cos/sin pairs are then not
// recomputed, and every range stays the one a ray cast on its own gives.
// (Turning precomputed beam directions by a new heading would move every
// range in its last bits; the seed's traces and recorded runs are kept.)
using BeamDirs = std::array<Vec2, hal::LaserScan::kBeams>;
const BeamDirs& BeamDirections(double heading) {
  thread_local BeamDirs dirs;
  thread_local uint64_t cached_bits = 0;
  thread_local bool cached = false;
  uint64_t bits = 0;
  std::memcpy(&bits, &heading, sizeof bits);
  if (cached && bits == cached_bits) return dirs;
  for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
    const double angle = heading + hal::LaserScan::BeamAngle(i);
    dirs[static_cast<size_t>(i)] = {std::cos(angle), std::sin(angle)};
  }
  cached_bits = bits;
  cached = true;
  return dirs;
}

template <class Segments>
hal::LaserScan ScanWith(const hal::Pose& origin, const Segments& segments,
                        std::span<const Circle> circles, double max_range, double sigma, Rng* noise,
                        std::span<const Segment> reflectors) {
  hal::LaserScan scan;
  scan.max_range = max_range;
  scan.origin = origin;
  const Vec2 o{origin.x, origin.y};
  const BeamDirs& dirs = BeamDirections(origin.h);
  for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
    // The beam's direction once for both casts (BeamDirections).
    const Vec2 dir = dirs[static_cast<size_t>(i)];
    double r = CastDir(o, dir, segments, circles, max_range);
    float intensity = r < max_range ? kPlainIntensity : 0.0f;
    if (!reflectors.empty() && r < max_range &&
        CastDir(o, dir, reflectors, {}, max_range) <= r + 1e-9) {
      intensity = kReflectorIntensity;
    }
    scan.intensity[static_cast<size_t>(i)] = intensity;
    if (r < max_range && noise != nullptr && sigma > 0) {
      r = std::clamp(r + noise->Normal(0, sigma), 0.0, max_range);
    }
    scan.ranges[static_cast<size_t>(i)] = r;
  }
  return scan;
}

}  // namespace

hal::LaserScan Scan(const hal::Pose& origin, std::span<const Segment> segments,
                    std::span<const Circle> circles, double max_range, double sigma, Rng* noise,
                    std::span<const Segment> reflectors) {
  return ScanWith(origin, segments, circles, max_range, sigma, noise, reflectors);
}

hal::LaserScan Scan(const hal::Pose& origin, const SegmentIndex& segments,
                    std::span<const Circle> circles, double max_range, double sigma, Rng* noise,
                    std::span<const Segment> reflectors) {
  return ScanWith(origin, segments, circles, max_range, sigma, noise, reflectors);
}

}  // namespace ilmr::sim
