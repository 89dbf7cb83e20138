// Ray casting for the simulated laser scanner (see scanner.h).
#include "simulator/scanner.h"

#include <algorithm>
#include <cmath>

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

hal::LaserScan Scan(const hal::Pose& origin, std::span<const Segment> segments,
                    std::span<const Circle> circles, double max_range, double sigma, Rng* noise) {
  hal::LaserScan scan;
  scan.max_range = max_range;
  scan.origin = origin;
  const Vec2 o{origin.x, origin.y};
  for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
    double r = CastRay(o, origin.h + hal::LaserScan::BeamAngle(i), segments, circles, max_range);
    if (r < max_range && noise != nullptr && sigma > 0) {
      r = std::clamp(r + noise->Normal(0, sigma), 0.0, max_range);
    }
    scan.ranges[static_cast<size_t>(i)] = r;
  }
  return scan;
}

}  // namespace ilmr::sim
