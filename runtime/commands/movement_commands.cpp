// The movement commands that plan once from their arguments (seed 4.5.3):
// goahead, turn (exact, to a side, to a variable's pose), gotoxy, gotorelxy,
// followpath, approach, and followtarget (which re-plans towards a moving
// target). Each only says how to plan; PlannedMovement does the rest.
// Harmful values from variables are refused here with the run-time
// diagnostics (RunCurvatureAboveMax), before anything moves.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "grammar/ascii.h"
#include "runtime/avoidance.h"
#include "runtime/commands/args.h"
#include "runtime/commands/factories.h"
#include "runtime/commands/movement.h"
#include "runtime/commands/scan_features.h"

namespace ilmr::runtime {
namespace {

using motion::Plan;
using motion::Pose2;

// turn(left|right): a quarter turn at this fraction of the maximum curvature.
constexpr double kSideTurnCurvatureFraction = 0.9;
// turn(left|right) looks this far ahead for room (m) and gives up after
// searching this far (m).
constexpr double kTurnLookAhead = 6.0;
constexpr double kMaxTurnSearch = 20.0;
// turn(left|right) waiting for room: it looks at the wall on its side every
// kAlignEvery metres driven and steers onto the line parallel to it within
// kAlignAhead metres when the wall (kAlignMinPoints echoes or more) lies
// between kAlignedAngle and kAlignMaxAngle off its heading (rad).
constexpr double kAlignEvery = 1.0;
constexpr double kAlignAhead = 2.0;
constexpr int kAlignMinPoints = 8;
constexpr double kAlignedAngle = 0.026;  // 1.5°
constexpr double kAlignMaxAngle = 0.35;  // 20°
// turn(left|right) looks for room once the robot is this close to the start
// of its straight (m; linked, the straight begins at the predecessor's goal).
constexpr double kOnStraight = 0.05;
// turn(left|right) with the way ahead blocked before any room backs up at
// most this far (m) through space seen free to find it.
constexpr double kMaxTurnBackUp = 1.0;
// followtarget: re-plan towards the target this often (s).
constexpr double kFollowTargetReplan = 0.5;

Result<Plan> NotFinite(std::string_view what) {
  return RunError(DiagId::RunMoveNotFinite, what);
}

// goahead([distance])
class Goahead : public PlannedMovement {
 protected:
  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    std::optional<double> d = NumberArg(ctx, "distance");
    if (d && !std::isfinite(*d)) return NotFinite("distance");
    open_ = !d.has_value();
    return motion::PlanGoahead(start, d, SpeedSign(env), Limits(env));
  }
  bool OpenEnded() const override { return open_; }
  bool ExtendsAtEnd() const override { return open_; }

 private:
  bool open_ = false;
};

// A goal pose from a variable, or an error saying it holds none.
Result<Pose2> VariableGoal(const CommandContext& ctx) {
  const ArgValue* v = VariableArg(ctx, "target");
  if (v == nullptr) return RunError(DiagId::RunNoTargetVariable);
  // The variable's current fields: a savepos() or sensor that wrote it
  // after this movement was queued counts.
  auto p = PoseOf(ctx.Variable(v->index));
  if (!p) return RunError(DiagId::RunTargetNoPose);
  return *p;
}

// turn(d=angle, c=curvature) | turn(variable) (turn(left|right): SideTurn)
class Turn : public PlannedMovement {
 protected:
  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    const double cmax = env.Model().max_curvature;
    if (ctx.FormHas("target")) {
      Result<Pose2> goal = VariableGoal(ctx);
      if (!goal) return goal.err();
      return motion::PlanGotoXY(start, goal->x, goal->y, motion::Rad2Deg(goal->h), true,
                                SpeedSign(env), Limits(env));
    }
    const double d = NumberArg(ctx, "d").value_or(0), c = NumberArg(ctx, "c").value_or(0);
    if (!std::isfinite(d)) return NotFinite("d");
    if (!std::isfinite(c) || std::abs(c) > cmax) {
      return Error{Refusal(DiagId::RunCurvatureAboveMax, c, cmax)};
    }
    return motion::PlanTurn(start, d, c, SpeedSign(env), Limits(env));
  }
};

