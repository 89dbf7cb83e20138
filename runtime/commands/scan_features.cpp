// Walls and doors from a laser scan (see scan_features.h).
#include "runtime/commands/scan_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace ilmr::runtime {
namespace {

constexpr double kWallBin = 0.25;      // m of x per nearest-point bin
constexpr double kWallOutlier = 0.15;  // m off the first fit
constexpr int kMinWallPoints = 4;
// Door jambs are echoes nearer than this (m).
constexpr double kEdgeRange = 8.0;
// An opening's beams reach at least this far beyond the jamb-to-jamb line (m).
constexpr double kDoorDepth = 0.3;
// Beside each jamb the wall goes on along the jamb-to-jamb line (m).
constexpr int kDoorWallMin = 3;
constexpr double kDoorWallNear = 0.1;
constexpr double kDoorWallFar = 0.6;
constexpr double kDoorWallGap = 0.3;
constexpr double kDoorWallOffLine = 0.05;
// An opening spans at most this many beams (120°: a 1.2 m door 0.35 m away).
constexpr int kDoorMaxBeams = 240;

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
  constexpr int n = hal::LaserScan::kBeams;
  auto echo = [&](int k) {
    return r[static_cast<size_t>(k)] < std::min(scan.max_range, kEdgeRange);
  };
  const motion::Point2 o{scan.origin.x, scan.origin.y};
  // Distance of p from the line through a and b (m).
  auto off_line = [](motion::Point2 p, motion::Point2 a, motion::Point2 b) {
    const double dx = b.x - a.x, dy = b.y - a.y, len = std::hypot(dx, dy);
    return std::abs(dx * (p.y - a.y) - dy * (p.x - a.x)) / len;
  };
  // Where beam k meets the line through a and b (range from the scanner), or
  // infinity when it runs parallel or away.
  auto range_to_line = [&](int k, motion::Point2 a, motion::Point2 b) {
    const double ang = scan.origin.h + hal::LaserScan::BeamAngle(k);
    const double ux = std::cos(ang), uy = std::sin(ang);
    const double ex = b.x - a.x, ey = b.y - a.y;
    const double den = ux * ey - uy * ex;
    if (std::abs(den) < 1e-9) return std::numeric_limits<double>::infinity();
    const double t = ((a.x - o.x) * ey - (a.y - o.y) * ex) / den;
    return t > 0 ? t : std::numeric_limits<double>::infinity();
  };
  // The wall goes on beside a jamb, on the jamb-to-jamb line: walking away
  // from the opening over echoes without a jump, at least kDoorWallMin of
  // them between kDoorWallNear and kDoorWallFar metres from the jamb, every
  // within kDoorWallOffLine of the line (a corner right beside is no jamb).
  auto wall_beside = [&](int jamb, int step, motion::Point2 a, motion::Point2 b) {
    const motion::Point2 q = BeamPoint(scan, jamb);
    motion::Point2 prev = q;
    int on = 0;
    for (int k = jamb + step; k >= 0 && k < n; k += step) {
      if (!echo(k)) break;
      const motion::Point2 p = BeamPoint(scan, k);
      if (motion::Distance(p.x, p.y, prev.x, prev.y) > kDoorWallGap) break;
      prev = p;
      const double d = motion::Distance(p.x, p.y, q.x, q.y);
      if (d > kDoorWallFar) break;
      if (d < kDoorWallNear) continue;
      if (off_line(p, a, b) > kDoorWallOffLine) break;  // a corner: the wall turns away
      ++on;
    }
    return on >= kDoorWallMin;
  };
  for (int i = 0; i + 2 < n; ++i) {
    if (!echo(i)) continue;
    const motion::Point2 a = BeamPoint(scan, i);
    for (int j = i + 2; j < n && j - i <= kDoorMaxBeams; ++j) {
      if (!echo(j)) continue;
      const motion::Point2 b = BeamPoint(scan, j);
      const double width = motion::Distance(a.x, a.y, b.x, b.y);
      if (width < min_width || width > max_width) continue;
      // Every beam between the jambs goes through the opening, well beyond
      // the jamb-to-jamb line.
      bool through = true;
      for (int k = i + 1; k < j && through; ++k) {
        through = r[static_cast<size_t>(k)] > range_to_line(k, a, b) + kDoorDepth;
      }
      if (!through || !wall_beside(i, -1, a, b) || !wall_beside(j, +1, a, b)) continue;
      const motion::Point2 c{(a.x + b.x) / 2, (a.y + b.y) / 2};
      // Facing through the opening: the normal of a–b pointing away from the robot.
      double h = std::atan2(b.y - a.y, b.x - a.x) - motion::kPi / 2;
      if (std::cos(h) * (c.x - robot.x) + std::sin(h) * (c.y - robot.y) < 0) h += motion::kPi;
      // On the left: in a wall along the robot's way, opening to the left.
      const double rel = motion::WrapAngle(h - robot.h);
      const int side = std::abs(rel - motion::kPi / 2) < motion::kPi / 4   ? 1
                       : std::abs(rel + motion::kPi / 2) < motion::kPi / 4 ? -1
                                                                           : 0;
      out.push_back({{c.x, c.y, motion::WrapAngle(h)},
                     width,
                     side,
                     motion::Distance(c.x, c.y, robot.x, robot.y)});
      i = j - 1;  // the far jamb may start the next opening
      break;
    }
  }
  return out;
}

}  // namespace ilmr::runtime
