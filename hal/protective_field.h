// The protective field (ISO 3691-4 4.8, the idea of Nav2's collision
// monitor): independent of the task and of obstacle avoidance, the HAL
// limits every drive command so that the robot can stop before anything the
// scanner sees on the way its body is about to sweep.
//
// The way ahead is the robot's footprint, widened by `field_side` on each
// side, swept along the commanded curvature in the commanded direction. The
// field measures the free travel along it (m, to the first scan echo the
// swept footprint would touch) and allows the speed from which the robot
// stops short of that echo by `field_margin`:
//     v · field_reaction + v² / (2 · max_decel) + field_margin ≤ free travel
// (the reaction covers the tick and the drive's latency: each tick the field
// measures the last scan from the robot's pose now, so a standing obstacle
// is where the scan put it). Something the scanner sees moving (an echo
// where a scan ~0.6 s older saw free space: MovingEchoes) may come at the
// robot at `field_moving_speed`, so the robot must also stop before it can
// reach the body's way:
//     field_moving_speed · (field_reaction + age of the scan + v / max_decel)
//         + field_margin ≤ distance from the echo to the swept footprint
// Where that allows less
// than the request, the robot slows (the slow-down zone) with its
// curvature kept; where it allows next to nothing, the field stops the
// robot (the stop zone): a note (RunFieldStop), the speed brought down at
// the vehicle's braking limit, and no motion until the way has been clear
// for `field_hold` s — then the running movement's own commands go on, the
// speed rising within max_accel. A stop zone that does not clear within
// `stall_timeout` latches the HAL's protective stop (RunFieldHeld), which
// ends the run. Only the model file turns the field off (`field 0`).
#pragma once

#include <cstdint>
#include <deque>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "grammar/geometry.h"
#include "model/robot_model.h"

namespace ilmr::hal {

struct FieldConfig {
  bool on = true;
  double margin = 0.05;   // m, what is left before the echo at a stop
  double side = 0.05;     // m, on each side of the footprint
  double reaction = 0.1;  // s, the tick and the drive's latency
  double hold = 1.0;      // s, the way clear before motion resumes
  double moving = 1.0;    // m/s, how fast something seen moving may come at the robot
  double noise = 0.01;    // m, the scanner's range noise (what differencing tolerates)
  double timeout = 30;    // s, a stop zone that does not clear latches
  double accel = 0.5;     // m/s², the resume after a stop
  double brake = 0.75;    // m/s², the stopping distance; the speed falls at most this fast
  // The body about the reference point (model/body.h).
  double front = 0.84, rear = 0.36, half_width = 0.3;
};
FieldConfig FieldConfigFrom(const RobotModel& model);

// A point in the robot's frame at the reference point (x ahead, y left).
struct FieldPoint {
  double x = 0, y = 0;
};

// How far (m, travel of the reference point) the widened footprint can move
// along curvature `curvature`, forwards (dir > 0) or reversing (dir < 0),
// before it touches one of `points`; `reach` when nothing is that near.
// A point already under the footprint gives 0.
double FreeTravel(const FieldConfig& c, std::span<const FieldPoint> points, double curvature,
                  int dir, double reach);

// Whether the footprint turned about the reference point by any angle up
// to `swing` (rad; an articulated body's swing about its front axle as its
// joint moves, with no travel) comes within the margin of one of `points`,
// or nearer to one already within it.
bool SwingMeets(const FieldConfig& c, std::span<const FieldPoint> points, double swing);

// The highest speed from which the robot stops within `free` m, keeping the
// margin (0 when the margin does not fit).
double AllowedSpeed(const FieldConfig& c, double free);
// The distance the field needs ahead at speed `v`: the stopping distance
// and the margin.
double StopDistance(const FieldConfig& c, double v);

// Something the scanner saw move: where (odometry frame), and when.
// Something the scanner saw move: where (odometry frame), when, and how
// fast its group of echoes went (m/s; `tracked` once it was seen twice).
struct MovingEcho {
  FieldPoint at;
  double stamp = 0;
  FieldPoint velocity;
  bool tracked = false;
};

// How far ahead (s) PredictedMeeting looks at `speed`: kPredict and the time
// the body takes to pass a point, at most kPredictMax.
double MeetingHorizon(const FieldConfig& c, double speed);

// When (s from `now`, within `horizon`) an echo going on at its velocity
// first comes within the margin of the body driving on at `speed` along
// `curvature`; infinity when none does. Echoes in the robot's frame here.
double PredictedMeeting(const FieldConfig& c, std::span<const MovingEcho> moving, double speed,
                        double curvature, double now, double horizon);

// The highest speed from which the robot stops before something moving at
// `c.moving` could reach the footprint on its way (swept over `reach` along
// `curvature`): each echo seen `now - stamp` s ago may have come that much
// nearer since. `c.brake`-limited; without limit when nothing moves or
// `c.moving` is 0. `nearest` gets the smallest distance from an echo to the
// swept footprint (m). `moving` is in the robot's frame here.
double MovingAllowedSpeed(const FieldConfig& c, std::span<const MovingEcho> moving,
                          double curvature, int dir, double reach, double now, double* nearest);

// Scan differencing: which echoes of the newest scan stand where a scan
// about kWindow s older saw free space (its beams toward them went further),
// with no older echo near them — something that moved there (a person),
// not a wall seen from a new place. An echo counts when a neighbouring beam
// agrees (one noisy beam is not a person). What moved is remembered until a
// newer scan sees it move on (a moving echo within kFastest m/s of it) or
// something standing at its place (then it is an obstacle like any other),
// or for kMemory s: a person who walked out of the scanner's view is still
// near; one whose course is known (tracked), for kTrackedMemory s along it. The scans and the
// echoes are in the odometry frame; Clear() when that frame jumps (locate).
class MovingEchoes {
 public:
  static constexpr double kWindow = 0.6;         // s, how far back the scan compared with
  static constexpr double kMinWindow = 0.3;      // s, the least, right after start
  static constexpr double kMemory = 2.0;         // s, the longest an echo out of view is kept
  static constexpr double kFastest = 2.0;        // m/s, how far a moving thing is followed
  static constexpr double kPredict = 3.0;        // s, how far ahead a course is followed,
  static constexpr double kPredictMax = 10;      // plus the time the body takes to pass, up to this
  static constexpr double kTrackedMemory = 6.0;  // s, how long a course out of view is followed
  // A new scan (finite, taken at `stamp` from `origin`): beam i points
  // first + i · step from the heading; a range of max_range is no echo.
  // `noise` is the range noise.
  void Add(const Pose& origin, std::span<const double> ranges, double max_range, double first,
           double step, double stamp, double noise);
  void Clear();
  // What moved: seen in the last scan added, or earlier and out of view since.
  std::span<const MovingEcho> Echoes() const { return echoes_; }