// turn(left|right) (seed 4.5.3, Test 2): over the scanner. Where there is
// room to the side it turns at once (a quarter turn at 0.9 of the maximum
// curvature); where there is not, it keeps going straight along the wall,
// looking at every scan, until there is, and then turns into the opening
// (motion::PlanSideTurn). It refuses, stopping the robot, when the way
// ahead is blocked before any room to turn, when no room is found within
// kMaxTurnSearch metres, or without a usable scan.
class SideTurn : public PlannedMovement {
 protected:
  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    side_word_ = WordArg(ctx, "side") == "right" ? "right" : "left";
    side_ = side_word_ == "right" ? -1 : 1;
    searched_from_ = Travelled();
    auto scan = env.Hal().ReadScan();
    if (!scan.ok() && scan.status != hal::ReadStatus::Pending) {
      return Error{Refusal(DiagId::RunTurnNoRoom, side_word_,
                           "the turn needs the scanner: " + ErrorText(ScanFault(scan)))};
    }
    if (SpeedSign(env) < 0) {
      return Error{Refusal(DiagId::RunTurnNoRoom, side_word_,
                           "the scanner cannot look for room while reversing")};
    }
    if (scan.ok()) {
      last_seq_ = scan.reading->seq;
      if (auto p = TryTurn(start, scan.value(), last_seq_, ctx, env)) return std::move(*p);
      if (!note_.message.empty()) return note_;
    }
    committed_ = false;
    straight_from_ = start;
    return motion::PlanGoahead(start, std::nullopt, 1, Limits(env));
  }
  bool OpenEnded() const override { return !committed_; }
  bool ExtendsAtEnd() const override { return !committed_; }

  std::optional<Plan> Replan(const motion::VehicleState& s, CommandContext& ctx,
                             RuntimeEnv& env) override {
    if (committed_) return std::nullopt;
    // Linked onto a running movement, the straight begins at its goal: the
    // robot still drives the predecessor's rest (an arc) until it gets
    // there, and a turn planned along its heading on that arc would not be
    // the turn along the straight.
    const double along = (s.pose.x - straight_from_.x) * std::cos(straight_from_.h) +
                         (s.pose.y - straight_from_.y) * std::sin(straight_from_.h);
    if (along < -kOnStraight) return std::nullopt;
    auto scan = env.Hal().ReadScan();
    if (!scan.ok() || scan.reading->seq == last_seq_ ||
        env.Now() < last_look_ + motion::kCheckPeriod - 1e-9)
      return std::nullopt;
    last_seq_ = scan.reading->seq;
    last_look_ = env.Now();
    if (auto p = TryTurn(s.pose, scan.value(), last_seq_, ctx, env)) return std::move(*p);
    if (note_.message.empty() && Travelled() - searched_from_ > kMaxTurnSearch) {
      note_ = Refusal(DiagId::RunTurnNoRoom, side_word_,
                      fmt::format("no room to turn {} within {} m", side_word_, kMaxTurnSearch));
    }
    if (note_.message.empty() && Travelled() >= aligned_at_ + kAlignEvery) {
      aligned_at_ = Travelled();
      if (auto p = AlongWall(s.pose, scan.value(), env)) {
        straight_from_ = s.pose;
        return std::move(*p);
      }
    }
    return std::nullopt;
  }

  // A refusal found on the way, or the scanner failing, stops and fails it.
  Error SensorFaultNote(RuntimeEnv& env) override {
    if (!note_.message.empty()) return note_;
    if (committed_) return {};
    auto scan = env.Hal().ReadScan();
    return scan.faulty() ? FaultNote(scan) : Error();
  }

 private:
  static Error ScanFault(const hal::SensorRead<hal::LaserScan>& scan) {
    return scan.faulty() ? FaultNote(scan) : Refusal(DiagId::RunScanMissing);
  }

  // The turn from `pose` when the scan and the space seen so far show room
  // for it; otherwise nullopt, and note_ set when the way ahead is blocked
  // before any room.
  std::optional<Plan> TryTurn(const Pose2& pose, const hal::LaserScan& scan, uint64_t seq,
                              CommandContext& ctx, RuntimeEnv& env) {
    const RobotModel& m = env.Model();
    // The scan enters the seen-space map first (obstacle avoidance may not
    // have read it yet), the footprint where the robot stands.
    const auto& odo = env.LastOdometry();
    const Pose2 robot = odo ? Pose2{odo->pose.x, odo->pose.y, odo->pose.h} : pose;
    env.NoteScan(scan, seq, robot);
    // The body from the model (model/body.h), not from where the scanner is:
    // a linked turn plans from the running movement's goal, not from the
    // robot, and the scanner's offset from that pose says nothing of the body.
    const motion::BodyExtent body = env.Body();
    // The scan, and what obstacle avoidance's map keeps of earlier ones: a
    // door's near jamb is beside the scanner, outside its view, by the time
    // the turn into the door is planned (the office's right1 door: planned
    // on the scan alone, MoRo's side swept onto that jamb).
    auto pts = ScanPointsInFrame(scan, {0, 0, 0});
    if (env.Settings().ObsAvoid() != ObsAvoidMode::Off) {
      const auto& kept = env.Avoidance().Map().Points();  // kept up while obsavoid is on
      pts.insert(pts.end(), kept.begin(), kept.end());
    }
    const double half = motion::CheckAreaFor(m.max_curvature, 0, m.robot_width).width / 2;
    const double curvature = kSideTurnCurvatureFraction * m.max_curvature;
    const motion::SeenSpace seen{&env.Seen(), m.robot_width / 2 + motion::kBodyMargin};
    const motion::SideTurn t = motion::PlanSideTurn(pose, side_, curvature, pts, body, half,
                                                    kTurnLookAhead, Limits(env), seen);
    if (t.plan) {
      committed_ = true;
      return t.plan;
    }
    // Room to stop (max_accel) and a margin before what blocks the way.
    const double v = std::abs(env.Settings().Speed());
    const double stopping = v * v / (2 * m.max_accel) + v * motion::kCheckPeriod + 0.3;
    if (t.free_ahead < stopping + motion::kTurnStep) {
      if (auto back = BackUpAndTurn(pose, pts, body, half, curvature, seen, env)) {
        committed_ = true;
        ctx.Note(Refusal(DiagId::RunTurnBacksUp, side_word_, t.free_ahead,
                         back->segments.front().Length()));
        return back;
      }
      note_ = Refusal(DiagId::RunTurnNoRoom, side_word_,
                      fmt::format("no room to turn {} before the way ahead is blocked {:.2f} m on",
                                  side_word_, t.free_ahead));
    }
    return std::nullopt;
  }

  // The way ahead blocked before any room (a robot come through a door onto
  // a corridor's far wall, its front too near that wall for the quarter
  // turn): back up along its heading, only through space seen free (where
  // it came from), to the first point within kMaxTurnBackUp from which the
  // turn has room before it gets back there (PlanSideTurn may still begin
  // it a little ahead, in the middle of an opening). Nullopt when none has.
  std::optional<Plan> BackUpAndTurn(const Pose2& pose, std::span<const motion::Point2> pts,
                                    const motion::BodyExtent& body, double half, double curvature,
                                    const motion::SeenSpace& seen, RuntimeEnv& env) {
    const motion::PlanLimits lim = Limits(env);
    for (double b = motion::kTurnStep; b <= kMaxTurnBackUp + 1e-9; b += motion::kTurnStep) {
      Plan plan;
      motion::RefPath back = motion::ArcPath(pose, 0, b, -1, lim.spacing);
      plan.goal = back.End();
      motion::AppendSegment(plan, std::move(back));
      if (!motion::PlanSeenFree(plan, *seen.map, body, seen.half_width)) return std::nullopt;
      motion::SideTurn t = motion::PlanSideTurn(plan.goal, side_, curvature, pts, body, half,
                                                kTurnLookAhead, lim, seen);
      if (!t.plan || t.turn_at >= b) continue;
      for (auto& seg : t.plan->segments) motion::AppendSegment(plan, std::move(seg));
      plan.goal = t.plan->goal;
      return plan;
    }
    return std::nullopt;
  }

  // While it waits for room it follows the wall on the turn's side (seed
  // 4.5.3: "the robot follows the wall until there is room to turn"), at the
  // distance it has from it: a wall seen at an angle (a corridor that is not
  // along the robot's heading) is met by a Bezier onto the line through the
  // robot parallel to it, then a straight along it. A wall within
  // kAlignedAngle of the heading is already followed; one steeper than
  // kAlignMaxAngle is not the corridor's (a corner, the room beyond it).
  std::optional<Plan> AlongWall(const Pose2& pose, const hal::LaserScan& scan, RuntimeEnv& env) {
    const auto w = FitWall(ScanPointsInFrame(scan, pose), side_);
    if (!w || w->points < kAlignMinPoints) return std::nullopt;
    const double angle = std::atan(w->slope);
    if (std::abs(angle) < kAlignedAngle || std::abs(angle) > kAlignMaxAngle) return std::nullopt;
    const Pose2 goal = motion::FromFrame(pose, {kAlignAhead, kAlignAhead * w->slope, angle});
    Result<Plan> onto =
        motion::PlanGotoXY(pose, goal.x, goal.y, motion::Rad2Deg(goal.h), false, 1, Limits(env));
    if (!onto) return std::nullopt;
    Result<Plan> along = motion::PlanGoahead(onto->goal, std::nullopt, 1, Limits(env));
    if (!along) return std::nullopt;
    for (auto& seg : along->segments) motion::AppendSegment(*onto, std::move(seg));
    onto->goal = along->goal;
    return std::move(*onto);
  }

  std::string side_word_ = "left";
  int side_ = 1;
  bool committed_ = true;
  double aligned_at_ = -1e9;  // distance driven at the last look at the wall
  Error note_;
  uint64_t last_seq_ = UINT64_MAX;
  double last_look_ = -1e9;
  double searched_from_ = 0;
  Pose2 straight_from_;  // where the straight along which it looks begins
};

