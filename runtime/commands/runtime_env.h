// RuntimeEnv: what the runtime's elementary commands share while a task
// runs. It owns the HAL's view for the commands (the only way to the robot)
// and the robot model, and composes the parts that are types of their own:
// the define commands' settings for the movements (MotionSettings), who
// drives and the stop ramp (DriveArbiter), and what a task stores by name
// (PathStore, DoorStore; a saved position is a pose variable). What needs several of them stays
// here: the readings brought forward to the control instant, the space the
// scanner has seen, objects found by a sensor, locate(), and obstacle
// avoidance's subsumption step (which reads the scan, the seen space, the
// settings and takes the drive). The host calls Tick() once per VM tick,
// after Vm::Tick() and before the robot advances.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "hal/hal.h"
#include "model/robot_model.h"
#include "runtime/avoidance.h"
#include "runtime/commands/drive_arbiter.h"
#include "runtime/commands/motion_settings.h"
#include "runtime/commands/stores.h"
#include "runtime/path_follower.h"
#include "runtime/pose2.h"
#include "runtime/ref_path.h"
#include "runtime/seen_map.h"
#include "runtime/trail.h"
#include "vm/command.h"

namespace ilmr::runtime {

// A reading is brought forward to the control instant by at most this much
// (s); an older one is already refused as stale by the HAL's checks.
inline constexpr double kMaxPredictedAge = 0.5;
// Open-ended movements report this much path left (they never link).
inline constexpr double kOpenEndedRemaining = 1e9;  // m

// Why a reading could not be used, with its id; an empty message when it could.
using SensorFault = Error;

// What a tool watches of the motion: every plan a movement begins to
// follow, and each controller step of the running movement (the segment it
// follows and its progress there, of the estimated pose).
class MotionObserver {
 public:
  virtual ~MotionObserver() = default;
  virtual void OnPlan(const motion::Plan& plan) = 0;
  virtual void OnControl(double t, const motion::RefPath& segment,
                         const motion::PathProgress& progress) = 0;
  // No movement steps a controller now (it ended, failed or was halted).
  virtual void OnControlEnded() = 0;
};

class RuntimeEnv : public CommandEnv {
 public:
  RuntimeEnv(hal::Hal& hal, const RobotModel& model);

  hal::Hal& Hal() { return hal_; }
  const RobotModel& Model() const { return model_; }
  double Now() const { return hal_.Now(); }
  motion::FollowerConfig FollowerConfig() const;

  // ---- host ----
  void Tick();

  // ---- the parts ----
  MotionSettings& Settings() { return settings_; }
  const MotionSettings& Settings() const { return settings_; }
  DriveArbiter& Drive() { return drive_; }
  const DriveArbiter& Drive() const { return drive_; }
  PathStore& Paths() { return paths_; }
  DoorStore& Doors() { return doors_; }

  // ---- readings ----
  // Why the robot cannot move now (a RunMovementHeld note naming `command`),
  // or an empty Error: its movement mode holds it (a speed limit of 0,
  // Workpartner's `parking`) or the model's `brake` actuator reads on
  // (`actuator(brake,on)`). A movement fails with it at once rather than
  // wait for a motion that cannot come, and stops when the hold begins on
  // its way.
  Error HeldStill();
  // A sensor the running movement depends on has just gone stale or
  // non-finite (odometry; the scanner while obstacle avoidance is on): the
  // movement's controller step runs now, so the protective stop starts in
  // this tick rather than at the next 10 Hz step (issue 17; docs/LANGUAGE.md,
  // "Timing"). Cheap between faults: one odometry read, and the scanner read
  // only once its last scan is older than the HAL's limit.
  bool SensorFaultNow();
  // The vehicle state from odometry, brought forward from the reading's
  // stamp to now on its speed and curvature; nullopt while none is published
  // yet. A stale or non-finite reading sets `fault` and starts the stop.
  std::optional<motion::VehicleState> ReadState(SensorFault* fault);

  // ---- obstacle avoidance: the subsumption layer (runtime/avoidance.h) ----
  // What the running movement does this controller period.
  struct Subsumed {
    enum class Kind : uint8_t {
      Drive,   // obsavoid off or the way is free: the movement drives
      Held,    // the behaviour drives or holds the robot: the movement waits
      Rejoin,  // the behaviour hands back: re-plan from where the robot stands
      Fail,    // held beyond stall_timeout: the movement fails with `note`
    };
    Kind kind = Kind::Drive;
    Error note;  // for the trace, when something changed
  };
  // Called by the movement `owner` every controller period before it drives,
  // with the measured state and its follower; `plan_changed` after it
  // (re)planned. The behaviour checks the path ahead against the laser map
  // (fail closed: no usable scan is a controlled stop), and while it holds
  // or drives the robot the movement's own output is suppressed.
  Subsumed Subsume(const void* owner, const motion::VehicleState& s,
                   const motion::PathFollower& follower, bool plan_changed);
  const motion::AvoidanceBehaviour& Avoidance() const { return avoidance_; }

