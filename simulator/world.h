// Simulated worlds: walls, door openings, boxes, coloured targets (which may
// move along a path), a charging station and the start pose, read from the
// line-based `.world` format documented in docs/SIMULATOR.md. Worlds fail
// closed (BAD-INPUTS W-01, W-04, W-05): a line that does not parse (an
// unknown element, a bad, NaN or infinite number, the wrong number of
// values), an empty or binary file, a start off the map's free cells is an
// error with file:line:col, and LoadWorld refuses the world whole: a world
// with a wall missing is never run. ParseWorld reports every bad line (it
// goes on to the next one, up to kMaxWorldWarnings). The bundled worlds
// (simulator/worlds/*.world) are compiled in, so `LoadWorld("office", …)`
// works from anywhere; a file path works too.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "grammar/diagnostics.h"
#include "grammar/source.h"
#include "hal/hal.h"
#include "simulator/geometry.h"

namespace ilmr::sim {

// Problems one world file may produce before the parser gives up on the rest
// of it (WorldTooManyWarnings, and the world is refused): a garbage file must
// give a short report, not one line per line.
inline constexpr size_t kMaxWorldWarnings = 100;
// A door opening is 0.8–1.2 m wide (doors narrower or wider are warned about).
inline constexpr double kMinDoorWidth = 0.8;
inline constexpr double kMaxDoorWidth = 1.2;
// How far (m) a door's end points may lie off the wall line and still cut it.
inline constexpr double kDoorOnWallTolerance = 0.02;

// A door opening: the gap it leaves in a wall, from a to b.
struct Door {
  Segment opening;
  std::string name;
  bool on_wall = false;
  double Width() const { return opening.Length(); }
  Vec2 Center() const { return 0.5 * (opening.a + opening.b); }
};

// A coloured round target; with a path it moves back and forth along
// [position, path...] at `speed`. A `person` line is a target too (radius
// 0.25 m by default); a target that walks is taken for a person as well.
// Every target is solid: the scanner sees it and the robot's body hits it.
struct Target {
  std::string name;
  std::string color;
  Vec2 position;
  double radius = 0.15;
  double speed = 0;
  std::vector<Vec2> path;
  bool person = false;  // a `person` line
  // Where it is at virtual time t.
  Vec2 PositionAt(double t) const;
  bool Moves() const { return !path.empty() && speed > 0; }
  bool IsPerson() const { return person || Moves(); }
  // What a contact with it names: "person NAME" or "target NAME".
  std::string Label() const;
};

struct World {
  std::string name;
  std::string source;  // file it came from, or "bundled"
  hal::Pose start;
  bool has_start = false;
  SourceRange start_at;  // the `start` line (for WorldStartInCollision)
  // The walls with the door openings already cut out.
  std::vector<Segment> walls;
  std::vector<Door> doors;
  std::vector<Rect> boxes;
  std::vector<Target> targets;
  // The charging station: `charger` is the centre of its docking face, its
  // heading the direction the face looks (towards a docking robot); the body
  // (charger_width along the face, charger_depth behind it) is an obstacle
  // whose edges carry retro-reflectors for the scanner.
  std::optional<hal::Pose> charger;
  double charger_width = 0.5;
  double charger_depth = 0.3;
  // Where the walls of an occupancy-grid map came from (`map` element or a
  // map_server YAML), empty when none.
  std::string map_source;
  // Map walls while parsing (doors do not cut them); empty afterwards.
  std::vector<Segment> walls_from_map;

  // Walls, the edges of boxes and the charger, in that order: what the
  // scanner sees and the robot hits as segments (targets are circles).
  std::vector<Segment> Obstacles() const;
  // What Obstacles()[i] is part of: "wall (x, y)-(x, y)", "box at (x, y)" or
  // "the charger".
  std::string ObstacleName(size_t i) const;
  // The edges the scanner sees as retro-reflectors (the charger's).
  std::vector<Segment> Reflectors() const;
  std::optional<Rect> ChargerBody() const;
  // The bounding box of everything in the world, at least the start pose.
  void Bounds(Vec2* lo, Vec2* hi) const;
};

// One element of the `.world` format: its keyword, the syntax a warning
// quotes, and one line of meaning. The parser's table; docs/SIMULATOR.md
// lists the same rows (a test checks).
struct WorldElementSpec {
  std::string_view keyword;
  std::string_view syntax;
  std::string_view help;
};
std::span<const WorldElementSpec> WorldElements();

// The one parser of `.world` text: every problem goes to `diags` (errors for
// what refuses the world). A `map FILE.yaml` line loads a map_server map
// (relative to the world file's folder) into `sm`, so its diagnostics point
// into it. Use LoadWorld, which refuses a world with an error.
World ParseWorld(SourceManager& sm, FileId file, DiagnosticEngine& diags);

// A map_server map (`.yaml`) as a world of its own: the occupied cells'
// walls, the start at (0, 0) heading 0. nullopt after an error: the map
// missing or corrupt, too many walls, (0, 0) outside the grid
// (WorldStartOutsideMap) or not a free cell (WorldMapStartNotFree).
std::optional<World> LoadMapWorld(const std::string& yaml_path, SourceManager& sm,
                                  DiagnosticEngine& diags);

// The world a tool uses when neither its options nor the task's `// world:`
// comment name one.
inline constexpr std::string_view kDefaultWorld = "open";

// The names of the bundled worlds (simulator/worlds/*.world).
std::vector<std::string_view> BundledWorldNames();
std::optional<std::string_view> BundledWorldText(std::string_view name);

// `--world NAME|FILE`: a bundled name, else a file path (`.yaml`: a
// map_server map, else a `.world` file). An unknown bare name
// gives WorldUnknown, an unreadable file WorldFileMissing; both nullopt, as
// is a world with any error (a bad line, WorldEmpty, WorldNotText,
// WorldTooManySegments, a map that does not load, a start off the map): a
// world is used whole or not at all.
// sim::LoadWorldFor (simulator.h) also refuses a start pose in collision.
std::optional<World> LoadWorld(std::string_view name_or_file, SourceManager& sm,
                               DiagnosticEngine& diags);

}  // namespace ilmr::sim
