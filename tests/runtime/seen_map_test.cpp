// The space the scanner has seen (runtime/seen_map.h) and turn(left|right)'s
// planning through it (PlanSideTurn with a SeenSpace): ray-traced free
// space, unknown where no beam reached, an echo's cell occupied even after
// it was seen free; a side turn never planned through space not seen.
#include "runtime/seen_map.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "runtime/avoidance.h"

namespace ilmr::motion {
namespace {

constexpr int kBeams = 361;
constexpr double kFirst = -kPi / 2;
constexpr double kStep = kPi / (kBeams - 1);
constexpr double kMaxRange = 8.0;

using Cell = SeenMap::Cell;

struct Seg {
  Point2 a, b;
};

// A box's four sides.
std::vector<Seg> Box(double x0, double y0, double x1, double y1) {
  return {{{x0, y0}, {x1, y0}}, {{x1, y0}, {x1, y1}}, {{x1, y1}, {x0, y1}}, {{x0, y1}, {x0, y0}}};
}

// A 180° scan from `scanner` against `walls`: the ranges (kMaxRange where
// no wall is hit) and the echoes in the frame of the walls.
struct Scan {
  std::vector<double> ranges;
  std::vector<Point2> echoes;
};
Scan Cast(const Pose2& scanner, const std::vector<Seg>& walls) {
  Scan out;
  for (int i = 0; i < kBeams; ++i) {
    const double a = scanner.h + kFirst + i * kStep;
    const double dx = std::cos(a), dy = std::sin(a);
    double best = kMaxRange;
    for (const Seg& w : walls) {
      const double ex = w.b.x - w.a.x, ey = w.b.y - w.a.y;
      const double den = dx * ey - dy * ex;
      if (std::abs(den) < 1e-12) continue;
      const double qx = w.a.x - scanner.x, qy = w.a.y - scanner.y;
      const double t = (qx * ey - qy * ex) / den;
      const double u = (qx * dy - qy * dx) / den;
      if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
    }
    out.ranges.push_back(best);
    if (best < kMaxRange) out.echoes.push_back({scanner.x + best * dx, scanner.y + best * dy});
  }
  return out;
}

void Enter(SeenMap& map, const Pose2& scanner, const Scan& scan) {
  map.Update(scanner, scan.ranges, kFirst, kStep, kMaxRange);
}

TEST(SeenMap, ACellABeamPassesIsSeenFreeAndTheEchoCellOccupied) {
  SeenMap map;
  const Pose2 scanner{0.05, 0.05, 0};
  // A wall across the way 3 m ahead.
  const Scan scan = Cast(scanner, {{{3.0, -5}, {3.0, 5}}});
  Enter(map, scanner, scan);
  EXPECT_EQ(map.At(1.55, 0.05), Cell::Free);
  EXPECT_EQ(map.At(2.85, 0.05), Cell::Free);
  EXPECT_EQ(map.At(3.05, 0.05), Cell::Occupied);  // the echo at x = 3.0 lies in [3.0, 3.1)
  EXPECT_EQ(map.At(2.0, 1.5), Cell::Free);        // off the axis too
  EXPECT_GT(map.Count(Cell::Free), 1000u);
  EXPECT_GT(map.Count(Cell::Occupied), 30u);
}

TEST(SeenMap, ACellNoBeamReachedIsUnknown) {
  SeenMap map;
  EXPECT_EQ(map.At(0, 0), Cell::Unknown);  // nothing entered yet
  const Pose2 scanner{0.05, 0.05, 0};
  Enter(map, scanner, Cast(scanner, {{{3.0, -5}, {3.0, 5}}}));
  EXPECT_EQ(map.At(4.0, 0.05), Cell::Unknown);   // behind the wall
  EXPECT_EQ(map.At(-1.0, 0.05), Cell::Unknown);  // behind the scanner (180°)
  EXPECT_EQ(map.At(1.0, 9.0), Cell::Unknown);    // beyond kSeenRange
  // A beam without an echo sees free space out to kSeenRange, no farther.
  SeenMap open;
  Enter(open, scanner, Cast(scanner, {}));
  EXPECT_EQ(open.At(7.5, 0.05), Cell::Free);
  EXPECT_EQ(open.At(8.5, 0.05), Cell::Unknown);
  // Beams with no reading see nothing.
  SeenMap blind;
  std::vector<double> nan(kBeams, std::numeric_limits<double>::quiet_NaN());
  blind.Update(scanner, nan, kFirst, kStep, kMaxRange);
  EXPECT_EQ(blind.At(1.0, 0.05), Cell::Unknown);
}

TEST(SeenMap, ACellSeenFreeIsOccupiedWhenAnEchoLandsInItLater) {
  SeenMap map;
  const Pose2 scanner{0.05, 0.05, 0};
  Enter(map, scanner, Cast(scanner, {{{3.0, -5}, {3.0, 5}}}));
  ASSERT_EQ(map.At(1.55, 0.05), Cell::Free);
  // Someone steps in 1.5 m ahead.
  Enter(map, scanner, Cast(scanner, Box(1.52, -0.2, 1.8, 0.3)));
  EXPECT_EQ(map.At(1.55, 0.05), Cell::Occupied);
  // Seen behind it before, now hidden: it keeps what it saw (free).
  EXPECT_EQ(map.At(2.5, 0.05), Cell::Free);
  // They walk away: a beam that ends well beyond the cell sees it free again.
  Enter(map, scanner, Cast(scanner, {{{3.0, -5}, {3.0, 5}}}));
  EXPECT_EQ(map.At(1.55, 0.05), Cell::Free);
}

TEST(SeenMap, AGrazingBeamDoesNotEraseAWall) {
  SeenMap map;
  // A wall along y = 1.02, seen from beside it and then almost along it.
  const std::vector<Seg> wall = {{{-1, 1.02}, {9, 1.02}}};
  const Pose2 beside{2.05, 0.05, kPi / 2};
  Enter(map, beside, Cast(beside, wall));
  ASSERT_EQ(map.At(2.05, 1.05), Cell::Occupied);
  const Pose2 along{0.05, 0.55, 0};
  for (int k = 0; k < 3; ++k) Enter(map, along, Cast(along, wall));
  EXPECT_EQ(map.At(2.05, 1.05), Cell::Occupied);
}

TEST(SeenMap, TheRobotsFootprintIsFreeAndTheWindowFollowsTheRobot) {
  SeenMap map;
  const BodyExtent body{0.96, 0.24};
  map.MarkFootprint({0, 0, 0}, body, 0.33);
  EXPECT_EQ(map.At(-0.2, 0.3), Cell::Free);
  EXPECT_EQ(map.At(0.9, -0.3), Cell::Free);
  EXPECT_EQ(map.At(0, 0.6), Cell::Unknown);
  // 25 m on (beyond half the window): the window moves, what stays inside it
  // is kept.
  const Pose2 far{12.05, 0.05, 0};
  Enter(map, far, Cast(far, {}));
  EXPECT_EQ(map.At(15.05, 0.05), Cell::Free);
  EXPECT_EQ(map.At(-0.2, 0.3), Cell::Free);
  const Pose2 farther{30.05, 0.05, 0};
  Enter(map, farther, Cast(farther, {}));
  EXPECT_EQ(map.At(33.05, 0.05), Cell::Free);
  EXPECT_EQ(map.At(-0.2, 0.3), Cell::Unknown);  // left the window
  map.Clear();
  EXPECT_EQ(map.At(33.05, 0.05), Cell::Unknown);
}

// ---- turn(left) planned through the space seen ---------------------------

// Seed Test 7's second turn(left) (Figure 59): the robot heads north past
// the east end of a row of tables (x 0…5, y 2.0…2.6) and turns west over
// them. The scan it plans with was taken south-west of the tables' end: it
// shows their south face but not their east end or their far side.
const std::vector<Seg> kTables = Box(0, 2.0, 5.0, 2.6);
const BodyExtent kBody{0.96, 0.24};
constexpr double kHalfBand = 0.36;  // 1.2 × 0.6 / 2 (equation 12, MoRo)
constexpr double kBodyHalf = 0.33;  // 0.6 / 2 + kBodyMargin
constexpr double kCurv = 0.9 * 1.333;

// Does the body, swept along the plan, overlap the tables?
bool SweepsTheTables(const Plan& plan) {
  for (const RefPath& seg : plan.segments) {
    for (const RefPoint& p : seg.points) {
      const double c = std::cos(p.h), s = std::sin(p.h);
      for (double ax = -kBody.rear; ax <= kBody.front; ax += 0.05) {
        for (double ay = -0.3; ay <= 0.3; ay += 0.05) {
          const double x = p.x + c * ax - s * ay, y = p.y + s * ax + c * ay;
          if (x > 0 && x < 5 && y > 2.0 && y < 2.6) return true;
        }
      }
    }
  }
  return false;
}

TEST(SideTurnSeen, ScanOnlyPlanningTurnsIntoTheTablesUnseenEnd) {
  // The failure the seen map is for: with only the scan's echoes, the tables'
  // unseen east end and far side count as free.
  const Pose2 scanner{4.4, 1.2, 0.3};
  const Scan scan = Cast(scanner, kTables);
  const Pose2 start{5.6, 1.6, kPi / 2};
  const SideTurn t =
      PlanSideTurn(start, 1, kCurv, scan.echoes, kBody, kHalfBand, 6.0, PlanLimits{});
  ASSERT_TRUE(t.plan.has_value());
  EXPECT_TRUE(SweepsTheTables(*t.plan));
}

TEST(SideTurnSeen, NoTurnThroughSpaceNotSeenYetThenTheTurnOnceItIsSeen) {
  SeenMap seen;
  const Pose2 scanner{4.4, 1.2, 0.3};
  const Scan first = Cast(scanner, kTables);
  seen.MarkFootprint({3.7, 1.0, 0.3}, kBody, kBodyHalf);
  Enter(seen, scanner, first);
  const Pose2 start{5.6, 1.6, kPi / 2};
  const SeenSpace space{&seen, kBodyHalf};
  const SideTurn wait =
      PlanSideTurn(start, 1, kCurv, first.echoes, kBody, kHalfBand, 6.0, PlanLimits{}, space);
  EXPECT_FALSE(wait.plan.has_value()) << "planned at " << wait.turn_at;
  EXPECT_GT(wait.free_ahead, 3.0);  // the way north is free: it keeps going

  // Driving north past the tables' end the scanner looks west over them.
  std::vector<Point2> echoes;
  for (double y = 1.6; y <= 3.6 + 1e-9; y += 0.25) {
    const Pose2 robot{5.6, y, kPi / 2};
    const Pose2 sc{5.6, y + 0.7, kPi / 2};
    const Scan s = Cast(sc, kTables);
    seen.MarkFootprint(robot, kBody, kBodyHalf);
    Enter(seen, sc, s);
    echoes = s.echoes;
  }
  const Pose2 later{5.6, 3.6, kPi / 2};
  const SideTurn go =
      PlanSideTurn(later, 1, kCurv, echoes, kBody, kHalfBand, 6.0, PlanLimits{}, space);
  ASSERT_TRUE(go.plan.has_value());
  EXPECT_FALSE(SweepsTheTables(*go.plan));
  // Every pose of it in seen-free space.
  std::vector<Pose2> poses;
  for (const RefPath& seg : go.plan->segments)
    for (const RefPoint& p : seg.points) poses.push_back({p.x, p.y, p.h});
  EXPECT_EQ(SweepSeen(seen, poses, kBody, kBodyHalf), Cell::Free);
}

TEST(SideTurnSeen, AnOccupiedCellOnTheWayBlocksTheTurnThatTheScanCannotSee) {
  // The tables seen from their north side earlier (cells occupied), not in
  // the present scan (the robot looks the other way): no turn over them.
  SeenMap seen;
  const Pose2 north{3.0, 4.5, -kPi / 2};
  Enter(seen, north, Cast(north, kTables));
  const Pose2 south{3.0, 0.2, kPi / 2};
  const Scan s = Cast(south, kTables);
  Enter(seen, south, s);
  seen.MarkFootprint({3.0, 0.0, 0}, kBody, kBodyHalf);
  // From east of them heading north, turning west with an empty scan.
  const Pose2 start{5.35, 1.3, kPi / 2};
  // Without the map the empty scan is room at once, over the tables...
  const SideTurn scan_only = PlanSideTurn(start, 1, kCurv, {}, kBody, kHalfBand, 1.0, PlanLimits{});
  ASSERT_TRUE(scan_only.plan.has_value());
  ASSERT_TRUE(SweepsTheTables(*scan_only.plan));
  std::vector<Pose2> poses;
  for (const RefPath& seg : scan_only.plan->segments)
    for (const RefPoint& p : seg.points) poses.push_back({p.x, p.y, p.h});
  EXPECT_EQ(SweepSeen(seen, poses, kBody, kBodyHalf), Cell::Occupied);
  // ...with it, the cells seen occupied block that turn.
  const SideTurn t =
      PlanSideTurn(start, 1, kCurv, {}, kBody, kHalfBand, 1.0, PlanLimits{}, {&seen, kBodyHalf});
  EXPECT_TRUE(!t.plan || !SweepsTheTables(*t.plan));
}

TEST(SideTurnSeen, FromAStandstillTheTurnBeginsWhereTheSpaceBesideIsSeen) {
  // Open floor, the robot just started: the scanner (0.7 m ahead, looking
  // ahead) has seen the floor ahead, the robot's own footprint is free, but
  // beside the robot behind the scanner nothing was seen. Unseen is not
  // room: the turn begins where the room seen begins, not at once and not
  // halfway into the open stretch.
  SeenMap seen;
  const Pose2 robot{0, 0, 0};
  seen.MarkFootprint(robot, kBody, kBodyHalf);
  const Pose2 sc{0.7, 0, 0};
  Enter(seen, sc, Cast(sc, {}));
  const SideTurn t =
      PlanSideTurn(robot, 1, kCurv, {}, kBody, kHalfBand, 6.0, PlanLimits{}, {&seen, kBodyHalf});
  ASSERT_TRUE(t.plan.has_value());
  EXPECT_GT(t.turn_at, 0.3);
  EXPECT_LT(t.turn_at, 1.0);
  // Without the map (every point not echoed counts as free) it turns at once.
  const SideTurn scan_only = PlanSideTurn(robot, 1, kCurv, {}, kBody, kHalfBand, 6.0, PlanLimits{});
  ASSERT_TRUE(scan_only.plan.has_value());
  EXPECT_DOUBLE_EQ(scan_only.turn_at, 0);
}

}  // namespace
}  // namespace ilmr::motion
