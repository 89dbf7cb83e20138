// The laser scanner: 361 beams over 180°, the distance to a known wall within
// the model's noise, a door seen as a gap, targets and boxes seen, no echo
// beyond range.
#include "simulator/scanner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim_test_util.h"

namespace ilmr::sim {
namespace {

using testing::Robot;
using testing::WorldFromText;

World Text(const std::string& t) {
  SourceManager sm;
  DiagnosticEngine d;
  return WorldFromText(t, sm, d);
}

TEST(Scanner, BeamsCoverHalfACircle) {
  EXPECT_EQ(hal::LaserScan::kBeams, 361);
  EXPECT_DOUBLE_EQ(hal::LaserScan::BeamAngle(0), -std::numbers::pi / 2);
  EXPECT_NEAR(hal::LaserScan::BeamAngle(180), 0, 1e-15);
  EXPECT_DOUBLE_EQ(hal::LaserScan::BeamAngle(360), std::numbers::pi / 2);
}

TEST(Scanner, DistanceToAWallAheadWithinNoise) {
  const World w = Text("start 0 0 0\nwall 5 -10 5 10\n");
  Rng rng(3);
  const double sigma = 0.01;
  const hal::LaserScan s = Scan({0, 0, 0}, w.Obstacles(), {}, 30, sigma, &rng);
  EXPECT_NEAR(s.ranges[180], 5, 4 * sigma);
  // Beam i hits the wall at 5 / cos(angle).
  double sum = 0;
  int n = 0;
  for (int i = 100; i <= 260; ++i) {
    const double expect = 5 / std::cos(hal::LaserScan::BeamAngle(i));
    EXPECT_NEAR(s.ranges[i], expect, 5 * sigma) << i;
    sum += s.ranges[i] - expect;
    ++n;
  }
  EXPECT_NEAR(sum / n, 0, 3 * sigma / std::sqrt(n));  // unbiased
  // Beams parallel to the wall or pointing away see nothing.
  EXPECT_DOUBLE_EQ(s.ranges[0], 30);
  EXPECT_DOUBLE_EQ(s.ranges[360], 30);
  // Without noise the range is exact.
  EXPECT_NEAR(Scan({0, 0, 0}, w.Obstacles(), {}, 30, sigma, nullptr).ranges[180], 5, 1e-12);
}

TEST(Scanner, ADoorIsAGapInTheWall) {
  // A wall 2 m to the left along the robot's way, with a 1 m door.
  const World w = Text("start 0 0 0\nwall -10 2 10 2\ndoor 2.5 2 3.5 2 d\n");
  ASSERT_EQ(w.walls.size(), 2u);
  const hal::LaserScan s = Scan({0, 0, 0}, w.Obstacles(), {}, 30, 0, nullptr);
  int through = 0, wall = 0;
  for (int i = 181; i < 361; ++i) {
    const double a = hal::LaserScan::BeamAngle(i);
    const double x_at_wall = 2 / std::tan(a);
    if (x_at_wall > 2.55 && x_at_wall < 3.45) {
      EXPECT_GT(s.ranges[i], 2 / std::sin(a) + 0.5) << i;  // sees through the door
      ++through;
    } else if ((x_at_wall < 2.45 || x_at_wall > 3.55) && std::abs(x_at_wall) < 9.5) {
      EXPECT_NEAR(s.ranges[i], 2 / std::sin(a), 1e-9) << i;
      ++wall;
    }
  }
  EXPECT_GE(through, 5);
  EXPECT_GT(wall, 100);
}

TEST(Scanner, SeesBoxesAndTargets) {
  const World w = Text("start 0 0 0\nbox 4 0 1 1\n");
  const hal::LaserScan s = Scan({0, 0, 0}, w.Obstacles(), {}, 30, 0, nullptr);
  EXPECT_NEAR(s.ranges[180], 3.5, 1e-9);
  const Circle ball{{2, 0}, 0.25};
  const hal::LaserScan t = Scan({0, 0, 0}, w.Obstacles(), {&ball, 1}, 30, 0, nullptr);
  EXPECT_NEAR(t.ranges[180], 1.75, 1e-9);
}

TEST(Scanner, RangeLimit) {
  const World w = Text("start 0 0 0\nwall 12 -10 12 10\n");
  const hal::LaserScan s = Scan({0, 0, 0}, w.Obstacles(), {}, 10, 0.01, nullptr);
  EXPECT_DOUBLE_EQ(s.ranges[180], 10);
  EXPECT_DOUBLE_EQ(s.max_range, 10);
}

TEST(Scanner, SimulatorScansFromTheFrontOfTheRobot) {
  const World w = Text("start 0 0 0\nwall 5 -10 5 10\n");
  const RobotModel m = Robot("moro");
  Simulator sim(w, m, {.seed = 1});
  const hal::LaserScan s = sim.CastScan(nullptr);
  const double front = sim.Params().footprint_offset + sim.Params().length / 2 - 0.05;
  EXPECT_NEAR(s.ranges[180], 5 - front, 1e-9);
  ASSERT_TRUE(sim.LatestScan().has_value());
  EXPECT_NEAR(sim.LatestScan()->value.ranges[180], 5 - front, 5 * m.scanner_noise);
}

}  // namespace
}  // namespace ilmr::sim
