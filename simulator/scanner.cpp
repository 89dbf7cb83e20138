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
                    std::span<const Circle> circles, double max_range, double sigma, Rng* noise,
                    std::span<const Segment> reflectors) {
  hal::LaserScan scan;
  scan.max_range = max_range;
  scan.origin = origin;
  const Vec2 o{origin.x, origin.y};
  for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
    const double angle = origin.h + hal::LaserScan::BeamAngle(i);
    double r = CastRay(o, angle, segments, circles, max_range);
    float intensity = r < max_range ? kPlainIntensity : 0.0f;
    if (!reflectors.empty() && r < max_range &&
        CastRay(o, angle, reflectors, {}, max_range) <= r + 1e-9) {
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

}  // namespace ilmr::sim
