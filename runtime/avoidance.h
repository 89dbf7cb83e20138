// Obstacle avoidance as a subsumption behaviour (seed 4.3, 4.5.7, Figures
// 34–35). Robot-independent: the caller hands in the scans as points in the
// dead-reckoning frame, the measured state and the running movement's
// remaining plan, and applies what the behaviour decides (runtime/commands/
// runtime_env.cpp does this for every movement, so no movement command knows
// about obstacles).
//
// The pieces, each a pure function or a small value type, testable without a
// robot:
//   - the environmental map: the points of the latest scans; older points
//     are kept while they lie outside the new scan's field of view and within
//     kMapKeep of the robot (the seed keeps points behind the robot "until the
//     distance has increased over 3 meters");
//   - the check area of equations (11)–(12): length max(1/R_max + 2v, 0.5)
//     ahead of the robot's front, width 1.2 × robot_width, laid along the
//     *curved* reference path the robot is about to drive (a band of that
//     width around the path, not a fixed rectangle);
//   - the detour: the path shifted sideways by the smallest offset whose band
//     is free, reached by a Bezier before the obstacle and left when the rear
//     of the robot has passed it (Figure 34 C–H);
//   - the rejoin: from where the robot stands back to the rest of the
//     movement's path (what a movement does when the behaviour hands back).
//
// The state machine (Figure 35): Watching (OBS_CONTROL = 0: the movement
// drives), Avoiding (OBS_CONTROL = 1: the behaviour's own path follower
// drives the detour), Holding (stopped: no way around, obsavoid(stop), or no
// usable scan — the check fails closed), Waiting (the way is free again;
// the security wait before the movement takes over). Held longer than the
// stall timeout, it fails the movement with a note saying why.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "grammar/diagnostics.h"
#include "grammar/enum_names.h"
#include "runtime/path_follower.h"
#include "runtime/planner.h"
#include "runtime/pose2.h"
#include "runtime/ref_path.h"
#include "runtime/seen_map.h"

namespace ilmr::motion {

// Map points farther than this from the robot are dropped (m, seed 4.5.7).
inline constexpr double kMapKeep = 3.0;
// Echoes farther than this from the scanner do not enter the map (m): the
// check area and a detour never reach beyond it.
inline constexpr double kMapRange = 8.0;
// Equation (11)'s floor and factor, equation (12)'s factor.
inline constexpr double kCheckMinLength = 0.5;    // m
inline constexpr double kCheckSpeedFactor = 2.0;  // s
inline constexpr double kCheckWidthFactor = 1.2;
// The check runs when a new scan is there, at most this often (the seed's
// 2–4 Hz environmental map).
inline constexpr double kCheckPeriod = 0.25;  // s
// After the way is free again, this long before the movement drives on.
inline constexpr double kSecurityWait = 1.0;  // s
// Detours: lateral offsets tried in steps of kDetourStep up to kMaxDetour.
inline constexpr double kDetourStep = 0.05;  // m
inline constexpr double kMaxDetour = 3.0;    // m
// A shift that keeps the seed's band free is taken up to this many steps
// beyond the smallest that keeps only the padded footprint free.
inline constexpr int kBandShiftSteps = 2;
// Margin between the robot's front or rear and the obstacle where a detour
// begins and ends along the path (m).
inline constexpr double kDetourMargin = 0.25;
// Obstacles closer together than this along the path (m, plus the robot's
// length) are driven around as one.
inline constexpr double kObstacleGap = 0.3;
// How far along the path an obstacle's extent is looked for (m).
inline constexpr double kMaxObstacleExtent = 6.0;

// Equations (11)–(12).
// The check has two parts: the seed's area, a band `width` wide along the
// path from the robot's front to `length` ahead of it; and the body itself
// (`body_width` + kBodyMargin either side, front to rear) swept along the
// path until its front reaches the area's end, so what a curve's front and
// rear sweep counts too, but a wall beside or behind the robot outside its
// own footprint does not block (the jambs of a door it turns into).
inline constexpr double kBodyMargin = 0.03;  // m either side of the body
struct CheckArea {
  double length = kCheckMinLength;  // m ahead of the robot's front
  double width = 0;                 // m, the whole band
  double body_width = 0;            // m, the robot's width
};
CheckArea CheckAreaFor(double max_curvature, double speed, double robot_width);

// The body along the heading, from the reference point whose pose odometry
// reports: `front` metres ahead of it to `rear` metres behind it.
struct BodyExtent {
  double front = 0.96;
  double rear = 0.24;
};

// The environmental map of seed 4.5.7: (x, y) points in the dead-reckoning
// frame.
// How far (m) before an old point a new beam may end and still count as
// seeing it again (scanner noise, the beams' spacing on an oblique wall).
inline constexpr double kRaySlack = 0.1;
class ObstacleMap {
 public:
  // A new scan: its echoes (dead-reckoning frame), the scanner's pose when
  // it was taken and its range; `ranges`, when given, are the scan's beams
  // from −90° to +90° of the scanner's heading, evenly spaced (a beam with
  // no echo reads at least `range`). An old point inside the new scan's
  // field of view (±90° of the scanner's heading, the edge beams included,
  // within its range) is forgotten when the beam towards it ends within
  // kRaySlack of it or beyond it — the scan saw it again (its new echo
  // replaces it) or saw through where it was (it has moved on: a walking
  // person); it is kept while a nearer echo hides it (unknown is not
  // free). Without `ranges` every beam counts as seeing through. Old points
  // farther than kMapKeep from `robot` are dropped.
  void Update(std::span<const Point2> echoes, const Pose2& scanner, double range,
              const Pose2& robot, std::span<const double> ranges = {});
  // Forgets the points inside the robot's own footprint at `robot` (`body`
  // along the heading, `half_width` either side: the runtime gives the
  // guard's, width + kGuardMargin): no obstacle stands where the robot is. Behind the scanner no
  // beam can clear them, so echoes of a person who brushed past the robot held it until
  // stall_timeout (the soak).
  void ForgetUnder(const Pose2& robot, const BodyExtent& body, double half_width);
  void Clear() { points_.clear(); }
  const std::vector<Point2>& Points() const { return points_; }