// gotoxy(x, y[, h][, r]) | gotoxy(variable[, r]); gotorelxy likewise, relative.
class GotoXY : public PlannedMovement {
 public:
  explicit GotoXY(bool relative) : relative_(relative) {}

 protected:
  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    const bool r = FlagArg(ctx, "r");
    double x = 0, y = 0;
    std::optional<double> h;
    if (ctx.FormHas("target")) {
      Result<Pose2> goal = VariableGoal(ctx);
      if (!goal) return goal.err();
      x = goal->x;
      y = goal->y;
      h = motion::Rad2Deg(goal->h);
    } else {
      x = NumberArg(ctx, "x").value_or(0);
      y = NumberArg(ctx, "y").value_or(0);
      h = NumberArg(ctx, "h");
    }
    if (!std::isfinite(x) || !std::isfinite(y) || (h && !std::isfinite(*h)))
      return NotFinite("goal");
    // The task's own `r`: any manoeuvre that gets there (planner.h).
    if (relative_) return motion::PlanGotoRelXY(start, x, y, h, r, SpeedSign(env), Limits(env), r);
    return motion::PlanGotoXY(start, x, y, h, r, SpeedSign(env), Limits(env), r);
  }

 private:
  bool relative_;
};

// The text of the first argument in a call's source: `followpath(p1, r)` → p1
// (a path named like a variable arrives as one; its name is the text).
std::string FirstArgText(std::string_view text) {
  size_t open = text.find('(');
  if (open == std::string_view::npos) return {};
  size_t end = text.find_first_of(",)", open + 1);
  std::string_view a = text.substr(
      open + 1, end == std::string_view::npos ? std::string_view::npos : end - open - 1);
  while (!a.empty() && a.front() == ' ') a.remove_prefix(1);
  while (!a.empty() && a.back() == ' ') a.remove_suffix(1);
  return AsciiLower(a);
}

