// The simulator as a whole: dead reckoning drifts and fixes correct it,
// collisions are events, the battery drains and charges, requests are
// acknowledged, locate moves the frame, and a seed fixes every number.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "sim_test_util.h"

namespace ilmr::sim {
namespace {

using testing::BundledWorld;
using testing::Robot;
using testing::WorldFromText;

World Text(const std::string& t) {
  SourceManager sm;
  DiagnosticEngine d;
  return WorldFromText(t, sm, d);
}

double DrError(const Simulator& s) {
  return std::hypot(s.DeadReckoning().x - s.TruePose().x, s.DeadReckoning().y - s.TruePose().y);
}

// Drives a curvy course for `seconds` and returns the largest dead-reckoning
// error seen.
double DriveAndMeasure(Simulator& sim, double seconds) {
  double worst = 0;
  for (int i = 0; i < static_cast<int>(seconds / 0.1); ++i) {
    sim.SetDrive({0.5, 0.3 * std::sin(i * 0.02)});
    sim.Advance(0.1);
    worst = std::max(worst, DrError(sim));
  }
  return worst;
}

TEST(Simulator, TimeIsVirtualAndStepped) {
  Simulator sim(BundledWorld("open"), Robot("moro"), {.seed = 1});
  EXPECT_EQ(sim.Now(), 0);
  sim.Advance(2.5);
  EXPECT_EQ(sim.Steps(), 250u);
  EXPECT_DOUBLE_EQ(sim.Now(), 2.5);
}

TEST(Simulator, ReadingsArriveAtTheirRates) {
  Simulator sim(BundledWorld("open"), Robot("moro"), {.seed = 1, .fix_startup = 0});
  sim.Advance(0.05);
  EXPECT_DOUBLE_EQ(sim.LatestOdometry()->stamp, 0);
  sim.Advance(0.05);
  EXPECT_NEAR(sim.LatestOdometry()->stamp, 0.1, 1e-12);  // 10 Hz
  EXPECT_DOUBLE_EQ(sim.LatestFix()->stamp, 0);
  sim.Advance(0.4);
  EXPECT_NEAR(sim.LatestFix()->stamp, 0.5, 1e-12);   // 2 Hz
  EXPECT_NEAR(sim.LatestScan()->stamp, 0.4, 1e-12);  // 5 Hz
}

TEST(Simulator, TheFirstNavigationFixComesAfterTheStartup) {
  Simulator sim(BundledWorld("open"), Robot("moro"), {.seed = 1});
  sim.Advance(0.95);
  EXPECT_FALSE(sim.LatestFix().has_value());
  sim.Advance(0.1);
  ASSERT_TRUE(sim.LatestFix().has_value());
  EXPECT_NEAR(sim.LatestFix()->stamp, sim.Config().fix_startup, 1e-12);
}

TEST(Simulator, DeadReckoningDriftsAndFixesCorrectIt) {
  const SimConfig cfg{.seed = 5};  // the default noise
  Simulator odo_only(BundledWorld("open"), Robot("moro"), cfg);
  odo_only.Submit(1, {hal::RequestKind::LocMode, "odo", 0, {}, {}, {}});
  Simulator fixed(BundledWorld("open"), Robot("moro"), cfg);
  const double drift = DriveAndMeasure(odo_only, 60);
  const double corrected = DriveAndMeasure(fixed, 60);
  RecordProperty("drift_m", std::to_string(drift));
  RecordProperty("corrected_m", std::to_string(corrected));
  EXPECT_EQ(odo_only.CurrentLocMode(), hal::LocMode::Odo);
  EXPECT_GT(drift, 0.2);       // 30 m of odometry alone drifts (about 1 m on this seed)
  EXPECT_LT(corrected, 0.06);  // fixes every 0.5 s keep it within centimetres
  EXPECT_GT(odo_only.LatestOdometry()->value.distance, 25);
}

TEST(Simulator, CollisionWithAWallIsAnEvent) {
  Simulator sim(Text("start 0 0 0\nwall 3 -5 3 5\n"), Robot("moro"), {.seed = 1});
  sim.SetDrive({0.5, 0});
  sim.Advance(10);
  ASSERT_EQ(sim.CollisionCount(), 1u);
  const SimEvent& e = sim.Events()[0];
  EXPECT_EQ(e.kind, SimEvent::Kind::Collision);
  // The front of the footprint touches x = 3.
  const double front = sim.Params().footprint_offset + sim.Params().length / 2;
  EXPECT_NEAR(e.pose.x + front, 3, 0.02);
  EXPECT_GT(e.t, 3);
  EXPECT_LT(e.t, 7);
  EXPECT_NE(e.what.find("3.00"), std::string::npos);
  EXPECT_LT(sim.TruePose().x + front, 3.0);  // it stopped, not passed through
  EXPECT_TRUE(sim.InContact());
  // Backing off ends the contact; driving in again is a second collision.
  sim.SetDrive({-0.3, 0});
  sim.Advance(2);
  EXPECT_FALSE(sim.InContact());
  sim.SetDrive({0.3, 0});
  sim.Advance(5);
  EXPECT_EQ(sim.CollisionCount(), 2u);
}

TEST(Simulator, NoCollisionWhenClear) {
  Simulator sim(BundledWorld("office"), Robot("moro"), {.seed = 1});
  // From the lab straight through the door and down the corridor.
  sim.SetDrive({0.5, 0});
  sim.Advance(40);
  EXPECT_GT(sim.TruePose().x, 12);
  EXPECT_EQ(sim.CollisionCount(), 0u);
}

TEST(Simulator, BoxesAreObstacles) {
  Simulator sim(Text("start 0 0 0\nbox 3 0 0.5 0.5\n"), Robot("diffdrive"), {.seed = 1});
  sim.SetDrive({0.4, 0});
  sim.Advance(10);
  EXPECT_EQ(sim.CollisionCount(), 1u);
}

// Issue 27 item 1: targets and people are solid. A person standing on the
// path is hit (a collision, named, with the robot's speed), not driven
// through; the scanner sees a standing target as it sees a moving one.
TEST(Simulator, APersonStandingOnThePathIsACollision) {
  Simulator sim(Text("start 0 0 0\nperson p1 red 5 0\n"), Robot("moro"), {.seed = 1});
  sim.SetDrive({0.5, 0});
  sim.Advance(20);
  ASSERT_EQ(sim.CollisionCount(), 1u);
  ASSERT_EQ(sim.ContactCount(), 1u);
  const SimEvent& e = sim.Events()[0];
  EXPECT_EQ(e.kind, SimEvent::Kind::Collision);
  EXPECT_EQ(e.what, "person p1");
  EXPECT_NEAR(e.speed, 0.5, 0.01);
  // The front touches the person's near side (x = 4.75) and stops there.
  const double front = sim.Params().footprint_offset + sim.Params().length / 2;
  EXPECT_NEAR(e.pose.x + front, 4.75, 0.02);
  EXPECT_LT(sim.TruePose().x + front, 4.75);
  EXPECT_TRUE(sim.InContact());
}

TEST(Simulator, AStandingTargetIsSolidAndSeenByTheScanner) {
  Simulator sim(Text("start 0 0 0\ntarget t red 4 0 0.2\n"), Robot("moro"), {.seed = 1});
  const hal::LaserScan scan = sim.CastScan(nullptr);
  const double ahead = scan.ranges[hal::LaserScan::kBeams / 2];
  const hal::Pose eye = sim.ScannerMount();
  EXPECT_NEAR(ahead, 4 - 0.2 - eye.x, 0.01);
  sim.SetDrive({0.3, 0});
  sim.Advance(20);
  ASSERT_EQ(sim.CollisionCount(), 1u);
  EXPECT_EQ(sim.Events()[0].what, "target t");
}

TEST(Simulator, APersonWalkingIntoTheParkedRobotIsAContactNotACollision) {
  // The person walks along x = 0.3 across the standing robot's footprint.
  Simulator sim(Text("start 0 0 0\ntarget p2 red 0.3 -3 0.25 path 0.5 0.3 3\n"), Robot("moro"),
                {.seed = 1});
  sim.Advance(10);
  EXPECT_EQ(sim.CollisionCount(), 0u);
  ASSERT_EQ(sim.ContactCount(), 1u);
  const SimEvent& e = sim.Events()[0];
  EXPECT_EQ(e.kind, SimEvent::Kind::Contact);
  EXPECT_EQ(e.what, "person p2");  // a target that walks is a person
  EXPECT_EQ(e.speed, 0);
  // It met the footprint's side (y = -0.3) less the person's radius.
  EXPECT_NEAR(e.t, (3 - 0.3 - 0.25) / 0.5, 0.02);
  EXPECT_DOUBLE_EQ(sim.TruePose().x, 0);
}

TEST(Simulator, ContactsNameWhatTheyTouch) {
  Simulator wall(Text("start 0 0 0\nwall 3 -5 3 5\n"), Robot("moro"), {.seed = 1});
  Simulator box(Text("start 0 0 0\nbox 3 0 0.5 0.5\n"), Robot("moro"), {.seed = 1});
  Simulator dock(Text("start 0 0 0\ncharger 3 0 180\n"), Robot("moro"), {.seed = 1});
  for (Simulator* s : {&wall, &box, &dock}) {
    s->SetDrive({0.4, 0});
    s->Advance(15);
    ASSERT_EQ(s->CollisionCount(), 1u);
  }
  EXPECT_EQ(wall.Events()[0].what, "wall (3.00, -5.00)-(3.00, 5.00)");
  EXPECT_EQ(box.Events()[0].what, "box at (3.00, 0.00)");
  EXPECT_EQ(dock.Events()[0].what, "the charger");
}

TEST(Simulator, BatteryDrainsWithDistanceAndTime) {
  SimConfig cfg{.seed = 1};
  Simulator still(BundledWorld("open"), Robot("moro"), cfg);
  Simulator driving(BundledWorld("open"), Robot("moro"), cfg);
  const double full = still.BatteryVoltage();
  EXPECT_GT(full, Robot("moro").low_battery);
  driving.SetDrive({0.8, 0});
  still.Advance(60);
  driving.Advance(60);
  EXPECT_LT(still.BatteryVoltage(), full);
  EXPECT_LT(driving.BatteryVoltage(), still.BatteryVoltage() - 0.3);
  EXPECT_NEAR(driving.LatestBattery()->value.voltage, driving.BatteryVoltage(), 0.05);
}

TEST(Simulator, LowBatteryAndCharging) {
  SimConfig cfg{.seed = 1};
  cfg.battery_per_s = 1.0;
  Simulator sim(Text("start 0 0 0\ncharger 1.06 0 180\n"), Robot("moro"), cfg);
  sim.SetDrive({0.3, 0});
  sim.Advance(4);
  bool low = false;
  for (const SimEvent& e : sim.Events()) low |= e.kind == SimEvent::Kind::LowBattery;
  EXPECT_TRUE(low);
  // Back on the charger and standing still, it charges.
  cfg.battery_per_s = 0;
  Simulator dock(Text("start 0 0 0\ncharger 1.06 0 180\n"), Robot("moro"), cfg);
  dock.Advance(1);
  EXPECT_TRUE(dock.LatestBattery()->value.charging);
  EXPECT_EQ(dock.Events().back().kind, SimEvent::Kind::Charging);
}

TEST(Simulator, RequestsAreAcknowledgedLater) {
  // A box just in front of Workpartner's front (0.55 m ahead of its front axle).
  Simulator sim(Text("start 0 0 0\nbox 1.3 0 0.4 0.4\n"), Robot("workpartner"), {.seed = 1});
  hal::Request r{hal::RequestKind::Manipulate, "take", 0, {}, {}, {}};
  sim.Submit(7, r);
  EXPECT_FALSE(sim.TakeAck(7).has_value());
  sim.Advance(1);
  EXPECT_FALSE(sim.TakeAck(7).has_value());
  sim.Advance(3);
  auto ack = sim.TakeAck(7);
  ASSERT_TRUE(ack.has_value());
  EXPECT_TRUE(ack->ok);
  EXPECT_FALSE(sim.TakeAck(7).has_value());  // consumed
}

TEST(Simulator, LocateMovesTheNavigationFrame) {
  Simulator sim(BundledWorld("office"), Robot("moro"), {.seed = 2});
  sim.SetPose({10, 20, std::numbers::pi / 2});
  sim.Advance(1);
  const hal::Pose fix = sim.LatestFix()->value.pose;
  EXPECT_NEAR(fix.x, 10, 0.05);
  EXPECT_NEAR(fix.y, 20, 0.05);
  const hal::Pose back = sim.NavToWorld(fix);
  EXPECT_NEAR(back.x, sim.TruePose().x, 0.05);
  EXPECT_NEAR(back.y, sim.TruePose().y, 0.05);
  // Driving "ahead" in the new frame is +y there.
  sim.SetDrive({0.5, 0});
  sim.Advance(4);
  EXPECT_GT(sim.DeadReckoning().y, 21);
  EXPECT_NEAR(sim.DeadReckoning().x, 10, 0.1);
}

TEST(Simulator, CameraSeesTargetsAhead) {
  Simulator sim(Text("start 0 0 0\ntarget b red 4 0.5 0.2\ntarget c blue -4 0 0.2\n"),
                Robot("moro"), {.seed = 1});
  sim.Advance(0.2);
  const auto t = sim.LatestTargets();
  ASSERT_TRUE(t.has_value());
  ASSERT_EQ(t->value.size(), 1u);  // the blue one is behind
  EXPECT_EQ(t->value[0].color, "red");
  EXPECT_NEAR(t->value[0].x, 4, 0.15);
  EXPECT_NEAR(t->value[0].y, 0.5, 0.15);
}

// Runs a fixed drive on a seed and returns the final state's bytes.
std::vector<double> Fingerprint(uint64_t seed) {
  Simulator sim(BundledWorld("office"), Robot("moro"), {.seed = seed});
  for (int i = 0; i < 100; ++i) {
    sim.SetDrive({0.4, 0.2 * std::sin(i * 0.1)});
    sim.Advance(0.1);
  }
  std::vector<double> v{sim.DeadReckoning().x, sim.DeadReckoning().y,
                        sim.DeadReckoning().h, sim.TruePose().x,
                        sim.TruePose().y,      sim.LatestFix()->value.pose.x};
  const hal::LaserScan scan = sim.LatestScan()->value;
  for (double r : scan.ranges) v.push_back(r);
  return v;
}

TEST(Simulator, SameSeedSameStateBitForBit) {
  const auto a = Fingerprint(42), b = Fingerprint(42);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
}

TEST(Simulator, DifferentSeedDifferentNoise) {
  const auto a = Fingerprint(42), b = Fingerprint(43);
  EXPECT_NE(a[0], b[0]);
  EXPECT_NE(a[5], b[5]);
  // The true motion does not depend on the seed.
  EXPECT_DOUBLE_EQ(a[3], b[3]);
  int differ = 0;
  for (size_t i = 6; i < a.size(); ++i) differ += a[i] != b[i];
  EXPECT_GT(differ, 100);
}

TEST(Rng, BoxMullerIsStandardNormal) {
  Rng r(9);
  double sum = 0, sq = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal();
    sum += x, sq += x * x;
  }
  EXPECT_NEAR(sum / n, 0, 0.01);
  EXPECT_NEAR(sq / n, 1, 0.01);
  // The first values of a seed are fixed (mt19937_64 is specified exactly).
  Rng a(1), b(1);
  EXPECT_EQ(a.Uniform(), b.Uniform());
  EXPECT_NE(Rng::Stream(1, 0).Uniform(), Rng::Stream(1, 1).Uniform());
}

}  // namespace
}  // namespace ilmr::sim
