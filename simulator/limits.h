// The limits of what the simulator reads: worlds (`.world` files) and ROS
// map_server maps, each with its reason (Lua's MAXVARS); tests sit at each
// limit and one past it. The language's own limits are grammar/limits.h's.
#pragma once

#include <cstddef>

namespace ilmr::limits {

// Obstacle segments a `.world` file may give (a wall polyline's segments, 4
// per box and per charger; a map's walls have kMaxMapSegments of their own).
// The scanner casts each beam against every segment: with 20,000 walls a
// simulated second cost ~0.3 s of a core, and a 10^5-point polyline never
// finished; above the limit the world is refused whole (never a world with
// some walls silently missing).
inline constexpr size_t kMaxWorldSegments = 10000;
// |x| and |y| of anything in a world, metres: a campus is a few km, and a
// start at 1e12 would make every distance meaningless.
inline constexpr double kMaxWorldCoordinate = 1e5;
// ROS map_server maps read as worlds (simulator/occupancy_map.h). A
// 4096 x 4096 grid is a 200 m square at 5 cm; bigger input is refused whole.
inline constexpr size_t kMaxMapCells = size_t{4096} * 4096;
// The map image file, before it is parsed (a binary 4096² PGM is 16 MiB).
inline constexpr size_t kMaxMapFileBytes = 64u << 20;
// Wall segments an occupancy grid may turn into: the scanner ray-casts
// every beam against every segment, so more would make the simulator crawl.
inline constexpr size_t kMaxMapSegments = 50000;

}  // namespace ilmr::limits