// Where a manoeuvre may go: the space the scanner has seen free, for the
// robot's body (approach's Reeds–Shepp fallback).
struct SeenRoom {
  const motion::SeenMap* map = nullptr;
  motion::BodyExtent body;
  double half_width = 0;
};
SeenRoom RoomOf(RuntimeEnv& env) {
  return {&env.Seen(), env.Body(), env.Model().robot_width / 2 + motion::kBodyMargin};
}

// The shortest Reeds–Shepp manoeuvre to (x, y, h_deg) (or along the travel
// with no h), used only where the body it sweeps stays in `room`'s space
// seen free: a manoeuvre planned without looking at the obstacles.
std::optional<Plan> SeenManoeuvre(const Pose2& start, double x, double y,
                                  std::optional<double> h_deg, int sign,
                                  const motion::PlanLimits& lim, const SeenRoom& room) {
  if (room.map == nullptr) return std::nullopt;
  Result<Plan> any = motion::PlanGotoXY(start, x, y, h_deg, true, sign, lim,
                                        /*any_manoeuvre=*/true);
  if (!any || !motion::PlanSeenFree(*any, *room.map, room.body, room.half_width))
    return std::nullopt;
  return std::move(*any);
}

// The path `followpath` takes for the way home when the task has none of
// that name.
constexpr std::string_view kHomePath = "home";
// Within this distance of home (m) the way there may be straight, when
// the space it sweeps is seen free.
constexpr double kHomeInSight = 8.0;
// Within this distance of home (m) the robot is there.
constexpr double kAtHome = 0.1;