 private:
  std::vector<Point2> points_;
};

// A map point inside the band of half-width `half_width` around the plan,
// at arc length `s` of the plan (all segments counted in driving order).
struct PathHit {
  double s = 0;
  Point2 point;
};
// The first map point (smallest s) within `half_width` of the plan between
// arc lengths `from` and `to`.
std::optional<PathHit> FirstHit(const Plan& plan, double from, double to, double half_width,
                                std::span<const Point2> map);
// The first hit in the check area: from the reference point to
// front + area.length along the plan.
std::optional<PathHit> CheckPath(const Plan& plan, const CheckArea& area, const BodyExtent& body,
                                 std::span<const Point2> map);

// The way is free for the body (the free-shift and "way is free" decisions,
// issue 27 item 3): the robot's whole footprint, `margin` larger on every
// side (the protective field's `field_margin`), swept along the plan from
// arc length `from` to `to` (a pose every 0.1 m and the last). The first
// pose whose padded footprint holds a map point: its arc length (of the
// reference point) and the point. A point already inside the padding where
// the robot stands (the plan's first pose) but outside its body counts only
// when the bare body would touch it: the margin cannot be had there, and
// the guard keeps the body off it.
struct BodyClearance {
  BodyExtent body;
  double half_width = 0.3;  // robot_width / 2
  double margin = 0.02;     // m on every side: the model's field_margin
};
std::optional<PathHit> BodyHit(const Plan& plan, double from, double to, const BodyClearance& bc,
                               std::span<const Point2> map);
// The lane (m) the path runs through at arc length `s`: in the frame of the
// pose there, of the map points beside the body's length (front to rear,
// within kMaxDetour either side), the nearest on the left to the nearest on
// the right. 2 × kMaxDetour when one side is open or when the two lie less
// than half the robot's width apart (something on the path, not a gap).
double LaneWidthAt(const Plan& plan, double s, const BodyExtent& body, double robot_width,
                   std::span<const Point2> map);

// A detour around the obstacle `hit` on `rest` (the movement's remaining
// plan, starting at the robot): the plan to follow and where (arc length of
// that plan) control goes back to the movement.
struct Detour {
  Plan plan;
  double offset = 0;  // m, positive left of the path
  double hand_back = 0;
  bool band_free = false;  // a shift whose sweep keeps the seed's band free too
  bool onto_goal = false;  // PlanOntoGoal's: a way onto the goal
  double room = 0;         // PlanOntoGoal's: the least sideways room of the swept footprint (m)
};
struct DetourConfig {
  BodyExtent body;
  double half_width = 0.36;
  double body_half_width = 0.32;  // robot_width / 2 + margin: the swept footprint's
  double margin = 0.02;           // m, the field's margin, also ahead and behind
  bool onto_goal = false;         // look for another way onto the goal anyway
  double onto_margin = 0.02;      // PlanOntoGoal: room beyond the padding (kOntoMargin)
  PlanLimits limits;
  int speed_sign = 1;
  double max_offset = kMaxDetour;
};
// The smallest lateral offset (both sides tried, nearest first) whose path
// keeps the swept footprint and `margin` (BodyHit) free of map points — or,
// within kBandShiftSteps more, the smallest that keeps the seed's band
// (`half_width`) free as well, the seed's room where there is room. When
// there is none or the goal lies right behind the obstacle, and the obstacle
// lies within a robot's length (+ kDetourMargin) of the goal or `onto_goal`
// (the jambs of a door the movement drives into: no room to come back onto
// the path), or the goal lies within kOntoLook (a door crossed at a slant,
// which no shift straightens): PlanOntoGoal. nullopt when neither exists.
//
// PlanOntoGoal: a Bezier of equation (2) from the robot onto the goal with
// other handle lengths (kOntoHandleMin…kOntoHandleMax × trajdist at either
// end) whose swept footprint, padded by `margin`, keeps kOntoMargin more
// (scan noise) from every map point: the roomiest (Detour::room); the
// movement hands back at the goal.
inline constexpr double kOntoHandleMin = 0.2;
inline constexpr double kOntoHandleMax = 0.8;
inline constexpr double kOntoHandleStep = 0.1;
inline constexpr double kOntoMargin = 0.02;  // m
// A way onto the goal with less room than kOntoMargin + kOntoRefine beyond
// the padded footprint is refined at each check (and a movement's own path
// with less is replaced by the roomiest way near the goal).
inline constexpr double kOntoRefine = 0.03;  // m
// The sweep's pose spacing when the room onto the goal is measured (m):
// kSweepStep's 0.1 m missed 2–3 cm at a turning front corner.
inline constexpr double kOntoSweepStep = 0.05;
// A way onto the goal with less room than kOntoMargin + kOntoRefine beyond
// the padded footprint is driven at most this fast (m/s).
inline constexpr double kOntoTightSpeed = 0.15;
// Below this speed (m/s) the robot stands for the behaviour.
inline constexpr double kStandstill = 0.02;
std::optional<Detour> PlanDetour(const Pose2& robot, const Plan& rest, const PathHit& hit,
                                 std::span<const Point2> map, const DetourConfig& cfg);
std::optional<Detour> PlanOntoGoal(const Pose2& robot, const Plan& rest,
                                   std::span<const Point2> map, const DetourConfig& cfg);
// Where the rest of a movement ends this near (m of path), the behaviour
// also sweeps the footprint along all of it: a door the goal lies in is seen
// while there is still room to plan the way in (PlanOntoGoal), not only when
// the check area reaches the jamb (Figure 27's gotoxy(door): then MoRo's
// front corner was already on the far jamb's line).
inline constexpr double kOntoLook = 5.0;

// Back to the movement's path from `robot`: a Bezier to the nearest point
// ahead on `rest` that can be reached within kRejoinCurvatureFraction of the
// curvature limit (else within the limit), then the rest of the path from
// there; the rest itself when the robot is on it; a reverse-and-turn to the
// goal as the last resort. The gentler rejoin is one the controller can
// follow: at the limit, MoRo overshot the path by 0.23 m and 38°.
inline constexpr double kRejoinCurvatureFraction = 0.5;
Result<Plan> RejoinPlan(const Pose2& robot, const Plan& rest, int speed_sign,
                        const PlanLimits& lim);

// turn(left|right) over the scanner (seed 4.5.3, Test 2): where along the
// straight ahead of `start` a quarter turn to `side` (+1 left, −1 right) at
// `curvature` has room — the band of `half_width` around the arc and a
// straight beyond it free of map points and, given a seen-space map
// (runtime/seen_map.h), the body swept along the straight, the arc and the
// straight beyond it through cells the scanner has seen free — and the
// plan: the straight to there, then the arc. Unseen space is never room:
// where the room runs on into space not seen yet (the far side of a table),
// or there is none seen yet, there is no plan and the caller keeps going
// straight, looking again at the next scan. Where the free stretch is short
// (an opening in a wall) the turn begins in its middle, so the robot turns
// into the opening centred; where there is room at once it turns at once;
// where the room begins where unseen space ends (beside a robot that has
// just started: a scanner that looks ahead has not seen beside it), the turn
// begins where the room does.
struct SideTurn {
  std::optional<Plan> plan;
  double turn_at = 0;     // m of straight before the arc
  double free_ahead = 0;  // m the robot's front may still go straight
  double seen_ahead = 0;  // m of that straight the body sweeps through seen-free cells
};
class SeenMap;
// The space seen (nullptr: every point not in `map` counts as free, the
// scan-only check) and the body's half width checked against it.
struct SeenSpace {
  const SeenMap* map = nullptr;
  double half_width = 0.33;
};
// Turn candidates are this far apart along the straight (m)...
inline constexpr double kTurnStep = 0.1;
// ...and a free stretch longer than this counts as open (m): the turn then
// begins this far into it at most, halfway.
inline constexpr double kTurnOpening = 2.5;
// The arc is checked together with this much straight after it (m).
inline constexpr double kTurnExit = 1.5;
SideTurn PlanSideTurn(const Pose2& start, int side, double curvature, std::span<const Point2> map,
                      const BodyExtent& body, double half_width, double look_ahead,
                      const PlanLimits& lim, const SeenSpace& seen = {});

// Whether the body (`body` along the heading, `half_width` either side)
// swept along the whole of `plan` passes only cells the scanner has seen
// free (SweepSeen over its poses every kSeenCell): a manoeuvre planned
// without a look at the obstacles (a reverse-and-turn, a Reeds–Shepp word)
// is driven only through space seen free, never through unseen space
// behind the robot.
bool PlanSeenFree(const Plan& plan, const SeenMap& map, const BodyExtent& body, double half_width);
// What that sweep meets: Free, Occupied when any point lies in a cell seen
// occupied, else Unknown (SweepSeen).
SeenMap::Cell PlanSeen(const Plan& plan, const SeenMap& map, const BodyExtent& body,
                       double half_width);

// Turning about to `heading` where a U-turn has no room (followpath(home)
// in a corridor): arcs at kTurnAboutCurvature of the maximum curvature,
// forwards and reversing by turns, each as long as the body
// (kTurnAboutMargin more all round) swept along it stays in space the
// scanner has seen free, until the heading is within kTurnAboutDone of
// `heading`. Turning either way is tried, the one of fewer arcs (then the
// shorter) kept. Nullopt when an arc would be shorter than
// kMinTurnAboutMove or more than kMaxTurnAboutMoves are needed.
inline constexpr double kTurnAboutCurvature = 0.9;
inline constexpr double kTurnAboutMargin = 0.05;  // m
inline constexpr double kTurnAboutDone = 0.26;    // rad, 15°
inline constexpr int kMaxTurnAboutMoves = 12;
inline constexpr double kMinTurnAboutMove = 0.05;  // m
std::optional<Plan> PlanTurnAbout(const Pose2& start, double heading, const SeenMap& map,
                                  const BodyExtent& body, double half_width, const PlanLimits& lim);

// The guard on the robot's own way (every control period, not only when a
// new scan is there): the footprint (its width + kGuardMargin either side)
// swept along the arc the robot is driving now — its measured pose and
// curvature — for the distance it needs to stop at max_accel, one control
// period and kGuardReach more. A map point there is a collision the path
// check cannot see, because the robot is off its path (a rejoin's overshoot
// swung MoRo's front corner into a box beside the line: soak seed 49; a door
// entered with a few centimetres to spare). It is a controlled stop.
inline constexpr double kGuardMargin = 0.01;  // m either side of the body
inline constexpr double kGuardReach = 0.05;   // m beyond the stopping distance
// The first map point in the swept footprint: its distance along the arc
// from the robot, or nullopt.
std::optional<double> GuardHit(const VehicleState& s, const BodyExtent& body, double robot_width,
                               double max_accel, double period, std::span<const Point2> map);

// What the behaviour's caller tells it about the scanner this period.
enum class ScanState : uint8_t { Ok, Missing, Stale, Invalid };

// clang-format off
#define ILMR_AVOID_STATES(X) \
  X(Watching, "watching") X(Avoiding, "avoiding") X(Holding, "holding") X(Waiting, "waiting")
// clang-format on
class AvoidanceBehaviour {
 public:
  enum class State : uint8_t { ILMR_AVOID_STATES(ILMR_ENUMERATOR) };
  static constexpr std::string_view kStateNames[] = {ILMR_AVOID_STATES(ILMR_ENUM_NAME)};
  enum class Output : uint8_t {
    Pass,      // the movement drives (OBS_CONTROL = 0)
    Drive,     // the behaviour drives: send `cmd`
    Stop,      // a controlled stop; the movement is held
    HandBack,  // the movement takes over again from where the robot stands
    Fail,      // held longer than the stall timeout: the movement fails
  };
  struct Decision {
    Output out = Output::Pass;
    MotionCommand cmd;
    Error note;  // set when something changed (for the trace)
  };
  struct Config {
    FollowerConfig follower;
    BodyExtent body;
    double robot_width = 0.6;
    // The protective field's margin (the model's field_margin): what the
    // swept footprint keeps free on every side to call the way free.
    double margin = 0.02;
    double max_curvature = 1.333;
    bool drive_around = true;  // obsavoid(on); false: obsavoid(stop)
    double stall_timeout = 30;
    double security_wait = kSecurityWait;
    double check_period = kCheckPeriod;
  };

