// Walls and doors from a laser scan (see scan_features.h).
#include "runtime/commands/scan_features.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace ilmr::runtime {
namespace {

constexpr double kWallBin = 0.25;      // m of x per nearest-point bin
constexpr double kWallOutlier = 0.15;  // m off the first fit
constexpr int kMinWallPoints = 4;
// Jumps also count relative to the range (ranges inside a room fall fast).
constexpr double kGapRatio = 0.1;
// Door edges are echoes nearer than this (m).
constexpr double kEdgeRange = 8.0;

motion::Point2 BeamPoint(const hal::LaserScan& scan, int i) {
  const double a = scan.origin.h + hal::LaserScan::BeamAngle(i);
  const double r = scan.ranges[static_cast<size_t>(i)];
  return {scan.origin.x + r * std::cos(a), scan.origin.y + r * std::sin(a)};
}

std::optional<WallLine> LeastSquares(const std::vector<motion::Point2>& pts) {
  if (static_cast<int>(pts.size()) < kMinWallPoints) return std::nullopt;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& p : pts) {
    sx += p.x;
    sy += p.y;
    sxx += p.x * p.x;
    sxy += p.x * p.y;
  }
  const double n = static_cast<double>(pts.size());
  const double den = n * sxx - sx * sx;
  if (std::abs(den) < 1e-9) return std::nullopt;
  WallLine w;
  w.slope = (n * sxy - sx * sy) / den;
  w.offset = (sy - w.slope * sx) / n;
  w.points = static_cast<int>(pts.size());
  return w;
}

}  // namespace

std::vector<motion::Point2> ScanPointsInFrame(const hal::LaserScan& scan,
                                              const motion::Pose2& robot) {
  std::vector<motion::Point2> out;
  for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
    if (scan.ranges[static_cast<size_t>(i)] >= scan.max_range) continue;
    const motion::Point2 w = BeamPoint(scan, i);
    const motion::Pose2 r = motion::ToFrame(robot, {w.x, w.y, 0});
    out.push_back({r.x, r.y});
  }
  return out;
}

std::optional<WallLine> FitWall(const std::vector<motion::Point2>& pts, int side, double range) {
  std::map<int, motion::Point2> nearest;
  for (const auto& p : pts) {
    const double lateral = p.y * side;
    if (lateral <= 0.05 || lateral > range || p.x < -kWallBehind || p.x > kWallAhead) continue;
    const int bin = static_cast<int>(std::floor(p.x / kWallBin));
    auto it = nearest.find(bin);
    if (it == nearest.end() || std::abs(p.y) < std::abs(it->second.y)) nearest[bin] = p;
  }
  std::vector<motion::Point2> sel;
  for (const auto& [bin, p] : nearest) sel.push_back(p);
  auto first = LeastSquares(sel);
  if (!first) return std::nullopt;
  std::erase_if(sel, [&](const motion::Point2& p) {
    return std::abs(p.y - (first->offset + first->slope * p.x)) > kWallOutlier;
  });
  auto second = LeastSquares(sel);
  return second ? second : first;
}

std::vector<DoorSighting> FindDoors(const hal::LaserScan& scan, const motion::Pose2& robot,
                                    double min_width, double max_width) {
  std::vector<DoorSighting> out;
  const auto& r = scan.ranges;
  auto at = [&](int k) { return r[static_cast<size_t>(k)]; };
  // A jump between neighbouring beams: absolute, or relative for far ones.
  auto jump = [](double near) { return std::max(kGapJump, kGapRatio * near); };
  for (int i = 0; i + 1 < hal::LaserScan::kBeams; ++i) {
    if (at(i) > kEdgeRange || at(i + 1) < at(i) + jump(at(i))) continue;
    // A jump away at beam i: the gap ends at the first beam that comes back.
    int j = i + 2;
    while (j < hal::LaserScan::kBeams && at(j) > at(j - 1) - jump(at(j))) ++j;
    if (j >= hal::LaserScan::kBeams) break;
    const motion::Point2 a = BeamPoint(scan, i), b = BeamPoint(scan, j);
    const double width = motion::Distance(a.x, a.y, b.x, b.y);
    if (width >= min_width && width <= max_width) {
      const motion::Point2 c{(a.x + b.x) / 2, (a.y + b.y) / 2};
      // Facing through the opening: the normal of a–b pointing away from the robot.
      double h = std::atan2(b.y - a.y, b.x - a.x) - motion::kPi / 2;
      if (std::cos(h) * (c.x - robot.x) + std::sin(h) * (c.y - robot.y) < 0) h += motion::kPi;
      const motion::Pose2 rel = motion::ToFrame(robot, {c.x, c.y, 0});
      out.push_back({{c.x, c.y, motion::WrapAngle(h)},
                     width,
                     rel.y >= 0 ? 1 : -1,
                     motion::Distance(c.x, c.y, robot.x, robot.y)});
    }
    i = j - 1;
  }
  return out;
}

}  // namespace ilmr::runtime