// followpath(path[, reverse][, backwards])
class FollowPath : public PlannedMovement {
 protected:
  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    std::string name = WordArg(ctx, "path");
    if (name.empty()) name = FirstArgText(ctx.SourceText());
    // One this run has not recorded or created: kept by an earlier run?
    if (Error bad = env.Paths().Fetch(name); !bad.message.empty()) return bad;
    const std::vector<motion::Point2>* pts = env.Paths().FindPath(name);
    if (pts == nullptr && name == kHomePath) return PlanHome(start, ctx, env);
    if (pts == nullptr) {
      return RunError(DiagId::RunPathUnknown, name);
    }
    // A recorded path is followed as it was driven (its headings and cusps).
    Result<Plan> path =
        motion::PlanFollowPath(*pts, FlagArg(ctx, "reverse"), FlagArg(ctx, "backwards"),
                               SpeedSign(env), Limits(env), env.Paths().FindPathTravel(name));
    if (!path) return path;
    // From an off-path start (Figure 56, after a reverse turn) it joins the path.
    return motion::JoinPath(start, *path, Limits(env));
  }

 private:
  // followpath(home): the way back along the way the robot came to where
  // the run started (runtime/trail.h), forwards where it can (reversing
  // only where the robot drove forwards into a dead end); first turning
  // about where the robot faces away from it. Asked for at a positive
  // speed: the way chooses each piece's direction itself.
  Result<Plan> PlanHome(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) {
    if (SpeedSign(env) < 0 || FlagArg(ctx, "reverse") || FlagArg(ctx, "backwards")) {
      return RunError(DiagId::RunNoWayHome,
                      "the way home chooses its own direction (give a positive speed, no "
                      "`reverse` or `backwards`)");
    }
    const auto trail = env.Trail().Points();
    if (trail.size() >= 2) {
      // Home in sight: straight there (a Bezier, else a manoeuvre), where
      // the body sweeps only space seen free (a room the robot came back
      // into, its way in ending in a reverse turn).
      const motion::TrailPoint home = trail.front();
      const double far = motion::Distance(start.x, start.y, home.x, home.y);
      if (far < kAtHome) {
        Plan stay;  // home already
        stay.goal = start;
        return stay;
      }
      if (far < kHomeInSight) {
        if (auto direct =
                SeenManoeuvre(start, home.x, home.y, std::nullopt, 1, Limits(env), RoomOf(env)))
          return std::move(*direct);
      }
    }
    auto way = env.Trail().WayBack(start);
    if (!way) {
      return RunError(DiagId::RunNoWayHome, env.Trail().Points().size() < 2
                                                ? "the robot has not moved since the run started"
                                                : "the robot is not on the way it came");
    }
    Plan about;
    Pose2 from = start;
    if (way->turn_about) {
      const SeenRoom room = RoomOf(env);
      auto turn = motion::PlanTurnAbout(start, way->heading, *room.map, room.body, room.half_width,
                                        Limits(env));
      if (turn) {
        about = std::move(*turn);
        from = about.goal;  // the way is joined from where the turn ends
      } else if (auto ahead = env.Trail().WayBack(start, /*may_turn_about=*/false)) {
        way = std::move(ahead);  // no room to turn about: a way facing as it does
      } else {
        return RunError(
            DiagId::RunNoWayHome,
            fmt::format("it faces {:.0f}° away from the way it came and has no room "
                        "seen free to turn about",
                        motion::Rad2Deg(std::abs(motion::WrapAngle(way->heading - start.h)))));
      }
    }
    Result<Plan> path =
        motion::PlanFollowPath(way->points, false, false, 1, Limits(env), way->travel);
    if (!path) return path;
    Result<Plan> joined = motion::JoinPath(from, *path, Limits(env));
    if (!joined || about.empty()) return joined;
    Plan out = motion::LinkPlans(about, *joined);
    out.goal = joined->goal;
    return out;
  }
};