 private:
  struct Frame {
    Pose origin;
    std::vector<double> ranges;
    double max_range = 0, first = 0, step = 0;
    double stamp = 0;
  };
  // Whether `f`'s beam toward `p` ended there: something stands at p.
  static bool StandsAt(const Frame& f, FieldPoint p, double tol);
  void Forget(const Frame& now, std::span<const FieldPoint> fresh, double tol);
  // The groups of the last scan's moving echoes (neighbouring beams):
  // where their centre was and how fast it went.
  struct Group {
    FieldPoint centre, velocity;
    double stamp = 0;
    int seen = 0;  // how many times it was followed from an earlier group
    bool tracked = false;
  };
  std::deque<Frame> frames_;
  std::vector<MovingEcho> echoes_;
  std::vector<Group> groups_;
};

// What the scanner saw where it no longer looks (issue 28: Figure 20's
// reverse turn out of a door swept the body into a jamb the scanner, facing
// the other way, had seen on the way in a minute before): the echoes seen
// within kSeenRange m of the robot, kept for kMemory s while the robot stays
// within kKeepRange m of them, one per kCell grid cell, in the odometry frame
// (Clear() when that frame jumps). An echo a newer beam saw through is not
// forgotten (a beam grazing a jamb's corner would clear the jamb): what moved
// away is remembered until it is old or far, and may hold a reversing robot. A reversing robot's
// field checks its way against those behind the newest scan's view as well as that scan.
class EchoMemory {
 public:
  static constexpr double kMemory = 180.0;    // s
  static constexpr double kSeenRange = 6.0;   // m
  static constexpr double kKeepRange = 10.0;  // m
  static constexpr double kCell = 0.05;       // m
  static constexpr double kViewEdge = 1.0;    // m
  // A new scan taken at `stamp` from `origin` (beams as MovingEchoes::Add),
  // the robot at `robot`; older or out-of-range echoes are forgotten.
  // Echoes within kMovingGap of one of `moving` (what this scan saw move:
  // someone walking) are not kept, so a person who walked past leaves no
  // trail of echoes to hold the robot.
  void Add(const Pose& origin, std::span<const double> ranges, double max_range, double first,
           double step, double stamp, const Pose& robot, std::span<const FieldPoint> moving = {});
  static constexpr double kMovingGap = 0.15;  // m
  void Clear() {
    cells_.clear();
    last_stamp_ = -1;
  }
  // The remembered echoes behind the line kViewEdge m ahead of `origin`
  // across its heading: where a scan from there cannot see, or sees only
  // edge-on, its outermost beams grazing a jamb beside it (odometry frame).
  void Behind(const Pose& origin, std::vector<FieldPoint>* out) const;
  // Forgets the echoes under the robot's footprint at `robot` (`front` and
  // `rear` of it along the heading, `half_width` either side): nothing
  // stands where the robot is (the echoes of someone the robot has since
  // driven over the place of, kept before the scans saw them move, would
  // hold it when it reverses there). The HAL gives the footprint
  // kUnderInset inside the body all round: an echo the body stands within
  // centimetres of (a jamb it was stopped at, reversing) is within the
  // estimate's error and stays.
  void ForgetUnder(const Pose& robot, double front, double rear, double half_width);
  static constexpr double kUnderInset = 0.1;  // m
  size_t size() const { return cells_.size(); }

 private:
  struct Echo {
    FieldPoint at;
    double stamp = 0;
  };
  std::unordered_map<int64_t, Echo> cells_;
  double last_stamp_ = -1;
};

}  // namespace ilmr::hal
