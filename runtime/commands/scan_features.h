// Features the runtime reads from a laser scan (pure functions, testable
// without a robot): the wall beside the robot as a line (followwall), and
// door openings — two jambs a door's width apart (0.8–1.2 m, the model's
// `door` object) in one straight wall that goes on beside both, every beam
// between them passing through the opening (sensor(scanner,door,left|right),
// findtarget(scanner,door)). Openings are found wherever the robot stands,
// head-on, oblique or beside it, whatever lies behind them.
#pragma once

#include <optional>
#include <vector>

#include "hal/hal.h"
#include "runtime/pose2.h"
#include "runtime/ref_path.h"

namespace ilmr::runtime {

// Wall points farther than this from the robot are ignored (m).
inline constexpr double kWallSearchRange = 4.0;
// Wall points are looked for from this far behind to this far ahead (m).
inline constexpr double kWallBehind = 1.0;
inline constexpr double kWallAhead = 4.0;
// Doors are reported up to this far from the robot (m).
inline constexpr double kDoorSearchRange = 5.0;
// A door a statement's search reported is reported by that statement again
// only after the robot has been farther than this from it (m): beyond the
// search's reach, with a margin so that a door at the edge of reach is not
// forgotten and found again by the odometry's noise (RuntimeEnv::DoorReported).
inline constexpr double kDoorAwayDistance = kDoorSearchRange + 1.0;

// A scan's echoes in the frame of `robot` (x ahead, y left).
std::vector<motion::Point2> ScanPointsInFrame(const hal::LaserScan& scan,
                                              const motion::Pose2& robot);

// A wall beside the robot in its frame: y = offset + slope · x.
struct WallLine {
  double offset = 0;
  double slope = 0;
  int points = 0;
};
// The nearest wall on the left (side +1) or right (−1): per 0.25 m of x the
// nearest point on that side (at most `range` metres to the side), fitted by
// least squares, outliers dropped.
std::optional<WallLine> FitWall(const std::vector<motion::Point2>& pts, int side,
                                double range = kWallSearchRange);

struct DoorSighting {
  motion::Pose2 pose;  // centre of the opening (dead-reckoning frame), facing through it
  double width = 0;
  // +1: in a wall along the robot's way, opening to its left (facing within
  // 45° of its left); −1 the same to the right; 0 ahead or behind.
  int side = 0;
  double distance = 0;  // from the robot to the centre
};
// The openings between `min_width` and `max_width` in the scan, as seen
// from `robot` (the robot's pose in the same frame as the scan's origin).
std::vector<DoorSighting> FindDoors(const hal::LaserScan& scan, const motion::Pose2& robot,
                                    double min_width, double max_width);

}  // namespace ilmr::runtime
