// Reference paths: what a movement command drives along. A path is a run of
// reference points sampled at a fixed arc-length spacing, each carrying the
// vehicle heading and the vehicle curvature (dh/ds with s the signed travel,
// as in the model x' = v cos h, h' = v c) the robot should have there, so the
// position controller compares them directly with its own state. A path is
// driven forwards (direction +1) or backwards (−1): a backward path stores the
// vehicle's heading (the travel tangent + π) and curvature (minus the travel
// curvature). Builders here: cubic Bezier curves (seed equations 2–3), exact
// arcs and straights, polylines; operations: progress along the path,
// deviation, tail (what is left), join (linking), trim (advancestop).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "runtime/pose2.h"

namespace ilmr::motion {

// Spacing of reference points along every path (m). 5 cm keeps the sum of
// equation (5) smooth at the seed's speeds and look-ahead distances.
inline constexpr double kRefSpacing = 0.05;
// Reference points one curve or arc is sampled into at most. A path the
// planner allows (kMaxPathLength, 1 km; a Bezier at most ~1.8 times its
// chord) needs under 40,000 at kRefSpacing; more means the geometry is noise
// (a pose where a double's step is metres or more), and the spacing widens
// instead of the memory growing without bound.
inline constexpr int kMaxPathPoints = 200000;
// Equation (3): control points sit this fraction of trajdist along the start
// and end headings.
inline constexpr double kBezierHandle = 0.4;
// PolylinePath with given tangents: the circular-arc handle is taken for a
// tangent change of at most this (rad); beyond it the handle stays there.
inline constexpr double kMaxArcHandleTurn = 2.5;

struct RefPoint {
  double x = 0;
  double y = 0;
  double h = 0;          // vehicle heading (rad)
  double curvature = 0;  // vehicle curvature (1/m), what the controller commands
  double s = 0;          // arc length from the path's first point (m)
};

struct RefPath {
  std::vector<RefPoint> points;
  // +1: the vehicle drives forwards along the points; −1: backwards.
  int direction = 1;

  bool empty() const { return points.empty(); }
  double Length() const { return points.size() < 2 ? 0.0 : points.back().s - points.front().s; }
  Pose2 Start() const { return {points.front().x, points.front().y, points.front().h}; }
  Pose2 End() const { return {points.back().x, points.back().y, points.back().h}; }
  double MaxAbsCurvature() const;
};

struct Point2 {
  double x = 0;
  double y = 0;
};

// A cubic Bezier curve by equation (2); t in [0, 1].
struct CubicBezier {
  Point2 p[4];
  Point2 At(double t) const;
  Point2 D1(double t) const;
  Point2 D2(double t) const;
  // Signed curvature of the curve itself (its direction of increasing t).
  double CurvatureAt(double t) const;
};

// Equation (3): from (x,y,h)_start to (x,y,h)_end, handles 0.4·trajdist along
// the headings. Headings here are travel directions.
CubicBezier BezierBetween(const Pose2& start, const Pose2& end);

// Samples curves joined end to start into one path at `spacing`. The curves
// are in travel direction; `direction` turns them into vehicle headings.
RefPath SampleCurves(std::span<const CubicBezier> curves, int direction,
                     double spacing = kRefSpacing);

// The exact arc from the vehicle pose `start` with vehicle curvature `c` over
// `length` metres (≥ 0), driven in `direction`. c = 0 is a straight.
RefPath ArcPath(const Pose2& start, double c, double length, int direction,
                double spacing = kRefSpacing);

// A smooth path through polyline points (recorded or created paths): one
// Bezier per segment, tangents at inner points along the neighbours' chord.
// Fewer than two distinct points give an empty path.
RefPath PolylinePath(std::span<const Point2> pts, int direction, double spacing = kRefSpacing);
// The same with the travel tangent (rad) at each point given (a recorded
// path knows how the robot moved there): pts.size() == tangents.size(). The
// handles are those of a circular arc between each two points' tangents,
// so a recorded turn comes back as the arc it was.
RefPath PolylinePath(std::span<const Point2> pts, std::span<const double> tangents, int direction,
                     double spacing = kRefSpacing);

// Where a pose is along a path. The closest segment is searched from `hint`
// (the previous index) a little back and `window` metres forward, so a path
// that crosses itself is followed in order.
struct PathProgress {
  size_t index = 0;         // first point of the closest segment
  double s = 0;             // arc length of the closest point
  double remaining = 0;     // path length left after it
  double deviation = 0;     // distance from the pose to the path
  bool passed_end = false;  // the pose is beyond the end along its tangent
};
PathProgress FindProgress(const RefPath& path, const Pose2& pose, size_t hint, double window = 3.0);

// Distance from (x, y) to the nearest point of the whole path.
double DeviationFrom(const RefPath& path, double x, double y);

// The interpolated reference point at arc length s (clamped to the path).
RefPoint PointAt(const RefPath& path, double s);

// The part of the path from arc length s to its end, s renumbered from 0.
RefPath Tail(const RefPath& path, double s);

// The path with its last `d` metres cut off (advancestop); at least its first point.
RefPath TrimEnd(const RefPath& path, double d);

// `second` appended to `first` (same direction): linking. The second path's
// first point is dropped when it coincides with the first's last point.
RefPath JoinPaths(const RefPath& first, const RefPath& second);

}  // namespace ilmr::motion
