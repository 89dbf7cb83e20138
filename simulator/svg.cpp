// Rendering of SvgPlot (see svg.h): fit, flip, draw, legend, scale bar.
#include "simulator/svg.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

namespace ilmr::sim {

namespace {
// Reference paths cycle through these; the trajectory is always black.
constexpr std::string_view kReferenceColors[] = {"#1f77b4", "#2ca02c", "#9467bd",
                                                 "#ff7f0e", "#8c564b", "#e377c2"};
constexpr double kMargin = 40;       // px around the drawing
constexpr double kLegendRow = 18;    // px per legend line
constexpr double kTargetSize = 900;  // px of the longer side when fitting

std::string Escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// The largest 1, 2 or 5 × 10^k metres that is at most a fifth of `span`.
double NiceLength(double span) {
  const double raw = std::max(span / 5, 1e-3);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= raw) return m * p;
  }
  return p;
}
}  // namespace

void SvgPlot::AddReference(std::vector<Vec2> points, std::string label) {
  size_t n = 0;
  for (const Line& l : lines_) n += l.dashed ? 1 : 0;
  const std::string color(kReferenceColors[n % std::size(kReferenceColors)]);
  lines_.push_back({std::move(points), std::move(label), color, true});
}

void SvgPlot::AddTrajectory(std::vector<Vec2> points, std::string label) {
  lines_.push_back({std::move(points), std::move(label), "#000000", false});
}

void SvgPlot::AddMarker(Vec2 at, std::string label, std::string_view color) {
  markers_.push_back({at, std::move(label), std::string(color)});
}

