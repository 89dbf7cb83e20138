// The protective field (ISO 3691-4 4.8, the idea of Nav2's collision
// monitor): independent of the task and of obstacle avoidance, the HAL
// limits every drive command so that the robot can stop before anything the
// scanner sees on the way its body is about to sweep.
//
// The way ahead is the robot's footprint, widened by `field_side` on each
// side, swept along the commanded curvature in the commanded direction. The
// field measures the free travel along it (m, to the first scan echo the
// swept footprint would touch) and allows the speed from which the robot
// stops short of that echo by `field_margin`:
//     v · field_reaction + v² / (2 · max_decel) + field_margin ≤ free travel
// (the reaction covers the tick and the drive's latency: each tick the field
// measures the last scan from the robot's pose now, so a standing obstacle
// is where the scan put it; one that moves is not foreseen). Where that allows less
// than the request, the robot slows (the slow-down zone) with its
// curvature kept; where it allows next to nothing, the field stops the
// robot (the stop zone): a note (RunFieldStop), the speed brought down at
// the vehicle's braking limit, and no motion until the way has been clear
// for `field_hold` s — then the running movement's own commands go on, the
// speed rising within max_accel. A stop zone that does not clear within
// `stall_timeout` latches the HAL's protective stop (RunFieldHeld), which
// ends the run. Only the model file turns the field off (`field 0`).
#pragma once

#include <span>
#include <string>

#include "model/robot_model.h"

namespace ilmr::hal {

struct FieldConfig {
  bool on = true;
  double margin = 0.05;   // m, what is left before the echo at a stop
  double side = 0.05;     // m, on each side of the footprint
  double reaction = 0.1;  // s, the tick and the drive's latency
  double hold = 1.0;      // s, the way clear before motion resumes
  double timeout = 30;    // s, a stop zone that does not clear latches
  double accel = 0.5;     // m/s², the resume after a stop
  double brake = 0.75;    // m/s², the stopping distance; the speed falls at most this fast
  // The body about the reference point (model/body.h).
  double front = 0.84, rear = 0.36, half_width = 0.3;
};
FieldConfig FieldConfigFrom(const RobotModel& model);

// A point in the robot's frame at the reference point (x ahead, y left).
struct FieldPoint {
  double x = 0, y = 0;
};

// How far (m, travel of the reference point) the widened footprint can move
// along curvature `curvature`, forwards (dir > 0) or reversing (dir < 0),
// before it touches one of `points`; `reach` when nothing is that near.
// A point already under the footprint gives 0.
double FreeTravel(const FieldConfig& c, std::span<const FieldPoint> points, double curvature,
                  int dir, double reach);

// The highest speed from which the robot stops within `free` m, keeping the
// margin (0 when the margin does not fit).
double AllowedSpeed(const FieldConfig& c, double free);
// The distance the field needs ahead at speed `v`: the stopping distance
// and the margin.
double StopDistance(const FieldConfig& c, double v);

}  // namespace ilmr::hal
