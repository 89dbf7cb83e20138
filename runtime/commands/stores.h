// What a task stores while it runs, each a type of its own: the paths by
// name (`record` … `stoprecord`, `createpath`) with how a recorded path was
// driven, and the doors each door search has reported (docs/LANGUAGE.md,
// "Doors"). A saved position (`savepos`) is a pose variable of the task, so
// the VM's variables are its store.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "bytecode/program.h"
#include "hal/hal.h"
#include "runtime/path_follower.h"
#include "runtime/pose2.h"

namespace ilmr::runtime {

class PathStore {
 public:
  // A new point every `pos_interval` m of the recorded path (the model's).
  explicit PathStore(double pos_interval) : pos_interval_(pos_interval) {}

  // Opens a recording; each Step() with the odometry adds to it.
  void StartRecording(std::string name, const std::optional<hal::Odometry>& odo);
  void Step(const std::optional<hal::Odometry>& odo);
  // Closes the recording at the robot's pose: the recorded path's length
  // (m), or nullopt when none was open.
  std::optional<double> CloseRecording(const std::optional<hal::Odometry>& odo);
  bool Recording() const { return recording_.has_value(); }

  void SetPath(const std::string& name, std::vector<motion::Point2> pts);
  const std::vector<motion::Point2>* FindPath(const std::string& name) const;
  // How a recorded path was driven, one per point (its heading and
  // direction there: motion::PlanFollowPath follows it as driven); empty
  // for a created path.
  std::span<const motion::RecordedTravel> FindPathTravel(const std::string& name) const;

 private:
  struct OpenRecording {
    std::string name;
    std::vector<motion::Point2> points;
    std::vector<motion::RecordedTravel> travel;  // one per point
    int dir = 0;                                 // the direction moving now; 0 before it moved
  };
  double pos_interval_;
  std::optional<OpenRecording> recording_;
  std::map<std::string, std::vector<motion::Point2>> paths_;
  std::map<std::string, std::vector<motion::RecordedTravel>> path_travel_;
};

// The doors each statement's searches reported (by the statement's source
// position; a door by the centre of its opening). A search skips the doors
// its statement reported — also those of an earlier run of the same
// statement — until the robot has been farther than kDoorAwayDistance from
// them (ForgetAway). Other statements do not see them.
class DoorStore {
 public:
  // Two centres within `tolerance` m are the same door (the model's pose_tolerance).
  explicit DoorStore(double tolerance) : tolerance_(tolerance) {}
  bool Reported(const SourcePos& statement, const motion::Pose2& centre) const;
  void Report(const SourcePos& statement, const motion::Pose2& centre);
  void ForgetAway(const motion::Pose2& robot);

 private:
  struct ReportedDoor {
    SourcePos statement;
    motion::Pose2 centre;
  };
  double tolerance_;
  std::vector<ReportedDoor> doors_;
};

}  // namespace ilmr::runtime
