// The way the robot came and the way back along it (trail.h).
#include "runtime/trail.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <unordered_map>

namespace ilmr::motion {
namespace {
// A cusp this close (m) to the last kept point moves that point there.
constexpr double kTrailCuspGap = 0.02;
}  // namespace

void Trail::Step(const Pose2& pose, double speed) {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(speed)) return;
  const TrailPoint p{pose.x, pose.y};
  if (pts_.empty()) {
    pts_.push_back(p);
    return;
  }
  const int moving = speed > kTrailMovingSpeed ? 1 : speed < -kTrailMovingSpeed ? -1 : 0;
  if (moving == 0) return;
  const double gap = Distance(pts_.back().x, pts_.back().y, p.x, p.y);
  if (dir_ != 0 && moving != dir_) {
    // A cusp: the place where it reversed ends the piece driven so far.
    if (gap > kTrailCuspGap) {
      pts_.push_back(p);
    } else if (pts_.size() >= 2) {
      pts_.back() = p;
    }
    dir_ = moving;
    return;
  }
  dir_ = moving;
  if (gap < spacing_) return;
  pts_.push_back(p);
  if (pts_.size() >= kMaxTrailPoints) {
    // Bounded: every other point goes (the first stays: where the run began).
    std::vector<TrailPoint> kept;
    kept.reserve(pts_.size() / 2 + 1);
    for (size_t i = 0; i < pts_.size(); i += 2) kept.push_back(pts_[i]);
    if (kept.back().x != pts_.back().x || kept.back().y != pts_.back().y)
      kept.push_back(pts_.back());
    pts_ = std::move(kept);
    spacing_ *= 2;
  }
}

void Trail::Clear() {
  pts_.clear();
  spacing_ = kTrailSpacing;
  dir_ = 0;
}

void Trail::Reframe(const Pose2& was, const Pose2& now) {
  const double dh = WrapAngle(now.h - was.h);
  const double c = std::cos(dh), s = std::sin(dh);
  for (TrailPoint& p : pts_) {
    const double dx = p.x - was.x, dy = p.y - was.y;
    p = {now.x + c * dx - s * dy, now.y + s * dx + c * dy};
  }
}

namespace {

// The trail's points in a grid of kTrailCross cells, for the crossings.
class PointGrid {
 public:
  explicit PointGrid(std::span<const TrailPoint> pts) : pts_(pts) {
    for (size_t i = 0; i < pts.size(); ++i)
      cells_[Key(Cell(pts[i].x), Cell(pts[i].y))].push_back(i);
  }
  // Calls f(j) for every point within `r` (≤ kTrailCross) of (x, y).
  template <typename F>
  void Near(double x, double y, double r, F&& f) const {
    const int64_t cx = Cell(x), cy = Cell(y);
    for (int64_t dx = -1; dx <= 1; ++dx) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = cells_.find(Key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (size_t j : it->second) {
          if (Distance(x, y, pts_[j].x, pts_[j].y) <= r) f(j);
        }
      }
    }
  }

 private:
  static int64_t Cell(double v) { return static_cast<int64_t>(std::floor(v / kTrailCross)); }
  // Cells within ±2^31 of the origin (a trail is at most a few km long).
  static int64_t Key(int64_t cx, int64_t cy) {
    return (cx & 0xffffffffLL) | (static_cast<int64_t>(static_cast<uint64_t>(cy) << 32));
  }
  std::span<const TrailPoint> pts_;
  std::unordered_map<int64_t, std::vector<size_t>> cells_;
};

