// Reeds–Shepp manoeuvres: the shortest way for a vehicle that drives
// forwards and backwards on arcs of one turning radius and straights from a
// pose to any other (Reeds & Shepp 1990). What `gotoxy(…, r)` and
// `gotorelxy(…, r)` drive when no single Bezier curve within the curvature
// limit reaches the goal — behind the robot, beside it, facing back.
//
// The words searched are the CSC family (L+S+L+, L+S+R+) and the CCC family
// with a cusp (L+R−L+), each under the paper's time-flip, reflection and
// backwards transforms: 16 of the 48 words. L+S+L+ alone reaches every pose
// forwards, so a manoeuvre always exists; the others give the shorter ones
// with reversals. It is the shortest of these words, not always the true
// Reeds–Shepp optimum: the CCCC and CCSC words are not searched, and each
// piece's length is taken in [0, 2π) (the paper's signed wrap would add
// L+R−L− and the like). Every candidate is integrated from the start and kept only
// when it ends at the goal, so a word's closed form can never hand the
// controller a path to somewhere else.
#pragma once

#include <optional>
#include <vector>

#include "runtime/pose2.h"

namespace ilmr::motion {

// One piece of a manoeuvre: vehicle curvature (+1/ρ left, −1/ρ right, 0
// straight) over `length` metres, driven forwards (+1) or backwards (−1).
struct ManoeuvrePiece {
  double curvature = 0;
  double length = 0;
  int direction = 1;
};

struct Manoeuvre {
  std::vector<ManoeuvrePiece> pieces;
  double length = 0;  // m, all pieces
  int cusps = 0;      // changes of direction
};

// The shortest manoeuvre from `start` to `goal` on arcs of `radius` (m, > 0)
// and straights; each cusp counts `cusp_cost` metres more in the comparison
// (the robot stops there). nullopt only for a non-finite input.
std::optional<Manoeuvre> ShortestManoeuvre(const Pose2& start, const Pose2& goal, double radius,
                                           double cusp_cost = 0);

}  // namespace ilmr::motion
