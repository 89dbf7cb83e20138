// The 2D laser scanner by ray casting: hal::LaserScan::kBeams beams over 180°
// from a pose against segments (walls, box edges) and circles (targets), with
// Gaussian range noise. A beam that hits nothing within range reads
// max_range exactly (no echo). Pure apart from the noise stream it is given.
#pragma once

#include <span>

#include "hal/hal.h"
#include "simulator/geometry.h"
#include "simulator/rng.h"

namespace ilmr::sim {

struct Circle {
  Vec2 center;
  double radius = 0;
};

// The true distance along one ray to the nearest obstacle, or max_range.
double CastRay(Vec2 origin, double angle, std::span<const Segment> segments,
               std::span<const Circle> circles, double max_range);

// Echo intensities (hal::LaserScan::intensity) of ordinary surfaces and of
// retro-reflectors.
inline constexpr float kPlainIntensity = 0.3f;
inline constexpr float kReflectorIntensity = 1.0f;

// A full scan from `origin` (x, y, heading). `noise` may be null (exact).
// Beams whose nearest hit lies on one of `reflectors` (segments that are
// also among `segments`) read kReflectorIntensity.
hal::LaserScan Scan(const hal::Pose& origin, std::span<const Segment> segments,
                    std::span<const Circle> circles, double max_range, double sigma, Rng* noise,
                    std::span<const Segment> reflectors = {});

}  // namespace ilmr::sim
