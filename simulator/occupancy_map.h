// ROS map_server maps as simulator worlds: the YAML description
// (`image`, `resolution`, `origin`, `negate`, `occupied_thresh`,
// `free_thresh`, `mode`) and its PGM occupancy grid (P5 binary or P2 text,
// any maxval up to 65535), read as map_server reads them: a pixel's
// occupancy is (maxval − value) / maxval (value / maxval with negate: 1);
// above occupied_thresh it is occupied, below free_thresh free, between
// unknown (mode `raw`: the value itself is the occupancy in percent).
// Occupied cells become walls: the boundary between an occupied cell and a
// non-occupied one, merged into straight runs. Unknown cells are neither
// walls nor obstacles (map_server's unknown is "not seen", usually beyond
// the walls).
//
// Robust by construction: every problem is a diagnostic with file:line
// (YAML) or the byte position in the image (PGM), never a crash, and the
// limits of grammar/limits.h (cells, file size, wall segments) bound memory
// and time. Only PGM images are read; a PNG gets a clear error saying so.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "simulator/geometry.h"

namespace ilmr::sim {

struct OccupancyGrid {
  enum Cell : uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };
  int width = 0;
  int height = 0;
  double resolution = 0.05;  // m per cell
  // The pose of the lower-left cell's corner in the world (map_server's origin).
  double origin_x = 0, origin_y = 0, origin_yaw = 0;
  // Row 0 is the bottom row (y grows upwards), as in the world; the image's
  // first row is the top.
  std::vector<uint8_t> cells;

  uint8_t At(int col, int row) const {
    return cells[static_cast<size_t>(row) * static_cast<size_t>(width) + static_cast<size_t>(col)];
  }
  // The world point of a grid corner (col, row) in cell units.
  Vec2 Corner(double col, double row) const;
  // The cell a world point falls in, or false outside the grid.
  bool CellOf(Vec2 p, int* col, int* row) const;
};

// Reads `yaml_path` and the image it names (relative to the YAML's folder).
// The files are added to `sm` so that diagnostics point into them. nullopt
// after an error diagnostic.
std::optional<OccupancyGrid> LoadOccupancyMap(const std::string& yaml_path, SourceManager& sm,
                                              DiagnosticEngine& diags);

// Parses a PGM image already in `sm` (file `image`); the values as read, row 0
// the image's top row. nullopt after a WorldMapBadPgm/WorldMapTooLarge error.
struct PgmImage {
  int width = 0;
  int height = 0;
  int maxval = 255;
  std::vector<uint16_t> pixels;
};
std::optional<PgmImage> ParsePgm(const SourceManager& sm, FileId image, DiagnosticEngine& diags);

// The walls of a grid: boundary edges of occupied cells merged into runs, in
// world coordinates; at most limits::kMaxMapSegments (WorldMapTooManyWalls
// in `diags` when more, reported at `where`).
std::vector<Segment> GridWalls(const OccupancyGrid& grid, DiagnosticEngine& diags,
                               SourceRange where);

}  // namespace ilmr::sim