// Resampled every `step` along the polyline, then smoothed by neighbour
// averaging with both ends held: the crossings' kinks become curves.
std::vector<Point2> Smooth(const std::vector<Point2>& in, double step, int passes) {
  std::vector<Point2> out;
  if (in.empty()) return out;
  out.push_back(in.front());
  double carry = 0;
  for (size_t i = 1; i < in.size(); ++i) {
    const Point2 a = in[i - 1], b = in[i];
    const double len = Distance(a.x, a.y, b.x, b.y);
    double s = step - carry;
    while (s <= len) {
      const double u = s / len;
      out.push_back({a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)});
      s += step;
    }
    carry = len - (s - step);
  }
  if (Distance(out.back().x, out.back().y, in.back().x, in.back().y) > step / 2) {
    out.push_back(in.back());
  } else {
    out.back() = in.back();
  }
  for (int k = 0; k < passes && out.size() > 2; ++k) {
    std::vector<Point2> next = out;
    for (size_t i = 1; i + 1 < out.size(); ++i) {
      next[i] = {0.5 * out[i].x + 0.25 * (out[i - 1].x + out[i + 1].x),
                 0.5 * out[i].y + 0.25 * (out[i - 1].y + out[i + 1].y)};
    }
    out = std::move(next);
  }
  return out;
}

}  // namespace

