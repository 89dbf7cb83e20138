// The way the robot came (seed 4.1, Figure 20: Go_Charger "drives the robot
// to the charging station regardless of its position"). The runtime keeps
// the poses the robot drove through since the run started, a point every
// kTrailSpacing of travel, and finds the shortest way back along them to
// where it started: `followpath(home)`.
//
// The way back is a shortest path over the trail's points, either way along
// it, driving forwards or reversing: from a point the robot goes on to the
// next or back to the previous one where the trail has no cusp between them,
// keeping its gear; through a cusp (where the robot stopped and drove the
// other way) it changes gear, so that a piece driven reversing is retraced
// forwards and the piece before it reversing again, the robot's heading
// continuous (the time reversal of what it drove, where it had room);
// across to a point of another pass at most kTrailCross away whose heading
// the way it would be driven is within kTrailCrossTurn of this one's. So
// where the robot came back the way it went (Figure 20's corridor, out and
// back) the way back leaves out everything between. Reversing costs
// kTrailReverseCost times its length (the scanner looks ahead), a change
// of gear kTrailGearCost. The way starts at a trail point within
// kTrailStartReach of the robot (each metre away costs kTrailJoinCost: off
// the trail, the join is not the way it drove), facing as it does; when it
// faces more than kTrailStartTurn away from every such start (a search
// turned it aside), the way may start in any heading and says so
// (`turn_about`, `heading`), at kTurnAboutCost more.
//
// Robot-independent and pure; bounded: past kMaxTrailPoints every other
// point is dropped and the spacing doubles.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "runtime/planner.h"
#include "runtime/pose2.h"
#include "runtime/ref_path.h"

namespace ilmr::motion {

inline constexpr double kTrailSpacing = 0.1;        // m between kept points
inline constexpr size_t kMaxTrailPoints = 20000;    // then every other is dropped
inline constexpr double kTrailMovingSpeed = 0.03;   // m/s: below it the robot stands
inline constexpr double kTrailStepTurn = 1.05;      // rad (60°): more is a cusp
inline constexpr double kTrailCross = 0.3;          // m between two passes that join
inline constexpr double kTrailCrossTurn = 0.52;     // rad (30°)
inline constexpr double kTrailCrossCost = 0.1;      // m added per crossing
inline constexpr double kTrailStartReach = 1.0;     // m from the robot to the way's start
inline constexpr double kTrailStartTurn = 0.785;    // rad (45°) off the robot's heading
inline constexpr double kTrailJoinCost = 4.0;       // per m from the robot to the way's start
inline constexpr double kTurnAboutCost = 20.0;      // m: turning about is a last resort
inline constexpr double kTrailReverseCost = 3.0;    // per m reversing
inline constexpr double kTrailGearCost = 2.0;       // m per change of gear
inline constexpr double kTrailSmoothSpacing = 0.1;  // m between the way's points
inline constexpr int kTrailSmoothPasses = 8;        // of neighbour averaging

struct TrailPoint {
  double x = 0, y = 0;
};

class Trail {
 public:
  // The robot's estimated pose and signed speed, every control period.
  void Step(const Pose2& pose, double speed);
  void Clear();
  // The robot's pose estimate was set from `was` to `now` (locate(): a new
  // frame): the trail moves with it, rigidly.
  void Reframe(const Pose2& was, const Pose2& now);

  std::span<const TrailPoint> Points() const { return pts_; }
  double Spacing() const { return spacing_; }

  struct Way {
    // From near the robot to where the run started, smoothed; how the robot
    // drives through each point (its heading, forwards or reversing).
    std::vector<Point2> points;
    std::vector<RecordedTravel> travel;
    bool turn_about = false;  // the robot must first turn to face along it...
    double heading = 0;       // ...to this heading (rad): the robot's at the way's start
    double length = 0;        // m
    double reversing = 0;     // m of it driven reversing
  };
  // The shortest way back from `from` to the trail's first point, or
  // nullopt when there is none (fewer than two points, nothing within
  // kTrailStartReach of `from`).
  // With `may_turn_about` false only starts facing as the robot does count
  // (after the turn about).
  std::optional<Way> WayBack(const Pose2& from, bool may_turn_about = true) const;

 private:
  std::vector<TrailPoint> pts_;
  double spacing_ = kTrailSpacing;
  int dir_ = 0;  // +1 forwards, −1 reversing, 0 not moved yet: the last motion
};

}  // namespace ilmr::motion
