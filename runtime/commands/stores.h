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
#include "grammar/result.h"
#include "hal/hal.h"
#include "runtime/path_follower.h"
#include "runtime/pose2.h"

namespace ilmr::runtime {

// A path as it was recorded (or created): its points and, for a recorded
// one, how it was driven at each (empty for a created path).
struct StoredPath {
  std::vector<motion::Point2> points;
  std::vector<motion::RecordedTravel> travel;
};

// Where recorded paths are kept between runs (the host's files,
// host/path_files.h): `record(close)` keeps the path it closed, and
// `followpath(name)` of a path this run has not recorded or created loads
// it. The runtime does no file I/O of its own.
class PathArchive {
 public:
  virtual ~PathArchive() = default;
  // Where the path was kept (for the note), or why it could not be.
  virtual Result<std::string> Keep(const std::string& name, const StoredPath& path) = 0;
  // The path kept under `name`; nullopt when there is none, an error when
  // what is there is not a path.
  virtual Result<std::optional<StoredPath>> Load(const std::string& name) = 0;
};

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
  // The name of the open recording (empty when none is open).
  std::string RecordingName() const { return recording_ ? recording_->name : std::string(); }

  // Recorded paths are kept in `archive` (not owned; null: this run only).
  void SetArchive(PathArchive* archive) { archive_ = archive; }
  // Keeps the path `name` in the archive: a RunPathKept note saying where,
  // or a RunPathNotKept warning saying why not (also without an archive).
  Error Keep(const std::string& name);
  // Makes `name` known from the archive when this run has not recorded or
  // created it (no file: nothing happens); a RunPathFileInvalid error when
  // the file there is not a path.
  Error Fetch(const std::string& name);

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
  PathArchive* archive_ = nullptr;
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
