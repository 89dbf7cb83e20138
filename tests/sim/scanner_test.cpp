// The laser scanner: 361 beams over 180°, the distance to a known wall within
// the model's noise, a door seen as a gap, targets and boxes seen, no echo
// beyond range.
#include "simulator/scanner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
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

// Beam directions are kept for scans from the same heading (scanner.cpp,
// BeamDirections): a scan after a scan from that heading, and after one from
// another heading, is each beam's own CastRay bit for bit.
TEST(Scanner, KeptBeamDirectionsGiveEachRaysOwnRangeBitForBit) {
  const std::vector<Segment> segs = {
      {{3, -4}, {3.5, 4}}, {{-2, 2.2}, {4, 2.6}}, {{-1, -3}, {2, -2}}};
  const hal::Pose a{0.1, 0.2, 0.7}, b{0.1, 0.2, -2.9};
  for (const hal::Pose& p : {a, a, b, a, b, b}) {
    const hal::LaserScan s = Scan(p, segs, {}, 30, 0, nullptr);
    for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
      const double own = CastRay({p.x, p.y}, p.h + hal::LaserScan::BeamAngle(i), segs, {}, 30);
      ASSERT_EQ(std::bit_cast<uint64_t>(own),
                std::bit_cast<uint64_t>(s.ranges[static_cast<size_t>(i)]))
          << "beam " << i << " heading " << p.h;
    }
  }
}

// The grid index gives the brute-force scan bit for bit (ranges,
// intensities, the noise drawn), in every bundled world, from poses inside
// and outside the walls, at every heading, and for rays that run along grid
// lines and through segment ends.
TEST(Scanner, TheIndexedScanIsTheBruteForceScanBitForBit) {
  size_t beams = 0;
  for (std::string_view name : BundledWorldNames()) {
    SCOPED_TRACE(std::string(name));
    SourceManager sm;
    DiagnosticEngine d;
    auto w = LoadWorld(name, sm, d);
    ASSERT_TRUE(w.has_value());
    const std::vector<Segment> segs = w->Obstacles();
    const std::vector<Segment> refl = w->Reflectors();
    const SegmentIndex index(segs);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const Segment& s : segs) {
      x0 = std::min({x0, s.a.x, s.b.x});
      y0 = std::min({y0, s.a.y, s.b.y});
      x1 = std::max({x1, s.a.x, s.b.x});
      y1 = std::max({y1, s.a.y, s.b.y});
    }
    Rng pick(17);
    std::vector<hal::Pose> poses;
    for (int k = 0; k < 60; ++k) {
      poses.push_back({x0 - 2 + (x1 - x0 + 4) * pick.Uniform(0, 1),
                       y0 - 2 + (y1 - y0 + 4) * pick.Uniform(0, 1), pick.Uniform(-3.2, 3.2)});
    }
    // Axis-aligned headings, segment end points as origins.
    for (const Segment& s : segs) {
      poses.push_back({s.a.x, s.a.y, 0});
      poses.push_back({s.b.x, s.b.y, std::numbers::pi / 2});
      if (poses.size() > 200) break;
    }
    poses.push_back({w->start.x, w->start.y, w->start.h});
    for (const hal::Pose& p : poses) {
      for (double range : {30.0, 4.0}) {
        Rng a(5), b(5);
        const Circle ball{{p.x + 1, p.y}, 0.2};
        const hal::LaserScan brute = Scan(p, segs, {&ball, 1}, range, 0.01, &a, refl);
        const hal::LaserScan fast = Scan(p, index, {&ball, 1}, range, 0.01, &b, refl);
        for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
          const auto k = static_cast<size_t>(i);
          ASSERT_EQ(std::bit_cast<uint64_t>(brute.ranges[k]),
                    std::bit_cast<uint64_t>(fast.ranges[k]))
              << "beam " << i << " from " << p.x << "," << p.y << "," << p.h;
          ASSERT_EQ(brute.intensity[k], fast.intensity[k]);
        }
        EXPECT_EQ(a.Uniform(0, 1), b.Uniform(0, 1));  // the same draws
        beams += hal::LaserScan::kBeams;
      }
    }
  }
  EXPECT_GT(beams, 100000u);
}