// Where the target of approach/followtarget is now, measured from the
// robot's front: a variable's pose (its current fields, so a target updated
// by a sensor is followed; findtarget writes the surface point facing the
// robot) or an object the robot sees (camera by colour, scanner by shape).
struct TargetFix {
  Pose2 surface;
  double front_to_surface = 0;
  // Arrive along surface.h (a variable's heading: findtarget's face normal),
  // not along the bearing from the start.
  bool along_heading = false;
};
// The sensor that sees the target: none for a variable; an object with a
// size is the scanner's, anything else the camera's.
std::string_view TargetSensor(CommandContext& ctx, RuntimeEnv& env) {
  if (VariableArg(ctx, "target") != nullptr) return {};
  const ObjectSpec* spec = env.Model().FindObject(WordArg(ctx, "target"));
  const bool sized = spec != nullptr && spec->params.size() >= 2 && !spec->params[0].empty() &&
                     (std::isdigit(static_cast<unsigned char>(spec->params[0][0])) != 0);
  return sized ? "scanner" : "camera";
}

std::optional<TargetFix> TargetNow(CommandContext& ctx, RuntimeEnv& env, std::string* why) {
  if (const ArgValue* v = VariableArg(ctx, "target")) {
    auto p = PoseOf(ctx.Variable(v->index));
    if (!p) {
      *why = "the target variable holds no pose";
      return std::nullopt;
    }
    auto front = env.Front();
    const double d = front ? motion::Distance(front->x, front->y, p->x, p->y) : 0;
    return TargetFix{*p, d, true};
  }
  const std::string object = WordArg(ctx, "target");
  const bool sized = TargetSensor(ctx, env) == "scanner";
  SensorFault fault;
  Error cannot;
  auto fix = env.LocateObject(sized ? "scanner" : "camera", object, &fault, &cannot);
  if (!fix) {
    *why = !fault.message.empty()    ? ErrorText(fault)
           : !cannot.message.empty() ? ErrorText(cannot)
                                     : fmt::format("the robot does not see `{}`", object);
    return std::nullopt;
  }
  // The scanner gives the face's normal: arrive square to it.
  return TargetFix{fix->surface, fix->distance, sized};
}

// A target within reach is faced when its bearing is this far off the way
// the robot drives, at most (rad, 10°).
constexpr double kApproachFacing = 0.175;
// ...and, arriving along a face's normal, the target no farther off the
// way ahead than this (rad, 60°).
constexpr double kApproachAhead = 1.05;
// Held this close (m) to where approach was to stop, it has arrived.
constexpr double kApproachArrived = 0.05;