std::string SvgPlot::Render() const {
  Vec2 lo{0, 0}, hi{1, 1};
  bool any = false;
  auto grow = [&](Vec2 p) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
    if (!any) lo = hi = p, any = true;
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  };
  if (world_ != nullptr) {
    Vec2 wl, wh;
    world_->Bounds(&wl, &wh);
    grow(wl), grow(wh);
  }
  for (const Line& l : lines_) {
    for (Vec2 p : l.points) grow(p);
  }
  for (const Marker& m : markers_) grow(m.at);
  const double span = std::max({hi.x - lo.x, hi.y - lo.y, 1.0});
  const double k = scale_ > 0 ? scale_ : kTargetSize / span;
  // Only labelled lines get a legend row (a run re-plans often; its
  // unlabelled reference pieces share the first piece's row).
  const auto labelled =
      std::count_if(lines_.begin(), lines_.end(), [](const Line& l) { return !l.label.empty(); });
  const double legend_h = kLegendRow * static_cast<double>(labelled + 2);
  const double w = (hi.x - lo.x) * k + 2 * kMargin;
  const double h = (hi.y - lo.y) * k + 2 * kMargin + legend_h;
  auto X = [&](double x) { return kMargin + (x - lo.x) * k; };
  auto Y = [&](double y) { return kMargin + (hi.y - y) * k; };

  std::string out = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
      "viewBox=\"0 0 {:.0f} {:.0f}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      w, h, w, h);
  if (!title_.empty()) {
    out += fmt::format("<text x=\"{:.1f}\" y=\"20\" font-size=\"14\">{}</text>\n", kMargin,
                       Escape(title_));
  }
  auto seg = [&](const Segment& s, std::string_view style) {
    out += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" {}/>\n",
                       X(s.a.x), Y(s.a.y), X(s.b.x), Y(s.b.y), style);
  };
  if (world_ != nullptr) {
    for (const Segment& s : world_->walls) seg(s, "stroke=\"#444\" stroke-width=\"3\"");
    for (const Door& d : world_->doors) {
      seg(d.opening, "stroke=\"#e6a700\" stroke-width=\"2\" stroke-dasharray=\"2 3\"");
    }
    auto box = [&](const Rect& b, bool taken) {
      std::string pts;
      for (Vec2 c : b.Corners()) pts += fmt::format("{:.1f},{:.1f} ", X(c.x), Y(c.y));
      if (!taken) {
        out += fmt::format("<polygon points=\"{}\" fill=\"#c8b08a\" stroke=\"#6b5a3a\"/>\n", pts);
        return;
      }
      out += fmt::format(
          "<polygon points=\"{}\" fill=\"none\" stroke=\"#6b5a3a\" stroke-dasharray=\"3 3\"/>\n",
          pts);
      out += fmt::format(
          "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"10\" fill=\"#6b5a3a\">taken</text>\n",
          X(b.center.x + b.half_length) + 3, Y(b.center.y) + 3);
    };
    // A box is the same box at the end when its centre moved less than 1 cm.
    auto among = [](const Rect& b, const std::vector<Rect>& list) {
      return std::any_of(list.begin(), list.end(), [&](const Rect& o) {
        return std::hypot(o.center.x - b.center.x, o.center.y - b.center.y) < 0.01;
      });
    };
    for (const Rect& b : world_->boxes) box(b, end_boxes_ && !among(b, *end_boxes_));
    if (end_boxes_) {
      for (const Rect& b : *end_boxes_)
        if (!among(b, world_->boxes)) box(b, false);
    }
    for (const Target& t : world_->targets) {
      out += fmt::format(
          "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\" fill=\"{}\" stroke=\"black\"/>\n",
          X(t.position.x), Y(t.position.y), std::max(2.0, t.radius * k), Escape(t.color));
    }
    if (auto body = world_->ChargerBody()) {
      std::string pts;
      for (Vec2 c : body->Corners()) pts += fmt::format("{:.1f},{:.1f} ", X(c.x), Y(c.y));
      out += fmt::format("<polygon points=\"{}\" fill=\"#17becf\" stroke=\"#0b6e78\"/>\n", pts);
    }
  }
  for (const Line& l : lines_) {
    std::string pts;
    for (Vec2 p : l.points) {
      if (std::isfinite(p.x) && std::isfinite(p.y))
        pts += fmt::format("{:.1f},{:.1f} ", X(p.x), Y(p.y));
    }
    out +=
        fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n",
                    pts, l.color, l.dashed ? 1.5 : 2, l.dashed ? " stroke-dasharray=\"6 4\"" : "");
  }
  for (const Marker& m : markers_) {
    out += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"{}\"/>\n", X(m.at.x),
                       Y(m.at.y), Escape(m.color));
    out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", X(m.at.x) + 6, Y(m.at.y) - 6,
                       Escape(m.label));
  }
  // Scale bar, bottom left, under the drawing.
  const double bar = NiceLength(span);
  const double by = (hi.y - lo.y) * k + kMargin + 20;
  out += fmt::format(
      "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"black\" "
      "stroke-width=\"3\"/>\n<text x=\"{:.1f}\" y=\"{:.1f}\">{} m</text>\n",
      kMargin, by, kMargin + bar * k, by, kMargin + bar * k + 6, by + 4, bar);
  // Legend, under the scale bar.
  double ly = by + kLegendRow;
  for (const Line& l : lines_) {
    if (l.label.empty()) continue;
    out += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
        "stroke-width=\"2\"{}/>\n<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n",
        kMargin, ly, kMargin + 30, ly, l.color, l.dashed ? " stroke-dasharray=\"6 4\"" : "",
        kMargin + 36, ly + 4, Escape(l.label));
    ly += kLegendRow;
  }
  out += "</svg>\n";
  return out;
}

Result<size_t> SvgPlot::Save(const std::string& path) const {
  const std::string text = Render();
  // Closed before the check: a full disk shows only when the buffer is written.
  errno = 0;
  std::ofstream f(path, std::ios::binary);
  f << text;
  f.close();
  if (!f) {
    return Error{fmt::format("cannot write `{}`: {}", path,
                             errno != 0 ? std::strerror(errno) : "write failed")};
  }
  return text.size();
}

}  // namespace ilmr::sim