std::optional<Trail::Way> Trail::WayBack(const Pose2& from, bool may_turn_about) const {
  const size_t n = pts_.size();
  if (n < 2) return std::nullopt;
  // Node 4i + 2s + g: at point i, travelling on to i + 1 (s = 0) or back to
  // i − 1 (s = 1), forwards (g = 0) or reversing (g = 1). Its travel
  // heading is that step's chord; the robot's heading is that, or its
  // opposite reversing.
  auto chord = [&](size_t a, size_t b) {
    return std::atan2(pts_[b].y - pts_[a].y, pts_[b].x - pts_[a].x);
  };
  auto travel = [&](size_t i, int s) {
    if (s == 0) return i + 1 < n ? chord(i, i + 1) : chord(i - 1, i);
    return i > 0 ? chord(i, i - 1) : WrapAngle(chord(0, 1) + kPi);
  };
  auto vehicle = [&](size_t i, int s, int g) {
    return g == 0 ? travel(i, s) : WrapAngle(travel(i, s) + kPi);
  };
  auto node = [](size_t i, int s, int g) {
    return 4 * i + 2 * static_cast<size_t>(s) + static_cast<size_t>(g);
  };
  const PointGrid grid(pts_);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(4 * n, inf);
  std::vector<int64_t> prev(4 * n, -1);
  std::vector<uint8_t> about(4 * n, 0);  // the way from here starts by turning about
  using Entry = std::pair<double, size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  auto push = [&](size_t to, double c, int64_t from_node, bool flip) {
    if (c < cost[to]) {
      cost[to] = c;
      prev[to] = from_node;
      about[to] = flip ? 1 : 0;
      open.push({c, to});
    }
  };
  // Starts: every point within reach, any way and gear, facing as the robot
  // does (else, at kTurnAboutCost, turning about first).
  for (size_t i = 0; i < n; ++i) {
    const double d = Distance(from.x, from.y, pts_[i].x, pts_[i].y);
    if (d > kTrailStartReach) continue;
    for (int s = 0; s < 2; ++s) {
      for (int g = 0; g < 2; ++g) {
        const bool flip = std::abs(WrapAngle(vehicle(i, s, g) - from.h)) > kTrailStartTurn;
        if (flip && !may_turn_about) continue;
        push(node(i, s, g), kTrailJoinCost * d + (flip ? kTurnAboutCost : 0.0), -1, flip);
      }
    }
  }
  size_t goal = 4 * n;
  while (!open.empty()) {
    const auto [c, at] = open.top();
    open.pop();
    if (c > cost[at]) continue;
    const size_t i = at / 4;
    const int s = static_cast<int>((at / 2) % 2);
    const int g = static_cast<int>(at % 2);
    if (i == 0) {
      goal = at;
      break;
    }
    const double per_m = g == 0 ? 1.0 : kTrailReverseCost;
    auto relax = [&](size_t to, double w) {
      if (c + w < cost[to]) {
        cost[to] = c + w;
        prev[to] = static_cast<int64_t>(at);
        about[to] = about[at];
        open.push({cost[to], to});
      }
    };
    // The next step along the trail: keeping the gear, or through a cusp
    // changing it.
    if (s == 0 ? i + 1 < n : i > 0) {
      const size_t j = s == 0 ? i + 1 : i - 1;
      const bool end = s == 0 ? j + 1 >= n : j == 0;
      const double turn = end ? 0.0 : std::abs(WrapAngle(travel(j, s) - travel(i, s)));
      const double len = Distance(pts_[i].x, pts_[i].y, pts_[j].x, pts_[j].y);
      if (turn < kTrailStepTurn) {
        relax(node(j, s, g), len * per_m);
      } else if (turn > kPi - kTrailStepTurn) {
        const int h = 1 - g;
        relax(node(j, s, h), len * per_m + kTrailGearCost);
      }
    }
    // Across to another pass.
    const double v = vehicle(i, s, g);
    grid.Near(pts_[i].x, pts_[i].y, kTrailCross, [&](size_t j) {
      if (j + 2 >= i && j <= i + 2) return;  // its own neighbours: steps, not crossings
      for (int t = 0; t < 2; ++t) {
        if (std::abs(WrapAngle(vehicle(j, t, g) - v)) > kTrailCrossTurn) continue;
        relax(node(j, t, g),
              Distance(pts_[i].x, pts_[i].y, pts_[j].x, pts_[j].y) * per_m + kTrailCrossCost);
      }
    });
  }
  if (goal >= 4 * n) return std::nullopt;
  // The nodes from the start, then pieces of one gear, each smoothed.
  std::vector<size_t> path;
  for (int64_t k = static_cast<int64_t>(goal); k >= 0; k = prev[static_cast<size_t>(k)])
    path.push_back(static_cast<size_t>(k));
  std::reverse(path.begin(), path.end());
  Way way;
  way.turn_about = about[goal] != 0;
  {
    const size_t f = path.front();
    way.heading = vehicle(f / 4, static_cast<int>((f / 2) % 2), static_cast<int>(f % 2));
  }
  std::vector<Point2> piece;
  int piece_gear = static_cast<int>(path.front() % 2);
  auto flush = [&]() {
    if (piece.size() < 2) {
      piece.clear();
      return;
    }
    std::vector<Point2> sm = Smooth(piece, kTrailSmoothSpacing, kTrailSmoothPasses);
    const int dir = piece_gear == 0 ? 1 : -1;
    for (size_t k = 0; k < sm.size(); ++k) {
      if (!way.points.empty() && k == 0 &&
          Distance(way.points.back().x, way.points.back().y, sm[0].x, sm[0].y) < 1e-6) {
        // The cusp between two pieces: the point is the old piece's last.
        continue;
      }
      const Point2& a = sm[k == 0 ? 0 : k - 1];
      const Point2& b = sm[k + 1 < sm.size() ? k + 1 : k];
      const double ch = std::atan2(b.y - a.y, b.x - a.x);
      way.points.push_back(sm[k]);
      way.travel.push_back({dir > 0 ? ch : WrapAngle(ch + kPi), dir});
    }
    double len = 0;
    for (size_t k = 1; k < sm.size(); ++k)
      len += Distance(sm[k - 1].x, sm[k - 1].y, sm[k].x, sm[k].y);
    way.length += len;
    if (dir < 0) way.reversing += len;
    const Point2 last = piece.back();
    piece.clear();
    piece.push_back(last);
  };
  for (size_t k : path) {
    const TrailPoint& p = pts_[k / 4];
    const int g = static_cast<int>(k % 2);
    if (piece.empty() || Distance(piece.back().x, piece.back().y, p.x, p.y) > 1e-6)
      piece.push_back({p.x, p.y});
    if (g != piece_gear) {
      // The cusp: reached in the old gear, it ends that piece and begins
      // the next.
      flush();
      piece_gear = g;
    }
  }
  if (path.size() == 1) {
    // The way begins at the first point itself (the robot is beside
    // where the run started): from the robot there.
    piece = {{from.x, from.y}, piece.front()};
  }
  flush();
  if (way.points.size() < 2) return std::nullopt;
  return way;
}

}  // namespace ilmr::motion
