// followwall(left|right|middle[, distance]) (seed 4.5.3): a simple version
// over the laser scanner. From the latest scan it fits the wall on the given
// side (both, for middle) as a line and plans a Bezier to a point kAhead
// metres on, at the distance from the wall (middle: half-way between), facing
// along it, then a straight beyond; it re-plans every kWallReplanDistance
// metres driven, as the seed says. Without a wall in sight it goes straight
// ahead. It never ends by itself (break(followwall)); it writes the distance
// driven into dist and value.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "runtime/commands/args.h"
#include "runtime/commands/factories.h"
#include "runtime/commands/movement.h"
#include "runtime/commands/scan_features.h"

namespace ilmr::runtime {
namespace {

using motion::Plan;
using motion::Pose2;

constexpr double kWallReplanDistance = 2.0;  // m, seed 4.5.3
constexpr double kAhead = 3.0;               // m, where the plan rejoins the wall line
constexpr double kBeyond = 2.0;              // m of straight after it
constexpr double kMaxWallAngle = 0.5;        // rad: steeper fits are not followed
// Each plan moves the robot at most this far sideways (m), so a wall far
// away is approached gradually instead of by a sharp turn towards it.
constexpr double kMaxLateralStep = 0.75;

class FollowWall : public PlannedMovement {
 protected:
  bool OpenEnded() const override { return true; }
  bool ExtendsAtEnd() const override { return true; }

  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    const std::string side = WordArg(ctx, 0);
    side_ = side == "right" ? -1 : side == "middle" ? 0 : 1;
    distance_ = NumberArg(ctx, 1).value_or(env.Model().followwall_d);
    if (!std::isfinite(distance_) || distance_ <= 0) {
      return Error{Refusal(DiagId::RunValueOutOfRange, "followwall distance", distance_, 0, "∞")};
    }
    replanned_at_ = Travelled();
    return PlanAlongWall(start, env);
  }

  std::string SensorFaultNote(RuntimeEnv& env) override {
    auto scan = env.Hal().ReadScan();
    if (scan.status == hal::ReadStatus::Stale) {
      return Refusal(DiagId::RunSensorStale, "scanner", fmt::format("{:.2f}", scan.age));
    }
    if (scan.status == hal::ReadStatus::NonFinite)
      return Refusal(DiagId::RunSensorNonFinite, "scanner");
    return {};
  }

  std::optional<Plan> Replan(const motion::VehicleState& s, CommandContext&,
                             RuntimeEnv& env) override {
    if (Travelled() < replanned_at_ + kWallReplanDistance) return std::nullopt;
    replanned_at_ = Travelled();
    Result<Plan> p = PlanAlongWall(s.pose, env);
    if (!p) return std::nullopt;
    return std::move(*p);
  }

 private:
  // The lateral position (robot frame) to aim at, kAhead metres on, and the
  // wall's direction; nullopt without a wall in sight.
  std::optional<std::pair<double, double>> Aim(const Pose2& pose, RuntimeEnv& env) {
    auto scan = env.Hal().ReadScan();
    if (!scan.ok()) return std::nullopt;
    const auto pts = ScanPointsInFrame(scan.value(), pose);
    auto lateral = [&](int s) -> std::optional<std::pair<double, double>> {
      auto w = FitWall(pts, s);
      if (!w || std::abs(std::atan(w->slope)) > kMaxWallAngle) return std::nullopt;
      const double y = w->offset + w->slope * kAhead;
      return std::pair{y - s * distance_ * std::sqrt(1 + w->slope * w->slope), w->slope};
    };
    if (side_ != 0) return lateral(side_);
    auto l = FitWall(pts, 1), r = FitWall(pts, -1);
    if (!l || !r) return std::nullopt;
    const double yl = l->offset + l->slope * kAhead, yr = r->offset + r->slope * kAhead;
    const double slope = (l->slope + r->slope) / 2;
    if (std::abs(std::atan(slope)) > kMaxWallAngle) return std::nullopt;
    return std::pair{(yl + yr) / 2, slope};
  }

  Result<Plan> PlanAlongWall(const Pose2& start, RuntimeEnv& env) {
    const motion::PlanLimits lim = Limits(env);
    const int sign = SpeedSign(env);
    auto aim = Aim(start, env);
    if (!aim) return motion::PlanGoahead(start, kAhead + kBeyond, sign, lim);
    const double lateral = std::clamp(aim->first, -kMaxLateralStep, kMaxLateralStep);
    const Pose2 goal = motion::FromFrame(start, {kAhead, lateral, std::atan(aim->second)});
    Result<Plan> p =
        motion::PlanGotoXY(start, goal.x, goal.y, motion::Rad2Deg(goal.h), false, sign, lim);
    if (!p) return motion::PlanGoahead(start, kAhead + kBeyond, sign, lim);
    Result<Plan> beyond = motion::PlanGoahead(p->goal, kBeyond, sign, lim);
    if (!beyond) return p;
    for (auto& seg : beyond->segments) motion::AppendSegment(*p, std::move(seg));
    p->goal = beyond->goal;
    return p;
  }

  int side_ = 1;
  double distance_ = 1;
  double replanned_at_ = 0;
};

}  // namespace

std::unique_ptr<Command> MakeFollowWall(const CallSite&) {
  return std::make_unique<FollowWall>();
}

}  // namespace ilmr::runtime
