// Plans for the movement commands (seed 4.5.3): the reference paths of
// goahead, turn(d=…,c=…), gotoxy, gotorelxy and followpath, the maximum-
// curvature check with the reverse-and-turn manoeuvre (4.5.2.1, the `r`
// flag), linking (the rest of one plan joined to the next, Test 5) and
// advancestop. Pure: a plan is computed from a start pose and the command's
// arguments; which start pose (measured, or the previous goal for
// `use(goalpos)`) is the caller's choice. Errors are values whose message
// says what was refused and why.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "grammar/result.h"
#include "runtime/pose2.h"
#include "runtime/ref_path.h"

namespace ilmr::motion {

// Reverse-and-turn: each try backs up this far more along an arc...
inline constexpr double kReverseStep = 0.2;  // m
// ...at this fraction of the maximum curvature (margin for the controller)...
inline constexpr double kReverseCurvatureFraction = 0.9;
// ...and gives up after this many tries (more than a full circle for every
// bundled robot: 2π / (0.9 · 0.25) / 0.2 ≈ 140).
inline constexpr int kMaxReverseSteps = 160;
// The way a vehicle can follow (Admissible): between two reference points
// the heading may change by the curvature limit times their distance, times
// this slack, plus this allowance (rad) for the sampling.
inline constexpr double kSampleTurnSlack = 1.5;
inline constexpr double kSampleTurnAllowance = 0.02;
// `r` manoeuvres: a cusp (stop, change of direction) counts as this many
// turning radii of path more; the seed's reverse-and-turn is taken when it is
// at most this factor longer than the shortest Reeds–Shepp manoeuvre.
inline constexpr double kCuspCost = 1.0;
// Its arcs are at this fraction of the maximum curvature: the controller
// keeps room to steer back onto the path after each cusp.
inline constexpr double kManoeuvreCurvatureFraction = 0.75;
inline constexpr double kManoeuvreSlack = 1.3;
// goahead() without a distance: the straight is this long and is extended
// (ExtendOpenEnded) while the command runs.
inline constexpr double kOpenEndedLength = 20.0;  // m

// The longest path one movement may plan (m): 20,000 reference points. A
// goahead(1e9) from a variable must be refused, not allocate gigabytes.
inline constexpr double kMaxPathLength = 1000.0;

struct PlanLimits {
  double max_curvature = 1.333;  // 1/m
  double spacing = kRefSpacing;  // m
};

// A movement: segments driven one after the other. Consecutive segments of
// the same direction are joined into one (no stop); a change of direction
// stops the robot between them.
struct Plan {
  std::vector<RefPath> segments;
  Pose2 goal;                   // the pose the plan ends in (the next `use(goalpos)` start)
  bool reverses_first = false;  // begins with a reverse-and-turn manoeuvre