// A plan that ends with the robot's front `distance` short of the surface
// point `target`, facing it: arriving along target.h when `along` (square to
// the face findtarget saw), else along the bearing from the start. When
// neither a Bezier nor the seed's reverse-and-turn gets there and `room` is
// given, the shortest Reeds–Shepp manoeuvre whose swept body stays in space
// seen free (a target close by, the robot pointing away from it: it turns
// to face it first).
Result<Plan> PlanTowards(const Pose2& start, const Pose2& target, double distance, int sign,
                         const motion::PlanLimits& lim, double front, bool along = false,
                         bool may_reverse = true, const SeenRoom* room = nullptr) {
  const double dx = target.x - start.x, dy = target.y - start.y;
  const double len = std::hypot(dx, dy);
  const double reach = distance + front;
  const double bearing = along ? target.h : std::atan2(dy, dx);
  const double gx = target.x - reach * std::cos(bearing), gy = target.y - reach * std::sin(bearing);
  if (len <= reach + motion::kGoalTolerance) {
    Plan stay;
    stay.goal = start;
    // Close enough; facing it, or with no room to look for a manoeuvre
    // (followtarget), it stays. Close but pointing away, it turns to face
    // the target where the space it would sweep is seen free, else it is
    // refused: done at once would hand manipulate(take) a box behind.
    const double travel = sign < 0 ? motion::WrapAngle(start.h + motion::kPi) : start.h;
    // Faced: arriving along the face's normal (`along`), the heading on it
    // and the target ahead, within kApproachAhead (square to it, a little
    // aside, needs no manoeuvre); else the target's bearing.
    const double to_target = std::abs(motion::WrapAngle(std::atan2(dy, dx) - travel));
    const double off = std::abs(motion::WrapAngle(bearing - travel));
    const bool faced =
        along ? off <= kApproachFacing && to_target < kApproachAhead : to_target <= kApproachFacing;
    if (room == nullptr || faced) return stay;
    if (auto turn = SeenManoeuvre(start, gx, gy, motion::Rad2Deg(bearing), sign, lim, *room))
      return std::move(*turn);
    return RunError(DiagId::RunApproachNotFacing,
                    motion::Rad2Deg(along ? std::max(off, to_target) : to_target));
  }
  Result<Plan> p = motion::PlanGotoXY(start, gx, gy, motion::Rad2Deg(bearing), false, sign, lim);
  if (p || may_reverse) {
    if (p) return p;
    Result<Plan> back =
        motion::PlanGotoXY(start, gx, gy, motion::Rad2Deg(bearing), true, sign, lim);
    if (back || room == nullptr) return back;
    if (auto any = SeenManoeuvre(start, gx, gy, motion::Rad2Deg(bearing), sign, lim, *room))
      return std::move(*any);
    return back;
  }
  // Forwards only (followtarget): too tight for a Bezier, the robot turns
  // towards the target on an arc, at most a quarter circle, and looks again.
  // Any other refusal stands.
  if (p.err().id != DiagId::RunPlanNeedsReverse) return p;
  const double travel = sign < 0 ? motion::WrapAngle(start.h + motion::kPi) : start.h;
  const double rel =
      std::clamp(motion::WrapAngle(std::atan2(dy, dx) - travel), -motion::kPi / 2, motion::kPi / 2);
  if (std::abs(rel) < 1e-3) return p;
  return motion::PlanTurn(start, motion::Rad2Deg(rel),
                          motion::kReverseCurvatureFraction * lim.max_curvature, sign, lim);
}

// approach(target[, distance])
class Approach : public PlannedMovement {
 protected:
  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    const double d = NumberArg(ctx, "distance").value_or(env.Model().approach_d);
    if (!std::isfinite(d) || d < 0) {
      return Error{Refusal(DiagId::RunValueOutOfRange, "approach distance", d, 0, "∞")};
    }
    std::string why;
    auto target = TargetNow(ctx, env, &why);
    if (!target) return RunError(DiagId::RunApproachNoTarget, why);
    const SeenRoom room = RoomOf(env);
    surface_ = target->surface;
    along_ = target->along_heading;
    distance_ = d;
    return PlanTowards(start, target->surface, d, SpeedSign(env), Limits(env), env.FrontOffset(),
                       target->along_heading, /*may_reverse=*/true, &room);
  }

  // Held standing with its front within kApproachArrived of where it was to
  // stop, facing the target: what holds it is the target itself (a charger's
  // face 0.1 m ahead is an obstacle to obstacle avoidance).
  bool ArrivedWhereHeld(const motion::VehicleState& s, RuntimeEnv& env) override {
    if (std::abs(s.speed) > 0.01) return false;
    const double f = env.FrontOffset();
    const double fx = s.pose.x + f * std::cos(s.pose.h), fy = s.pose.y + f * std::sin(s.pose.h);
    const double gap = motion::Distance(fx, fy, surface_.x, surface_.y);
    const double bearing = std::atan2(surface_.y - fy, surface_.x - fx);
    const double face = along_ ? surface_.h : bearing;
    return gap <= distance_ + kApproachArrived &&
           std::abs(motion::WrapAngle(s.pose.h - face)) <= kApproachFacing;
  }

 private:
  Pose2 surface_;
  bool along_ = false;
  double distance_ = 0;
};

