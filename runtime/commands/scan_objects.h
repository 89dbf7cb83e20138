// Objects the runtime finds in a laser scan by their shape (seed 4.5.4
// findtarget(scanner, object), 5.6.7 findtarget(scanner,box)): the scan is
// cut into clusters where consecutive echoes jump apart; a cluster that
// stands free (the beams beside it reach farther or find nothing) and is
// one straight edge or two edges meeting at a corner is a candidate, with
// the lengths of its visible edges and whether its echoes come from a
// retro-reflector (hal::LaserScan::intensity). Round things (a ball, a
// person's legs) do not fit straight edges and are left out. Pure functions.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "hal/hal.h"
#include "model/robot_model.h"
#include "runtime/pose2.h"
#include "runtime/ref_path.h"

namespace ilmr::runtime {

// Consecutive echoes farther apart than this (m) belong to different clusters.
inline constexpr double kClusterJump = 0.2;
// A free-standing cluster's neighbour beams reach at least this much (m) farther.
inline constexpr double kFreeStanding = 0.3;
// Echoes a cluster needs to be judged at all.
inline constexpr int kMinClusterBeams = 4;
// Largest RMS distance (m) of a cluster's echoes from its one or two edges,
// at least this and 2.5 x the model's scanner noise.
inline constexpr double kMinStraightness = 0.015;
// Objects are looked for up to this far from the scanner (m).
inline constexpr double kObjectSearchRange = 8.0;
// Edge lengths may be this much (m) outside the object's size range: the
// first and last echo lie up to a beam spacing inside the real corners.
inline constexpr double kObjectSizeSlack = 0.08;

struct ScanObject {
  motion::Point2 surface;  // middle of the visible edge that faces the scanner (scan frame)
  motion::Point2 center;   // middle of the cluster's extreme points
  double width = 0;        // longest visible edge, m
  double depth = 0;        // the other visible edge (0: one edge seen), m
  double distance = 0;     // scanner to `surface`, m
  double bearing = 0;      // of `surface` from the scanner's heading, rad
  double facing = 0;       // heading of the inward normal of that edge (into the object), rad
  // The longest visible edge (= surface / facing when one edge is seen): a
  // charger docks on its wide face, whichever edge faces the scanner more.
  motion::Point2 wide_surface;
  double wide_facing = 0;
  bool reflective = false;  // most echoes from a retro-reflector
  int beams = 0;
};

// Every free-standing straight-edged cluster of the scan, nearest first,
// in the frame the scan's origin is given in (dead reckoning).
std::vector<ScanObject> FindScanObjects(const hal::LaserScan& scan, double noise_sigma);

// The size range of an [OBJECTS] entry with two numeric parameters (box
// 0.3 0.6: edges 0.3…0.6 m; charger 0.5 0.5), or nullopt when its
// parameters are no sizes (user yellow 30: a colour, for the camera).
struct ObjectSize {
  double min = 0;
  double max = 0;
};
std::optional<ObjectSize> ObjectSizeOf(const ObjectSpec& spec);

// The charging station ([OBJECTS] `charger`): known by its reflectors, and
// docked at on its wide face.
inline bool IsCharger(std::string_view object) {
  return object == "charger";
}

// Whether `o` is an instance of the object `name` with `size`: every
// visible edge at most size.max, the longest at least size.min (both with
// kObjectSizeSlack), and reflective exactly when the object is a charger
// (charging stations carry reflectors; boxes and furniture do not).
bool MatchesObject(const ScanObject& o, std::string_view name, const ObjectSize& size);

}  // namespace ilmr::runtime
