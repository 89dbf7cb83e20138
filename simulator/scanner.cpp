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
  boxes_.reserve(segments_.size());
  for (const Segment& s : segments_) {
    boxes_.push_back({std::min(s.a.x, s.b.x), std::max(s.a.x, s.b.x), std::min(s.a.y, s.b.y),
                      std::max(s.a.y, s.b.y),
                      std::abs(s.a.x) + std::abs(s.a.y) + std::abs(s.b.x) + std::abs(s.b.y)});
  }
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

// ---- The sweep: each obstacle once per scan, against the beams it can hit.
//
// Per scan, each segment (and circle) is placed once in the scanner's frame:
// the span of beams it can be hit by (a conservative one, padded by a beam)
// and a lower bound on the distance any beam can measure to it. Nearest
// obstacles first, each (beam, obstacle) pair of the span is then cast with
// the brute-force arithmetic (RaySegment, RayCircle on the same beam
// direction) unless the beam already has a hit nearer than the bound. The
// ranges are the brute-force ones bit for bit: the minimum of the same
// distances over a subset that always holds the nearest one, ties (only
// +0/−0 can tie in value but differ in bits) going to the obstacle the
// brute force tests first. An obstacle whose line passes near the scanner
// (where angles and distances are ill-conditioned) is cast against every
// beam without the bound, exactly as the brute force does.

constexpr int kBeams = hal::LaserScan::kBeams;
constexpr double kStep = hal::LaserScan::kStep;
constexpr double kFirst = hal::LaserScan::kFirstAngle;

struct Span {
  int lo = 0, hi = -1;  // beams lo…hi (inclusive)
};

// The beams whose angle relative to the heading lies in [a0, a1] (radians,
// a0 ≤ a1, both within [−π, π] up to rounding), padded by one beam; the
// interval may wrap (a0 > a1 means [a0, π] ∪ [−π, a1]).
void AddSpan(double a0, double a1, Span out[2], int& n) {
  auto beam_lo = [](double a) {
    return std::max(0, static_cast<int>(std::floor((a - kFirst) / kStep)) - 1);
  };
  auto beam_hi = [](double a) {
    return std::min(kBeams - 1, static_cast<int>(std::ceil((a - kFirst) / kStep)) + 1);
  };
  auto add = [&](double lo, double hi) {
    if (hi < kFirst - 2 * kStep || lo > -kFirst + 2 * kStep) return;
    const Span s{beam_lo(std::max(lo, kFirst - 2 * kStep)),
                 beam_hi(std::min(hi, -kFirst + 2 * kStep))};
    if (s.lo <= s.hi) out[n++] = s;
  };
  if (a0 <= a1) {
    add(a0, a1);
  } else {
    add(a0, kPi + 1);
    add(-kPi - 1, a1);
  }
}

// atan2(y, x) within 1e-5 rad (Abramowitz & Stegun 4.4.47 on [0, 1]); the
// spans are padded by a beam (8.7e-3 rad), so this only places obstacles.
double RoughAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (hi == 0) return 0;
  const double z = lo / hi, z2 = z * z;
  double a =
      z * (0.9998660 + z2 * (-0.3302995 + z2 * (0.1801410 + z2 * (-0.0851330 + z2 * 0.0208351))));
  if (ay > ax) a = kPi / 2 - a;
  if (x < 0) a = kPi - a;
  return y < 0 ? -a : a;
}

// The scanner's frame for one scan: origin and heading.
struct Frame {
  Vec2 o;
  double c = 1, s = 0;  // cos and sin of the heading
  Vec2 ToLocal(Vec2 v) const { return {c * v.x + s * v.y, -s * v.x + c * v.y}; }
};

// One obstacle placed for a scan.
struct Placed {
  double bound = 0;     // no beam measures less than this to it (0 when unbounded)
  uint32_t source = 0;  // its place in the brute force's order
  Span spans[2];
  int n = 0;
  // A segment's terms of RaySegment that do not depend on the beam, computed
  // as RaySegment computes them: e = b − a, w = a − origin, Cross(w, e).
  Vec2 e, w;
  double cwe = 0;
};