  // ---- the space the scanner has seen (runtime/seen_map.h) ----
  // Enters a usable scan into the seen-space map once (by its sequence
  // number), the robot's footprint at `robot` marked free. Tick() enters
  // every new scan; obstacle avoidance and turn(left|right) enter the one
  // they read at once (they run before Tick in a VM tick). Cleared by
  // locate() (a new frame).
  void NoteScan(const hal::LaserScan& scan, uint64_t seq, const motion::Pose2& robot);
  const motion::SeenMap& Seen() const { return seen_; }
  // The way the robot came since the run started (runtime/trail.h; every
  // tick; moved with the frame by locate()): followpath(home).
  const motion::Trail& Trail() const { return trail_; }

  // Where the camera sees an object of the model ([OBJECTS]): a sighting
  // whose colour is the object's name or its first parameter. Position in
  // the dead-reckoning frame, heading the bearing from the robot to it.
  std::optional<motion::Pose2> SeeObject(std::string_view object, SensorFault* fault);

  // An object of the model found by `sensor` (scanner: by its shape and
  // size, scan_objects.h; camera: by its colour), measured from the robot's
  // front: `surface` is the point of its surface facing the robot — its
  // heading the direction into the object across that face (scanner: the
  // face's inward normal; camera: the bearing from the robot) — and
  // `distance` front to surface.
  struct ObjectFix {
    motion::Pose2 surface;
    double width = 0;
    double distance = 0;
  };
  // nullopt when not in view; `fault` set for a stale or non-finite
  // reading, `why` when the sensor cannot see such an object at all.
  std::optional<ObjectFix> LocateObject(std::string_view sensor, std::string_view object,
                                        SensorFault* fault, Error* why);
  // The front of the body ahead of the reference point (model/body.h).
  double FrontOffset() const;
  // The body along the heading from the reference point (model/body.h): what
  // obstacle avoidance and turn(left|right) sweep along a path.
  motion::BodyExtent Body() const;
  // The robot's front centre now (dead-reckoning frame), or nullopt before
  // the first odometry.
  std::optional<motion::Point2> Front() const;

  // locate(x, y, h): the pose holds from now until odometry published after
  // it (a movement started in the same tick plans from it); it is the last
  // goal for use(goalpos) and clears the seen space (a new frame).
  hal::Verdict Locate(const motion::Pose2& p);

  // What tools watch (the host's recorder, host/motion_recorder.h): every
  // plan a movement begins to follow and each controller step of the
  // running movement. Nothing steers by it; without an observer it costs
  // nothing.
  void SetMotionObserver(MotionObserver* o) { motion_observer_ = o; }
  void NotePlan(const motion::Plan& plan) {
    if (motion_observer_ != nullptr) motion_observer_->OnPlan(plan);
  }
  void NoteControl(const motion::RefPath& segment, const motion::PathProgress& progress) {
    if (motion_observer_ != nullptr) motion_observer_->OnControl(Now(), segment, progress);
  }
  void NoteControlEnded() {
    if (motion_observer_ != nullptr) motion_observer_->OnControlEnded();
  }

  // The last odometry pose (for recording and the tool's progress line).
  const std::optional<hal::Odometry>& LastOdometry() const { return last_odo_; }

 private:
  void Refresh();
  void StepSeen();

  hal::Hal& hal_;
  RobotModel model_;
  MotionSettings settings_;
  DriveArbiter drive_;
  PathStore paths_;
  DoorStore doors_;
  std::optional<hal::Odometry> last_odo_;
  std::optional<std::pair<motion::Pose2, double>> located_;  // pose, when
  motion::AvoidanceBehaviour avoidance_;
  const void* avoid_owner_ = nullptr;
  uint64_t map_seq_ = UINT64_MAX;
  motion::SeenMap seen_;
  motion::Trail trail_;
  uint64_t seen_seq_ = UINT64_MAX;
  double last_scan_stamp_ = -1;  // the latest usable scan obstacle avoidance read
  MotionObserver* motion_observer_ = nullptr;
};

// A runtime refusal: `id` with its template filled from args.
template <typename... Args>
Error Refusal(DiagId id, const Args&... args) {
  return RunError(id, args...);
}

// The error of a stale or invalid reading: the HAL's message with its id.
template <typename T>
Error FaultNote(const hal::SensorRead<T>& r) {
  return Error(r.fault_id, r.fault);
}

// An error of the motion layer (planner, follower, avoidance) as a note:
// kept when it has an id, else `id`'s template (one `{}`) filled with its
// message.
Error NoteWithId(DiagId id, Error note);

// The environment of a command's context (commands are only registered
// together with a RuntimeEnv; a null env makes the command fail).
RuntimeEnv* EnvOf(CommandContext& ctx);

}  // namespace ilmr::runtime
