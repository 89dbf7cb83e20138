// The paths a task recorded, kept between runs (ILMR-NOTES: `record(name)`
// … `record(close)` teaches a path that `followpath(name)` repeats later,
// as the seed's Workpartner test did): one JSON file per path, FOLDER/
// NAME.path, in the folder `ilmr-run --paths DIR` names (else `paths/` in
// the first `--skills` folder). A file is replaced whole (written beside it,
// then renamed), so a run that crashes while keeping leaves the old path or
// the new one, never half of one (no fsync: a power loss may leave neither). A file that is not a
// path is refused with why, never followed.
//
//   {"ilmr_path": 1, "name": "p1",
//    "points": [[x, y], ...],          metres, the odometry frame of the run
//    "travel": [[h, dir], ...]}        rad and +1/−1 per point; [] if created
#pragma once

#include <optional>
#include <string>

#include "runtime/commands/stores.h"

namespace ilmr::tools {

// At most this many points in a path file (a recording at pos_interval 0.1 m
// over 10 km); more is refused as not a path.
inline constexpr size_t kMaxPathFilePoints = 100000;

class PathFiles : public runtime::PathArchive {
 public:
  explicit PathFiles(std::string folder) : folder_(std::move(folder)) {}

  Result<std::string> Keep(const std::string& name, const runtime::StoredPath& path) override;
  Result<std::optional<runtime::StoredPath>> Load(const std::string& name) override;

  // The file of path `name` (whether or not it exists).
  std::string FileOf(const std::string& name) const;
  const std::string& Folder() const { return folder_; }

 private:
  std::string folder_;
};

// Reads the text of a path file; the error names what is wrong.
Result<runtime::StoredPath> ParsePathFile(const std::string& text);

}  // namespace ilmr::tools