// The beams that can hit a segment and a bound on their distances; false
// when no beam can hit it nearer than `max_range`.
bool PlaceSegment(const Frame& fr, const Segment& s, double max_range, Placed& p) {
  p.e = s.b - s.a;
  p.w = s.a - fr.o;
  p.cwe = Cross(p.w, p.e);
  p.n = 0;
  // |Cross(dir, e)| <= |e.x| + |e.y| for every beam (|cos|, |sin| <= 1): a
  // segment this short is parallel to every beam for RaySegment.
  if (std::abs(p.e.x) + std::abs(p.e.y) < 0.99e-12) return false;
  const Vec2 a = p.w, b = s.b - fr.o;
  const double ra2 = Dot(a, a), rb2 = Dot(b, b), len2 = Dot(p.e, p.e);
  const double rmax2 = std::max(ra2, rb2);
  // The scanner a hair from the segment's line (or any figure not finite):
  // angles and distances are ill-conditioned there, so every beam is cast,
  // without the bound, as the brute force casts it.
  const double cross = Cross(a, p.e);
  if (!(cross * cross >= 1e-8 * rmax2 * len2) || !std::isfinite(rmax2 * len2)) {
    p.bound = 0;
    p.spans[p.n++] = {0, kBeams - 1};
    return true;
  }
  // Off the line by 1e-4 of the distance to its far end, RaySegment's t is
  // within ~1e-11 of the true distance, which is at least the distance from
  // the scanner to the segment (margin 1e-7).
  const double u = std::clamp(-Dot(a, p.e) / len2, 0.0, 1.0);
  const Vec2 near = a + u * p.e;
  p.bound = std::sqrt(Dot(near, near)) * (1 - 1e-7);
  if (p.bound > max_range) return false;
  const Vec2 la = fr.ToLocal(a), lb = fr.ToLocal(b);
  // Wholly behind the scanner (beams span ±90°).
  if (std::max(la.x, lb.x) < -1e-6 * std::sqrt(rmax2)) return false;
  double a0 = RoughAtan2(la.y, la.x), a1 = RoughAtan2(lb.y, lb.x);
  if (a1 < a0) std::swap(a0, a1);
  // Off its line the segment subtends less than π: the shorter arc.
  if (a1 - a0 <= kPi) {
    AddSpan(a0, a1, p.spans, p.n);
  } else {
    AddSpan(a1, a0, p.spans, p.n);  // through ±π
  }
  return p.n > 0;
}

bool PlaceCircle(const Frame& fr, const Circle& c, double max_range, Placed& p) {
  const Vec2 w = c.center - fr.o;
  const double d = std::sqrt(Dot(w, w));
  p.n = 0;
  if (!(d > 1.01 * c.radius) || !std::isfinite(d) || !(c.radius > 1e-9 * d)) {
    p.bound = 0;
    p.spans[p.n++] = {0, kBeams - 1};
    return true;
  }
  // RayCircle's t carries the rounding of a square root of a difference of
  // squares (~1e-8 of d): a margin of 1e-6 of d.
  p.bound = std::max(0.0, (d - c.radius) - 1e-6 * d);
  if (p.bound > max_range) return false;
  const Vec2 l = fr.ToLocal(w);
  const double mid = RoughAtan2(l.y, l.x);
  const double half = std::asin(c.radius / d) * (1 + 1e-6) + 1e-5;
  double a0 = mid - half, a1 = mid + half;
  if (a0 < -kPi) a0 += 2 * kPi;
  if (a1 > kPi) a1 -= 2 * kPi;
  AddSpan(a0, a1, p.spans, p.n);
  return p.n > 0;
}

struct SweepState {
  std::array<Vec2, kBeams> dir;
  std::array<uint8_t, kBeams> have{};
  std::array<double, kBeams> best;
  std::array<uint32_t, kBeams> src;
  std::vector<Placed> placed;
  double heading = 0;
};

inline Vec2 Dir(SweepState& st, int i) {
  const auto k = static_cast<size_t>(i);
  if (!st.have[k]) {
    const double angle = st.heading + hal::LaserScan::BeamAngle(i);
    st.dir[k] = {std::cos(angle), std::sin(angle)};
    st.have[k] = 1;
  }
  return st.dir[k];
}

// RaySegment(origin, dir, s) from the placed terms: the same operations on
// the same operands, so the same result bit for bit.
inline std::optional<double> RayPlaced(const Placed& p, Vec2 dir) {
  const double den = Cross(dir, p.e);
  if (std::abs(den) < 1e-12) return std::nullopt;
  const double t = p.cwe / den;
  const double u = Cross(p.w, dir) / den;
  if (t < 0 || u < 0 || u > 1) return std::nullopt;
  return t;
}

