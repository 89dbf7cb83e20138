// The SVG writer for result figures like the seed's (Figures 46–59): the
// world (walls, door openings, boxes, targets, charger), any number of
// reference polylines, the driven trajectory, markers, a scale bar and a
// legend. World coordinates are metres with y up; the writer flips them.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grammar/result.h"
#include "simulator/geometry.h"
#include "simulator/world.h"

namespace ilmr::sim {

class SvgPlot {
 public:
  explicit SvgPlot(std::string title = "") : title_(std::move(title)) {}
  void SetWorld(const World& world) { world_ = &world; }
  // The boxes standing at the end of the run: a box of the world that is
  // not among them (taken by manipulate(take)) is drawn as a dashed outline
  // labelled "taken", one among them the world lacks (left somewhere else)
  // filled. Without it the world's boxes are drawn where they stood.
  void SetBoxesAtEnd(std::vector<Rect> boxes) { end_boxes_ = std::move(boxes); }
  // A dashed reference path (e.g. a Bezier path of a movement command).
  void AddReference(std::vector<Vec2> points, std::string label = "reference");
  // The driven trajectory (solid).
  void AddTrajectory(std::vector<Vec2> points, std::string label = "driven");
  // A marked point (start, goal, collision).
  void AddMarker(Vec2 at, std::string label, std::string_view color = "#d62728");
  // Pixels per metre (default: fit the drawing into about 900 px).
  void SetScale(double px_per_m) { scale_ = px_per_m; }

  std::string Render() const;
  // Writes Render() to `path`; the value is the number of bytes written.
  Result<size_t> Save(const std::string& path) const;

 private:
  struct Line {
    std::vector<Vec2> points;
    std::string label;
    std::string color;
    bool dashed;
  };
  struct Marker {
    Vec2 at;
    std::string label;
    std::string color;
  };
  std::string title_;
  const World* world_ = nullptr;
  std::optional<std::vector<Rect>> end_boxes_;
  std::vector<Line> lines_;
  std::vector<Marker> markers_;
  double scale_ = 0;
};

}  // namespace ilmr::sim