  void Configure(const Config& cfg) { cfg_ = cfg; }
  Config& Settings() { return cfg_; }
  // Forgets the running movement (a new one, a halt, obsavoid off).
  void Reset();
  ObstacleMap& Map() { return map_; }
  const ObstacleMap& Map() const { return map_; }
  State GetState() const { return state_; }

  // One controller period of the running movement. `rest` is what is left
  // of its plan; `plan_changed` when the movement has just (re)planned;
  // `new_map` when a new scan entered the map; `set_speed` the speed
  // setting's magnitude; `scan_note` the reason when the scan is unusable.
  Decision Step(double now, const VehicleState& s, const Plan& rest, bool plan_changed,
                ScanState scan, bool new_map, double set_speed, const Error& scan_note);

  // Seconds the movement has been held (stopped or waiting) since it last
  // drove freely for a while.
  double HeldFor() const { return held_total_; }

 private:
  Decision Hold(Error note);
  bool ResumeBlocked(const VehicleState& s, const Plan& rest, double v) const;
  Decision StartDetour(const VehicleState& s, const Plan& rest, const PathHit& hit,
                       double set_speed);
  Decision FollowDetour(const VehicleState& s, Detour detour, double ahead, double set_speed);
  std::optional<Decision> OntoGoalEarly(const VehicleState& s, const Plan& rest, double set_speed);
  // While a way onto the goal is driven, each check measures its room
  // again in the new map and takes a roomier way from where the robot is
  // (the jamb's end, seen at a grazing angle from afar, shows where it
  // really is only from near) when the room left is below kOntoMargin +
  // kOntoRefine.
  void RefineOntoGoal(const VehicleState& s);
  CheckArea Area(double speed) const;
  DetourConfig DetourCfg() const;
  BodyClearance Clearance() const;
  // The "way is free" decision: the padded footprint swept along `plan`
  // until the front has gone the check area's length.
  std::optional<PathHit> WayHit(const Plan& plan, double v) const;
  // Why the way is held when no detour fits: the lane narrower than the
  // body and its margin (RunGapTooNarrow), else RunObstacleAhead.
  Error HeldNote(const Plan& plan, const PathHit& hit) const;

  Config cfg_;
  ObstacleMap map_;
  State state_ = State::Watching;
  std::optional<PathFollower> follower_;
  double hand_back_ = 0;
  bool onto_goal_ = false;  // the detour driven is a way onto the goal
  double room_ = 0;         // its room (m, from the body's centre line) in the last map
  double last_check_ = -1e9;
  double held_total_ = 0;
  double free_since_ = 0;
  double last_step_ = -1e9;
  Error reason_;        // why the movement is held
  bool fault_ = false;  // held for an unusable scan
};

std::string_view AvoidStateName(AvoidanceBehaviour::State s);

}  // namespace ilmr::motion