// The brute force's update, with its order among equal values.
inline void Offer(SweepState& st, size_t k, std::optional<double> t, uint32_t source) {
  if (t && (*t < st.best[k] || (*t == st.best[k] && source < st.src[k]))) {
    st.best[k] = *t;
    st.src[k] = source;
  }
}

hal::LaserScan ScanSweep(const hal::Pose& origin, std::span<const Segment> segments,
                         std::span<const Circle> circles, double max_range, double sigma,
                         Rng* noise, std::span<const Segment> reflectors) {
  thread_local SweepState st;
  hal::LaserScan scan;
  scan.max_range = max_range;
  scan.origin = origin;
  const Vec2 o{origin.x, origin.y};
  const double h = origin.h;
  const Frame fr{o, std::cos(h), std::sin(h)};
  // Beam directions: the kept ones for a repeated heading, else each on
  // first use (BeamDirections' arithmetic).
  {
    uint64_t bits = 0;
    std::memcpy(&bits, &h, sizeof bits);
    thread_local uint64_t kept_bits = 0;
    thread_local bool kept = false;
    if (!(kept && bits == kept_bits)) {
      st.have.fill(0);
      st.heading = h;
      kept_bits = bits;
      kept = true;
    }
  }
  st.best.fill(max_range);
  st.src.fill(UINT32_MAX);
  const auto nseg = static_cast<uint32_t>(segments.size());
  st.placed.clear();
  for (uint32_t i = 0; i < nseg; ++i) {
    Placed p;
    p.source = i;
    if (PlaceSegment(fr, segments[i], max_range, p)) st.placed.push_back(p);
  }
  for (uint32_t i = 0; i < circles.size(); ++i) {
    Placed p;
    p.source = nseg + i;
    if (PlaceCircle(fr, circles[i], max_range, p)) st.placed.push_back(p);
  }
  // Nearest first, so a far obstacle's beams mostly have a nearer hit.
  std::sort(st.placed.begin(), st.placed.end(),
            [](const Placed& x, const Placed& y) { return x.bound < y.bound; });
  for (const Placed& p : st.placed) {
    for (int n = 0; n < p.n; ++n) {
      for (int i = p.spans[n].lo; i <= p.spans[n].hi; ++i) {
        const auto k = static_cast<size_t>(i);
        if (p.bound > st.best[k]) continue;
        const Vec2 dir = Dir(st, i);
        if (p.source < nseg) {
          Offer(st, k, RayPlaced(p, dir), p.source);
        } else {
          const Circle& c = circles[p.source - nseg];
          Offer(st, k, RayCircle(o, dir, c.center, c.radius), p.source);
        }
      }
    }
  }
  // Reflectors: a beam reads kReflectorIntensity when the brute force's
  // CastDir(reflectors) <= r + 1e-9, i.e. max_range <= r + 1e-9 or some
  // reflector's distance is.
  std::array<uint8_t, kBeams> reflected{};
  if (!reflectors.empty()) {
    for (const Segment& s : reflectors) {
      Placed p;
      if (!PlaceSegment(fr, s, max_range, p)) continue;
      for (int n = 0; n < p.n; ++n) {
        for (int i = p.spans[n].lo; i <= p.spans[n].hi; ++i) {
          const auto k = static_cast<size_t>(i);
          const double r = st.best[k];
          if (reflected[k] || !(r < max_range) || p.bound > r + 1e-9) continue;
          if (auto t = RayPlaced(p, Dir(st, i)); t && *t < max_range && *t <= r + 1e-9)
            reflected[k] = 1;
        }
      }
    }
  }
  for (int i = 0; i < kBeams; ++i) {
    const auto k = static_cast<size_t>(i);
    double r = st.best[k];
    float intensity = r < max_range ? kPlainIntensity : 0.0f;
    if (!reflectors.empty() && r < max_range && (reflected[k] || max_range <= r + 1e-9))
      intensity = kReflectorIntensity;
    scan.intensity[k] = intensity;
    if (r < max_range && noise != nullptr && sigma > 0) {
      r = std::clamp(r + noise->Normal(0, sigma), 0.0, max_range);
    }
    scan.ranges[k] = r;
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
  return ScanSweep(origin, segments.Segments(), circles, max_range, sigma, noise, reflectors);
}

}  // namespace ilmr::sim
