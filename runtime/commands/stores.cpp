// What a task stores by name (stores.h).
#include "runtime/commands/stores.h"

#include <algorithm>

#include "grammar/diagnostics.h"
#include "runtime/commands/scan_features.h"

namespace ilmr::runtime {
namespace {
// A recording: the robot moves (forwards or reversing) above this speed
// (m/s; the odometry's noise at a standstill stays below it), and a cusp
// within this distance (m) of the last point moves that point there.
constexpr double kRecordMovingSpeed = 0.03;
constexpr double kRecordCuspGap = 0.05;
}  // namespace

void PathStore::StartRecording(std::string name, const std::optional<hal::Odometry>& odo) {
  recording_ = OpenRecording{std::move(name), {}, {}, 0};
  Step(odo);
}

void PathStore::Step(const std::optional<hal::Odometry>& odo) {
  if (!recording_ || !odo) return;
  OpenRecording& rec = *recording_;
  const motion::Point2 p{odo->pose.x, odo->pose.y};
  const double h = odo->pose.h;
  auto& pts = rec.points;
  const double v = odo->speed;
  const int moving = v > kRecordMovingSpeed ? 1 : v < -kRecordMovingSpeed ? -1 : 0;
  if (pts.empty()) {
    pts.push_back(p);
    rec.travel.push_back({h, moving < 0 ? -1 : 1});
    rec.dir = moving;
    return;
  }
  if (moving != 0 && rec.dir == 0) {
    // It moves off: the first point's direction is how it left.
    rec.dir = moving;
    if (pts.size() == 1) rec.travel.front().dir = moving;
  }
  if (moving != 0 && moving != rec.dir) {
    // A cusp: it stopped and moves the other way now, a few mm from where it
    // stopped. That place ends the piece driven so far.
    if (motion::Distance(pts.back().x, pts.back().y, p.x, p.y) > kRecordCuspGap) {
      pts.push_back(p);
      rec.travel.push_back({h, rec.dir});
    } else if (pts.size() >= 2) {
      pts.back() = p;
      rec.travel.back().h = h;
    }
    rec.dir = moving;
    return;
  }
  if (motion::Distance(pts.back().x, pts.back().y, p.x, p.y) >= pos_interval_) {
    pts.push_back(p);
    rec.travel.push_back({h, rec.dir < 0 ? -1 : 1});
  }
}

std::optional<double> PathStore::CloseRecording(const std::optional<hal::Odometry>& odo) {
  if (!recording_) return std::nullopt;
  auto& pts = recording_->points;
  auto& travel = recording_->travel;
  if (odo) {
    // The path ends where the robot stands. A last piece much shorter than
    // pos_interval would be a sharp kink for followpath (its direction is
    // the odometry's noise): the last point moves there instead — unless
    // that point ends a piece driven the other way (a cusp).
    const motion::Point2 p{odo->pose.x, odo->pose.y};
    const double h = odo->pose.h;
    const int dir = recording_->dir < 0 ? -1 : 1;
    const double gap = pts.empty() ? 0 : motion::Distance(pts.back().x, pts.back().y, p.x, p.y);
    const bool cusp_before = pts.size() >= 2 && travel.back().dir != dir;
    if (pts.size() >= 2 && gap < pos_interval_ / 2 && !cusp_before) {
      pts.back() = p;
      travel.back().h = h;
    } else if (pts.empty() || gap > kRecordCuspGap) {
      pts.push_back(p);
      travel.push_back({h, dir});
    }
  }
  double len = 0;
  for (size_t i = 1; i < pts.size(); ++i)
    len += motion::Distance(pts[i - 1].x, pts[i - 1].y, pts[i].x, pts[i].y);
  paths_[recording_->name] = std::move(pts);
  path_travel_[recording_->name] = std::move(travel);
  recording_.reset();
  return len;
}

Error PathStore::Keep(const std::string& name) {
  const auto it = paths_.find(name);
  if (it == paths_.end()) return {};
  if (it->second.size() < 2) {
    return RunError(DiagId::RunPathNotKept, name,
                    "it has a single point (the robot did not move while it was recorded)");
  }
  if (archive_ == nullptr) {
    return RunError(DiagId::RunPathNotKept, name,
                    "no paths folder was given (ilmr-run --paths DIR)");
  }
  StoredPath path{it->second, {}};
  if (auto t = path_travel_.find(name); t != path_travel_.end()) path.travel = t->second;
  Result<std::string> where = archive_->Keep(name, path);
  if (!where) return RunError(DiagId::RunPathNotKept, name, where.error());
  double len = 0;
  const auto& pts = it->second;
  for (size_t i = 1; i < pts.size(); ++i)
    len += motion::Distance(pts[i - 1].x, pts[i - 1].y, pts[i].x, pts[i].y);
  return RunError(DiagId::RunPathKept, name, pts.size(), len, *where, name);
}

Error PathStore::Fetch(const std::string& name) {
  if (archive_ == nullptr || paths_.count(name) != 0) return {};
  Result<std::optional<StoredPath>> kept = archive_->Load(name);
  if (!kept) return kept.err();
  if (!kept.value()) return {};
  StoredPath& p = **kept;
  paths_[name] = std::move(p.points);
  if (p.travel.empty()) {
    path_travel_.erase(name);
  } else {
    path_travel_[name] = std::move(p.travel);
  }
  return {};
}

void PathStore::SetPath(const std::string& name, std::vector<motion::Point2> pts) {
  paths_[name] = std::move(pts);
  path_travel_.erase(name);
}

const std::vector<motion::Point2>* PathStore::FindPath(const std::string& name) const {
  auto it = paths_.find(name);
  return it == paths_.end() ? nullptr : &it->second;
}

std::span<const motion::RecordedTravel> PathStore::FindPathTravel(const std::string& name) const {
  auto it = path_travel_.find(name);
  if (it == path_travel_.end()) return {};
  return it->second;
}

bool DoorStore::Reported(const SourcePos& statement, const motion::Pose2& centre) const {
  return std::any_of(doors_.begin(), doors_.end(), [&](const ReportedDoor& d) {
    return d.statement == statement && motion::Distance(d.centre, centre) < tolerance_;
  });
}

void DoorStore::Report(const SourcePos& statement, const motion::Pose2& centre) {
  if (!Reported(statement, centre)) doors_.push_back({statement, centre});
}

// A reported door is forgotten once the robot has been away from it: farther
// than kDoorAwayDistance, beyond a search's reach (kDoorSearchRange) by a
// margin, so the door is out of reach when it is forgotten and is reported
// again only after the robot comes back within reach.
void DoorStore::ForgetAway(const motion::Pose2& robot) {
  std::erase_if(doors_, [&](const ReportedDoor& d) {
    return motion::Distance(d.centre, robot) > kDoorAwayDistance;
  });
}

}  // namespace ilmr::runtime
