// Shape matching in a laser scan (see scan_objects.h).
#include "runtime/commands/scan_objects.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace ilmr::runtime {
namespace {

struct P {
  double x, y;
};

double Dist(P a, P b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

// Distance of p from the line through a and b.
double LineDist(P p, P a, P b) {
  const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
  if (len < 1e-9) return Dist(p, a);
  return std::abs(dx * (p.y - a.y) - dy * (p.x - a.x)) / len;
}

double Rms(const std::vector<P>& pts, size_t from, size_t to, P a, P b) {
  double s = 0;
  for (size_t i = from; i <= to; ++i) s += LineDist(pts[i], a, b) * LineDist(pts[i], a, b);
  return std::sqrt(s / static_cast<double>(to - from + 1));
}

std::optional<double> Number(const std::string& s) {
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// The heading of the normal of edge a–b that points away from `eye` (into
// the object).
double Facing(P a, P b, motion::Point2 mid, P eye) {
  double nx = -(b.y - a.y), ny = b.x - a.x;
  if (nx * (mid.x - eye.x) + ny * (mid.y - eye.y) < 0) nx = -nx, ny = -ny;
  return std::atan2(ny, nx);
}

}  // namespace

std::vector<ScanObject> FindScanObjects(const hal::LaserScan& scan, double noise_sigma) {
  std::vector<ScanObject> out;
  const auto& r = scan.ranges;
  const int n = hal::LaserScan::kBeams;
  const double tol = std::max(kMinStraightness, 2.5 * noise_sigma);
  const hal::Pose& o = scan.origin;
  const double c = std::cos(o.h), s = std::sin(o.h);
  auto world = [&](int i) {
    const double a = hal::LaserScan::BeamAngle(i);
    const double lx = r[static_cast<size_t>(i)] * std::cos(a),
                 ly = r[static_cast<size_t>(i)] * std::sin(a);
    return P{o.x + c * lx - s * ly, o.y + s * lx + c * ly};
  };
  auto echo = [&](int i) { return r[static_cast<size_t>(i)] < scan.max_range; };
  int i = 0;
  while (i < n) {
    if (!echo(i)) {
      ++i;
      continue;
    }
    // A cluster also ends where the echoes change between reflector and
    // plain surface (a charging station against a wall).
    auto refl = [&](int k) {
      return scan.intensity[static_cast<size_t>(k)] >= hal::LaserScan::kReflector;
    };
    int j = i;
    while (j + 1 < n && echo(j + 1) && refl(j + 1) == refl(j) &&
           std::abs(r[static_cast<size_t>(j + 1)] - r[static_cast<size_t>(j)]) <= kClusterJump &&
           Dist(world(j), world(j + 1)) <= kClusterJump) {
      ++j;
    }
    const int first = i, last = j;
    i = j + 1;
    if (last - first + 1 < kMinClusterBeams) continue;
    // Free-standing: the neighbours on both sides reach clearly farther
    // (or see nothing). The scan's own edges count as occluded.
    auto farther = [&](int k, int inner) {
      if (k < 0 || k >= n) return false;
      return !echo(k) || r[static_cast<size_t>(k)] > r[static_cast<size_t>(inner)] + kFreeStanding;
    };
    // Reflector clusters stand out by their intensity, wherever they stand.
    if (!refl(first) && (!farther(first - 1, first) || !farther(last + 1, last))) continue;
    double nearest = scan.max_range;
    for (int k = first; k <= last; ++k) nearest = std::min(nearest, r[static_cast<size_t>(k)]);
    if (nearest > kObjectSearchRange) continue;
    std::vector<P> pts;
    int reflective = 0;
    for (int k = first; k <= last; ++k) {
      pts.push_back(world(k));
      if (scan.intensity[static_cast<size_t>(k)] >= hal::LaserScan::kReflector) ++reflective;
    }
    const P a = pts.front(), b = pts.back();
    const size_t m = pts.size() - 1;
    ScanObject obj;
    obj.beams = static_cast<int>(pts.size());
    obj.reflective = 2 * reflective > obj.beams;
    obj.center = {(a.x + b.x) / 2, (a.y + b.y) / 2};
    P sa = a, sb = b;  // the edge facing the scanner
    if (Rms(pts, 0, m, a, b) <= tol) {
      obj.width = Dist(a, b);
    } else {
      // Two edges: split at the echo farthest from the chord.
      size_t k = 1;
      double far = -1;
      for (size_t q = 1; q < m; ++q) {
        const double d = LineDist(pts[q], a, b);
        if (d > far) far = d, k = q;
      }
      const P corner = pts[k];
      if (k < 2 || m - k < 2) {
        // A side seen at a grazing angle gives only an echo or two: the
        // object is the long edge alone.
        const bool head = k >= m - k;
        const size_t from = head ? 0 : k, to = head ? k : m;
        if (Rms(pts, from, to, pts[from], pts[to]) > tol) continue;
        sa = pts[from];
        sb = pts[to];
        obj.width = Dist(sa, sb);
        obj.surface = {(sa.x + sb.x) / 2, (sa.y + sb.y) / 2};
        obj.distance = std::hypot(obj.surface.x - o.x, obj.surface.y - o.y);
        obj.bearing = motion::WrapAngle(std::atan2(obj.surface.y - o.y, obj.surface.x - o.x) - o.h);
        obj.facing = Facing(sa, sb, obj.surface, {o.x, o.y});
        obj.wide_surface = obj.surface;
        obj.wide_facing = obj.facing;
        out.push_back(obj);
        continue;
      }
      if (Rms(pts, 0, k, a, corner) > tol || Rms(pts, k, m, corner, b) > tol) continue;
      const double e1 = Dist(a, corner), e2 = Dist(corner, b);
      // A box's corner is near 90°: 60…120° between the two edges.
      const double dot =
          ((a.x - corner.x) * (b.x - corner.x) + (a.y - corner.y) * (b.y - corner.y)) /
          std::max(1e-9, e1 * e2);
      if (std::abs(dot) > 0.5) continue;
      obj.width = std::max(e1, e2);
      obj.depth = std::min(e1, e2);
      // The edge that faces the scanner more squarely: the one whose middle
      // is nearer.
      const P m1{(a.x + corner.x) / 2, (a.y + corner.y) / 2},
          m2{(corner.x + b.x) / 2, (corner.y + b.y) / 2};
      const P so{o.x, o.y};
      if (Dist(m1, so) <= Dist(m2, so)) {
        sb = corner;
      } else {
        sa = corner;
      }
      const P& wa = e1 >= e2 ? a : corner;
      const P& wb = e1 >= e2 ? corner : b;
      obj.wide_surface = {(wa.x + wb.x) / 2, (wa.y + wb.y) / 2};
      obj.wide_facing = Facing(wa, wb, obj.wide_surface, {o.x, o.y});
    }
    obj.surface = {(sa.x + sb.x) / 2, (sa.y + sb.y) / 2};
    obj.distance = std::hypot(obj.surface.x - o.x, obj.surface.y - o.y);
    obj.bearing = motion::WrapAngle(std::atan2(obj.surface.y - o.y, obj.surface.x - o.x) - o.h);
    obj.facing = Facing(sa, sb, obj.surface, {o.x, o.y});
    if (obj.depth == 0) {
      obj.wide_surface = obj.surface;
      obj.wide_facing = obj.facing;
    }
    out.push_back(obj);
  }
  std::sort(out.begin(), out.end(),
            [](const ScanObject& x, const ScanObject& y) { return x.distance < y.distance; });
  return out;
}

std::optional<ObjectSize> ObjectSizeOf(const ObjectSpec& spec) {
  if (spec.params.size() < 2) return std::nullopt;
  auto a = Number(spec.params[0]), b = Number(spec.params[1]);
  if (!a || !b || *a <= 0 || *b <= 0) return std::nullopt;
  return ObjectSize{std::min(*a, *b), std::max(*a, *b)};
}

bool MatchesObject(const ScanObject& o, std::string_view name, const ObjectSize& size) {
  if (o.reflective != IsCharger(name)) return false;
  return o.width >= size.min - kObjectSizeSlack && o.width <= size.max + kObjectSizeSlack &&
         o.depth <= size.max + kObjectSizeSlack;
}

}  // namespace ilmr::runtime