// The indexed scan places each obstacle once per scan (the beams it can hit,
// a lower bound on its distance): bit for bit the brute force's ranges and
// intensities (noise off, so a −0 range would show) where that placement is
// ill-conditioned: scanners on a segment's line or extension, a hair off a
// wall, at wall corners, inside and on the edge of circles, at headings far
// outside ±π, zero-length and tiny segments, beams through segment ends.
TEST(Scanner, TheIndexedScanIsTheBruteForceScanAtDegeneratePoses) {
  Rng pick(23);
  std::vector<Segment> segs = {{{0, 0}, {4, 0}},
                               {{4, 0}, {4, 3}},
                               {{4, 3}, {0, 3}},
                               {{0, 3}, {0, 0}},
                               {{6, 0}, {9, 0}},
                               {{1, 1}, {1, 1}},
                               {{2, 1.5}, {2 + 1e-9, 1.5}},
                               {{-3, -3}, {-1, 5}},
                               {{5, -2}, {5, -2 + 1e-13}},
                               {{-2, 1}, {-2, 1}}};
  for (int k = 0; k < 40; ++k) {
    const Vec2 a{pick.Uniform(-8, 12), pick.Uniform(-6, 8)};
    const double ang = pick.Uniform(-3.2, 3.2), len = pick.Uniform(0.01, 6);
    segs.push_back({a, {a.x + len * std::cos(ang), a.y + len * std::sin(ang)}});
  }
  const std::vector<Segment> refl = {segs[1], segs[4], segs[12]};
  const SegmentIndex index(segs);
  std::vector<hal::Pose> poses;
  for (const Segment& s : segs) {
    const Vec2 e = s.b - s.a;
    for (double u : {-0.5, 0.0, 0.25, 0.5, 1.0, 2.0, -3.0}) {
      const Vec2 at = s.a + u * e;
      for (double off : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, -1e-9}) {
        const double h = std::atan2(e.y, e.x) + (off == 0 ? 0 : pick.Uniform(-3.2, 3.2));
        poses.push_back({at.x - off * e.y, at.y + off * e.x, h});
      }
    }
  }
  for (double h : {0.0, std::numbers::pi / 2, -std::numbers::pi, std::numbers::pi, 1e3, -77.7}) {
    poses.push_back({0, 0, h});
    poses.push_back({2, 1.5, h});
    poses.push_back({1.5, 0.0, h});
  }
  std::vector<Circle> balls = {{{2, 2}, 0.3}, {{7, 1}, 0}, {{3, 1}, 1e-12}};
  for (const hal::Pose& p : poses) {
    balls.push_back({{p.x + 0.2, p.y}, 0.2});        // the scanner on its edge
    balls.push_back({{p.x - 0.1, p.y + 0.1}, 0.5});  // the scanner inside
    for (double range : {30.0, 2.0, 1e-3}) {
      const hal::LaserScan brute = Scan(p, segs, balls, range, 0, nullptr, refl);
      const hal::LaserScan fast = Scan(p, index, balls, range, 0, nullptr, refl);
      for (int i = 0; i < hal::LaserScan::kBeams; ++i) {
        const auto k = static_cast<size_t>(i);
        ASSERT_EQ(std::bit_cast<uint64_t>(brute.ranges[k]), std::bit_cast<uint64_t>(fast.ranges[k]))
            << "beam " << i << " from " << p.x << "," << p.y << "," << p.h << " range " << range;
        ASSERT_EQ(brute.intensity[k], fast.intensity[k]) << "beam " << i;
      }
    }
    balls.resize(3);
  }
}

TEST(Scanner, AnEmptyIndexSeesNothing) {
  const SegmentIndex none{std::vector<Segment>{}};
  const hal::LaserScan s = Scan({0, 0, 0}, none, {}, 10, 0, nullptr);
  for (double r : s.ranges) EXPECT_EQ(r, 10);
}

}  // namespace
}  // namespace ilmr::sim