  bool empty() const { return segments.empty(); }
  double Length() const;
};

// Appends a segment, joining it to the last one when they share direction.
void AppendSegment(Plan& plan, RefPath segment);

// The sign of a speed: −1 for negative (reverse driving), +1 otherwise.
inline int SpeedSign(double speed) {
  return speed < 0 ? -1 : 1;
}

// goahead(d): a straight d metres (negative = backwards; a negative speed
// reverses the direction again). Without d: an open-ended straight.
// Refused: non-finite d, |d| beyond kMaxPathLength.
Result<Plan> PlanGoahead(const Pose2& start, std::optional<double> d, int speed_sign,
                         const PlanLimits& lim);
// Lengthens an open-ended goahead so at least kOpenEndedLength is left.
void ExtendOpenEnded(Plan& plan, double remaining, const PlanLimits& lim);

// turn(d=angle_deg, c=curvature): the exact arc turning the heading by the
// angle (positive left) with |c|; with a negative speed it reverses along the
// arc (turn(d=-90,c=1) after speed(-0.3) backs up turning right). Refused:
// c = 0, |c| beyond the maximum, non-finite values, an arc longer than
// kMaxPathLength.
Result<Plan> PlanTurn(const Pose2& start, double angle_deg, double curvature, int speed_sign,
                      const PlanLimits& lim);

// gotoxy(x, y[, h][, r]): the Bezier of equations (2)–(3) from start to the
// goal (h in degrees; without h the goal heading is the bearing from the start
// to the goal). A path the vehicle cannot follow (Admissible) is refused
// unless `allow_reverse`: then the robot first backs up turning towards the
// goal until the path from there is admissible (the seed's reverse-and-turn),
// and with `any_manoeuvre` — the task's own `r`, which asks for it — the
// shortest Reeds–Shepp manoeuvre where that is shorter or the only way (a
// goal behind or beside the robot). The planner's other callers (obstacle
// avoidance's ways back, turn(variable)) keep to the seed's manoeuvre: they
// reverse only where the task did not ask; approach and followpath(home)
// take a Reeds–Shepp manoeuvre only where its swept body stays in space the
// scanner has seen free. A goal farther than kMaxPathLength is refused.
Result<Plan> PlanGotoXY(const Pose2& start, double x, double y, std::optional<double> h_deg,
                        bool allow_reverse, int speed_sign, const PlanLimits& lim,
                        bool any_manoeuvre = false);
// gotorelxy: x ahead and y left of the start pose, h relative to its heading.
Result<Plan> PlanGotoRelXY(const Pose2& start, double dx, double dy, std::optional<double> dh_deg,
                           bool allow_reverse, int speed_sign, const PlanLimits& lim,
                           bool any_manoeuvre = false);

// followpath(points[, reverse][, backwards]): `backwards` follows the points
// from the last to the first; `reverse` drives backwards (a negative speed
// flips it again). Refused: fewer than two distinct points, non-finite
// points, a polyline longer than kMaxPathLength.
//
// A recorded path also gives `travel`, how the robot drove it (one per
// point): it is then followed as driven — each run of one recorded
// direction a segment, a cusp where the robot stopped and reversed (a
// reversing piece is retraced reversing, the plan stopping between), and
// the travel tangent at each point the robot's recorded heading (its
// opposite on a reversing piece), not the neighbours' chord: a 0.5 m chord
// of turn(left)'s arc at 1.2 1/m is 17° off the tangent, and the path
// would end that much askew (Figure 20's Followpath(ToDoor,backwards)). A
// recorded heading more than kTravelChordTolerance off its chord (a turn
// on the spot between two points) gives way to the chord.
struct RecordedTravel {
  double h = 0;  // the vehicle heading at the point, rad
  int dir = 1;   // +1 forwards, −1 reversing: how it reached the point (the first: how it left)
};
inline constexpr double kTravelChordTolerance = 0.785;  // rad, 45°
Result<Plan> PlanFollowPath(std::span<const Point2> points, bool reverse, bool backwards,
                            int speed_sign, const PlanLimits& lim,
                            std::span<const RecordedTravel> travel = {});

// followpath from where the robot stands (seed Figure 56: after TURN1's
// reverse turn the robot is metres beside the path's first point): a start
// within kJoinTolerance of the path's first point, heading along it, drives
// the path as it is. Otherwise the robot joins the path: a Bezier of
// equations (2)–(3), or first an arc (to either side, kJoinArcStep at a
// time up to half a circle or kMaxJoinArc) and then the Bezier, each at no
// more than kJoinCurvatureFraction of the maximum curvature, onto the first
// point within kMaxJoinAhead ahead of the robot's projection on the path that
// it reaches; the path goes on from there. Refused when there is no such way.
inline constexpr double kJoinTolerance = 0.15;         // m
inline constexpr double kJoinHeadingTolerance = 0.35;  // rad (20°)
inline constexpr double kJoinCurvatureFraction = 0.8;
inline constexpr double kJoinStep = 0.2;       // m between join points on the path
inline constexpr double kJoinArcStep = 0.4;    // m between arc lengths tried
inline constexpr double kMaxJoinArc = 16.0;    // m (half of Workpartner's gentle circle)
inline constexpr double kMaxJoinAhead = 30.0;  // m along the path
Result<Plan> JoinPath(const Pose2& start, const Plan& path, const PlanLimits& lim);

// Linking: the rest of the running plan with `next` (planned from the rest's
// end pose) joined after it.
Plan LinkPlans(const Plan& rest, const Plan& next);

// Whether to link at all (docs/MOTION.md, "Linking"): joined without a stop,
// the wheel, turning at curinc, needs L = |v|·Δc/curinc metres to change the
// curvature by Δc, and since the controller's look-ahead begins the change
// before the junction the heading runs off by about Δc·L/8 on either side of
// it. A movement links only where that is at most kLinkHeadingError (rad).
// Test 5's goahead onto turn(c=0.5) runs 0.5° off at 0.3 m/s and 1.1° at
// 0.6 m/s and links; turn(left)'s arc at 1.2–1.33 1/m onto a straight at
// 0.3 m/s (3.1–3.8°; linked it swung ±17°) and Figure 20's followpath arc at
// +1.2 onto its reverse turn at −0.6 (7°) do not.
inline constexpr double kLinkHeadingError = 0.05;
// Δc is taken over the next path's first kLinkCurvatureWindow metres (m).
inline constexpr double kLinkCurvatureWindow = 0.2;

// |v|·Δc²/(8·curinc): the heading error (rad) of a curvature step Δc at
// speed v with the curvature rate curinc (1/m/s; at most 1e-6 counts as 1e-6).
double LinkHeadingError(double speed, double curvature_step, double curinc);

// Δc: the largest difference between `next`'s vehicle curvature over its
// first kLinkCurvatureWindow metres and both `end` (the running path's end
// curvature) and `now` (the robot's measured one).
double LinkCurvatureStep(const RefPath& next, double end, double now);

// advancestop(d): the plan stopping d metres short of its end.
Plan AdvanceStop(const Plan& plan, double d);

}  // namespace ilmr::motion
