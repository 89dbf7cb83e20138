// The 2D laser scanner by ray casting: hal::LaserScan::kBeams beams over 180°
// from a pose against segments (walls, box edges) and circles (targets), with
// Gaussian range noise. A beam that hits nothing within range reads
// max_range exactly (no echo). Pure apart from the noise stream it is given.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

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

// A uniform grid over a set of segments (the world's walls and box edges),
// so a ray tests only the segments in the cells it crosses, nearest cells
// first, and stops at the first cell whose far side lies beyond its nearest
// hit: a scan's cost grows with what its beams cross, not with every wall.
// The distance is the brute-force one bit for bit: the same RaySegment on a
// subset that always holds the nearest segment (a segment is listed in
// every cell its bounding box, widened by kPad, touches; a ray stops only
// kPad past a cell's exit). Rebuilt when the segments change.
class SegmentIndex {
 public:
  SegmentIndex() = default;
  explicit SegmentIndex(std::vector<Segment> segments);
  std::span<const Segment> Segments() const { return segments_; }
  // Each segment's bounding box (Segments() order) and the magnitude of its
  // coordinates, for tests that skip far segments before exact ones.
  struct Box {
    double x0, x1, y0, y1, scale;  // scale: |a.x| + |a.y| + |b.x| + |b.y|
  };
  std::span<const Box> Boxes() const { return boxes_; }
  // The nearest hit along origin + t·dir (dir a unit vector) below `best`,
  // else `best`.
  double Nearest(Vec2 origin, Vec2 dir, double best) const;

  static constexpr double kPad = 1e-6;

 private:
  std::vector<Segment> segments_;
  std::vector<Box> boxes_;
  double x0_ = 0, y0_ = 0, cell_ = 1;
  int nx_ = 0, ny_ = 0;
  std::vector<uint32_t> start_;  // CSR: cell c's segments are items_[start_[c] … start_[c+1])
  std::vector<uint32_t> items_;
  mutable std::vector<uint32_t> seen_;  // per segment: the ray that last tested it
  mutable uint32_t ray_ = 0;
};

// CastRay through an index (the same distance as over its segments).
double CastRay(Vec2 origin, double angle, const SegmentIndex& index,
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
// The same scan through an index of the segments: bit-identical ranges and
// intensities, and the same draws from `noise`. It sweeps rather than walks
// the grid: each segment and circle is placed once per scan in the
// scanner's frame (the span of beams that can hit it, padded by a beam, and
// a lower bound on its distance) and cast, nearest first, only against
// those beams that have no nearer hit yet, with RaySegment's and
// RayCircle's own arithmetic (scanner.cpp, ScanSweep). An obstacle whose line
// passes near the scanner is cast against every beam, as the brute force
// does.
hal::LaserScan Scan(const hal::Pose& origin, const SegmentIndex& segments,
                    std::span<const Circle> circles, double max_range, double sigma, Rng* noise,
                    std::span<const Segment> reflectors = {});

}  // namespace ilmr::sim