// followtarget(target, distance): open-ended; re-plans every 0.5 s, always
// forwards (a target that moves aside is turned towards on an arc, never
// backed away from: the seed's Workpartner followed a walking user).
class FollowTarget : public PlannedMovement {
 protected:
  Result<Plan> MakePlan(const Pose2& start, CommandContext& ctx, RuntimeEnv& env) override {
    distance_ = NumberArg(ctx, "distance").value_or(1.0);
    if (!std::isfinite(distance_) || distance_ <= 0) {
      return Error{Refusal(DiagId::RunValueOutOfRange, "followtarget distance", distance_, 0, "∞")};
    }
    last_plan_ = env.Now();
    sensor_ = TargetSensor(ctx, env);
    object_ = sensor_.empty() ? std::string() : WordArg(ctx, "target");
    std::string why;
    auto target = TargetNow(ctx, env, &why);
    if (!target) {
      Plan stay;  // not seen yet: stand and look again
      stay.goal = start;
      return stay;
    }
    return PlanTowards(start, target->surface, distance_, SpeedSign(env), Limits(env),
                       env.FrontOffset(), false, /*may_reverse=*/false);
  }
  bool OpenEnded() const override { return true; }
  // The camera (or scanner) that sees the target going stale or non-finite
  // fails the movement with the HAL's note and stops the robot, rather than
  // drive on to where the target was last seen (BAD-INPUTS H-01).
  Error SensorFaultNote(RuntimeEnv& env) override {
    if (sensor_.empty()) return {};
    if (sensor_ == "scanner") {
      if (!env.Hal().ReadScan().faulty()) return {};
    }
    SensorFault fault;
    Error cannot;
    env.LocateObject(sensor_, object_, &fault, &cannot);
    return fault;
  }
  std::optional<Plan> Replan(const motion::VehicleState& s, CommandContext& ctx,
                             RuntimeEnv& env) override {
    if (env.Now() < last_plan_ + kFollowTargetReplan) return std::nullopt;
    last_plan_ = env.Now();
    std::string why;
    auto target = TargetNow(ctx, env, &why);
    if (!target) return std::nullopt;
    Result<Plan> p = PlanTowards(s.pose, target->surface, distance_, SpeedSign(env), Limits(env),
                                 env.FrontOffset(), false, /*may_reverse=*/false);
    if (!p) return std::nullopt;
    return std::move(*p);
  }

 private:
  double distance_ = 1;
  double last_plan_ = 0;
  std::string_view sensor_;  // what sees the target (empty: a variable)
  std::string object_;
};

// turn's `side` form is SideTurn, its others Turn.
std::unique_ptr<Command> MakeTurn(const CallSite& site) {
  if (FormHas(site, "side")) return std::make_unique<SideTurn>();
  return std::make_unique<Turn>();
}

// The registration: one row per command, id → factory (factories.h).
// clang-format off
constexpr CommandRow kRows[] = {
    {CommandId::Goahead, Make<Goahead>},
    {CommandId::Turn, MakeTurn},
    {CommandId::GotoXY, Make<GotoXY, false>},
    {CommandId::GotoRelXY, Make<GotoXY, true>},
    {CommandId::FollowPath, Make<FollowPath>},
    {CommandId::Approach, Make<Approach>},
    {CommandId::FollowTarget, Make<FollowTarget>},
};
// clang-format on

}  // namespace

std::span<const CommandRow> MovementCommands() {
  return kRows;
}

}  // namespace ilmr::runtime
