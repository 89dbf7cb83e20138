// The space the scanner has seen (issue 8; seed 4.5.3's turn(left|right)
// and Test 7): an occupancy grid in the dead-reckoning frame whose cells are
// unknown until a beam says otherwise. Each scan is ray-traced: the cells a
// beam passes through before its echo are seen free, the cell of its echo is
// seen occupied; a beam without an echo sees free space up to kSeenRange.
// Unseen is never free: turn(left|right) plans its turn only through cells
// seen free (runtime/avoidance.h, PlanSideTurn), so the far side of a table
// the scanner has not looked behind is not room to turn into.
//
// Robot-independent and pure (the caller hands in the scanner's pose and its
// ranges); the runtime feeds it every new scan (runtime/commands/
// runtime_env.cpp) and marks the robot's own footprint free (the robot stands
// there). A window of kSeenWindow × kSeenWindow metres around the scanner is
// kept, moved with the robot; cells that leave it are forgotten (unknown).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "runtime/pose2.h"
#include "runtime/ref_path.h"

namespace ilmr::motion {

struct BodyExtent;

// Cell edge (m).
inline constexpr double kSeenCell = 0.1;
// The side of the square window kept around the robot (m).
inline constexpr double kSeenWindow = 40.0;
// Beams are traced at most this far (m; the obstacle map's kMapRange).
inline constexpr double kSeenRange = 8.0;
// A cell seen occupied is seen free again (something moved away) only by a
// beam whose echo lies at least this far beyond the cell (m): a beam that
// grazes a wall ends a little past the wall's cells it passes.
inline constexpr double kSeeThrough = 0.3;

class SeenMap {
 public:
  enum class Cell : uint8_t { Unknown, Free, Occupied };

  SeenMap();

  // A scan from `scanner` (pose in the dead-reckoning frame): beam i at
  // first_angle + i · step of the scanner's heading reads ranges[i]; a
  // range at or beyond `max_range`, or not finite and positive, has no echo.
  // Within one scan an echo wins over a beam passing through its cell.
  void Update(const Pose2& scanner, std::span<const double> ranges, double first_angle, double step,
              double max_range);
  // The robot stands here: the cells whose centres lie within its footprint
  // (`body` along the heading, `half_width` either side, plus half a cell)
  // are free.
  void MarkFootprint(const Pose2& robot, const BodyExtent& body, double half_width);
  void Clear();

  Cell At(double x, double y) const;
  bool SeenFree(double x, double y) const { return At(x, y) == Cell::Free; }
  // Cells in each state inside the window (for tests and plots).
  size_t Count(Cell c) const;
  // The centres of the cells in state `c` (dead-reckoning frame).
  std::vector<Point2> Cells(Cell c) const;

 private:
  // Keeps (x, y) at least kSeenRange + 1 m inside the window, moving it.
  void Recentre(double x, double y);
  bool Index(double x, double y, int* ix, int* iy) const;
  uint8_t& Ref(int ix, int iy) { return cells_[static_cast<size_t>(iy) * n_ + ix]; }
  uint8_t Get(int ix, int iy) const { return cells_[static_cast<size_t>(iy) * n_ + ix]; }

  int n_;       // cells per side
  int ox_ = 0;  // cell index of the window's lower-left corner
  int oy_ = 0;
  bool placed_ = false;
  std::vector<uint8_t> cells_;
  std::vector<int> hits_;  // scratch: the echo cells of the scan being entered
};

// The body (`body` along the heading, `half_width` either side) swept along
// `poses`, its points every half cell: Free when every point lies in a cell
// seen free, Occupied when one lies in a cell seen occupied, else Unknown.
// `*first_not_free` (if given) is the index of the first pose with a point
// not seen free (poses.size() when there is none).
SeenMap::Cell SweepSeen(const SeenMap& map, std::span<const Pose2> poses, const BodyExtent& body,
                        double half_width, size_t* first_not_free = nullptr);

}  // namespace ilmr::motion
