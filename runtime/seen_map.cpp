#include "runtime/seen_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/avoidance.h"

namespace ilmr::motion {
namespace {

constexpr uint8_t kUnknown = static_cast<uint8_t>(SeenMap::Cell::Unknown);
constexpr uint8_t kFree = static_cast<uint8_t>(SeenMap::Cell::Free);
constexpr uint8_t kOccupied = static_cast<uint8_t>(SeenMap::Cell::Occupied);

// Cells kept between the scanner and the window's edge.
constexpr double kEdgeMargin = kSeenRange + 1.0;  // m

bool Finite(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.h);
}

}  // namespace

SeenMap::SeenMap()
    : n_(static_cast<int>(std::lround(kSeenWindow / kSeenCell))),
      cells_(static_cast<size_t>(n_) * n_, kUnknown) {}

void SeenMap::Clear() {
  std::fill(cells_.begin(), cells_.end(), kUnknown);
  placed_ = false;
}

bool SeenMap::Index(double x, double y, int* ix, int* iy) const {
  if (!placed_ || !std::isfinite(x) || !std::isfinite(y)) return false;
  const double gx = std::floor(x / kSeenCell) - ox_, gy = std::floor(y / kSeenCell) - oy_;
  if (gx < 0 || gy < 0 || gx >= n_ || gy >= n_) return false;
  *ix = static_cast<int>(gx);
  *iy = static_cast<int>(gy);
  return true;
}

SeenMap::Cell SeenMap::At(double x, double y) const {
  int ix = 0, iy = 0;
  if (!Index(x, y, &ix, &iy)) return Cell::Unknown;
  return static_cast<Cell>(Get(ix, iy));
}

void SeenMap::Recentre(double x, double y) {
  const double cx = std::floor(x / kSeenCell), cy = std::floor(y / kSeenCell);
  if (std::abs(cx) > 1e8 || std::abs(cy) > 1e8) return;  // no frame this far out
  const int margin = static_cast<int>(std::ceil(kEdgeMargin / kSeenCell));
  const int nx = static_cast<int>(cx) - n_ / 2, ny = static_cast<int>(cy) - n_ / 2;
  if (!placed_) {
    ox_ = nx;
    oy_ = ny;
    placed_ = true;
    return;
  }
  const int lx = static_cast<int>(cx) - ox_, ly = static_cast<int>(cy) - oy_;
  if (lx >= margin && ly >= margin && lx < n_ - margin && ly < n_ - margin) return;
  // Move the window so the scanner is at its centre; what stays inside is kept.
  std::vector<uint8_t> moved(cells_.size(), kUnknown);
  const int sx = nx - ox_, sy = ny - oy_;  // shift in cells
  for (int iy = 0; iy < n_; ++iy) {
    const int oy = iy + sy;
    if (oy < 0 || oy >= n_) continue;
    for (int ix = 0; ix < n_; ++ix) {
      const int ox = ix + sx;
      if (ox < 0 || ox >= n_) continue;
      moved[static_cast<size_t>(iy) * n_ + ix] = Get(ox, oy);
    }
  }
  cells_ = std::move(moved);
  ox_ = nx;
  oy_ = ny;
}

void SeenMap::Update(const Pose2& scanner, std::span<const double> ranges, double first_angle,
                     double step, double max_range) {
  if (!Finite(scanner) || !std::isfinite(first_angle) || !std::isfinite(step) || !(max_range > 0))
    return;
  Recentre(scanner.x, scanner.y);
  // Placed, and the window holds the scanner: not so far out that Recentre
  // gave up (the cell arithmetic below would leave int's range).
  if (int sx = 0, sy = 0; !Index(scanner.x, scanner.y, &sx, &sy)) return;
  hits_.clear();
  // In cell units from here on: the scanner at (gx, gy) of the window.
  const double gx = scanner.x / kSeenCell - ox_, gy = scanner.y / kSeenCell - oy_;
  const double see_through = kSeeThrough / kSeenCell;
  for (size_t i = 0; i < ranges.size(); ++i) {
    const double r = ranges[i];
    if (std::isnan(r) || r <= 0) continue;  // no reading: nothing seen
    const bool echo = r < max_range - 1e-9;
    const double len = std::min(echo ? r : max_range, kSeenRange) / kSeenCell;
    const double echo_at =
        echo ? r / kSeenCell : std::numeric_limits<double>::infinity();  // cell units
    const double a = scanner.h + first_angle + static_cast<double>(i) * step;
    const double dx = std::cos(a), dy = std::sin(a);
    // Amanatides–Woo: the cells the beam passes, each with where it leaves it.
    int ix = static_cast<int>(std::floor(gx)), iy = static_cast<int>(std::floor(gy));
    const int stx = dx > 0 ? 1 : -1, sty = dy > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double ddx = dx != 0 ? 1 / std::abs(dx) : inf, ddy = dy != 0 ? 1 / std::abs(dy) : inf;
    double tx = dx != 0 ? (dx > 0 ? ix + 1 - gx : gx - ix) * ddx : inf;
    double ty = dy != 0 ? (dy > 0 ? iy + 1 - gy : gy - iy) * ddy : inf;
    while (ix >= 0 && iy >= 0 && ix < n_ && iy < n_) {
      const double leave = std::min(tx, ty);
      if (leave >= len) {
        // The beam ends in this cell: its echo is marked below; without an
        // echo (or one beyond kSeenRange) the cell was seen through.
        if (!echo || r > kSeenRange) Ref(ix, iy) = kFree;
        break;
      }
      uint8_t& c = Ref(ix, iy);
      if (c != kOccupied || echo_at - leave >= see_through) c = kFree;
      if (tx < ty) {
        tx += ddx;
        ix += stx;
      } else {
        ty += ddy;
        iy += sty;
      }
    }
    if (echo && r <= kSeenRange) {
      int hx = 0, hy = 0;
      const double ex = scanner.x + r * dx, ey = scanner.y + r * dy;
      if (Index(ex, ey, &hx, &hy)) hits_.push_back(hy * n_ + hx);
    }
  }
  // An echo wins over a beam of the same scan passing through its cell.
  for (const int h : hits_) cells_[static_cast<size_t>(h)] = kOccupied;
}

void SeenMap::MarkFootprint(const Pose2& robot, const BodyExtent& body, double half_width) {
  if (!Finite(robot) || !(half_width > 0)) return;
  Recentre(robot.x, robot.y);
  if (int rx = 0, ry = 0; !Index(robot.x, robot.y, &rx, &ry)) return;
  const double pad = kSeenCell / 2;
  const double reach = std::max(body.front, body.rear) + half_width + kSeenCell;
  int lx = 0, ly = 0, hx = 0, hy = 0;
  const double c = std::cos(robot.h), s = std::sin(robot.h);
  const double x0 = std::floor((robot.x - reach) / kSeenCell) - ox_;
  const double y0 = std::floor((robot.y - reach) / kSeenCell) - oy_;
  const double x1 = std::floor((robot.x + reach) / kSeenCell) - ox_;
  const double y1 = std::floor((robot.y + reach) / kSeenCell) - oy_;
  // Clamped before the conversion: a huge body or pose would be undefined
  // behaviour in the cast (found by the fuzz target `image`).
  lx = static_cast<int>(std::clamp(x0, 0.0, static_cast<double>(n_)));
  ly = static_cast<int>(std::clamp(y0, 0.0, static_cast<double>(n_)));
  hx = static_cast<int>(std::clamp(x1, -1.0, static_cast<double>(n_ - 1)));
  hy = static_cast<int>(std::clamp(y1, -1.0, static_cast<double>(n_ - 1)));
  for (int iy = ly; iy <= hy; ++iy) {
    for (int ix = lx; ix <= hx; ++ix) {
      const double px = (ox_ + ix + 0.5) * kSeenCell - robot.x;
      const double py = (oy_ + iy + 0.5) * kSeenCell - robot.y;
      const double ax = c * px + s * py, ay = -s * px + c * py;
      const bool inside = ax <= body.front && ax >= -body.rear && std::abs(ay) <= half_width;
      const bool padded =
          ax <= body.front + pad && ax >= -body.rear - pad && std::abs(ay) <= half_width + pad;
      uint8_t& cell = Ref(ix, iy);
      // Nothing stands where the robot is; a cell only half under it may
      // hold the wall it stands beside.
      if (inside || (padded && cell == kUnknown)) cell = kFree;
    }
  }
}

size_t SeenMap::Count(Cell c) const {
  if (!placed_) return c == Cell::Unknown ? cells_.size() : 0;
  return static_cast<size_t>(std::count(cells_.begin(), cells_.end(), static_cast<uint8_t>(c)));
}

std::vector<Point2> SeenMap::Cells(Cell c) const {
  std::vector<Point2> out;
  if (!placed_) return out;
  for (int iy = 0; iy < n_; ++iy) {
    for (int ix = 0; ix < n_; ++ix) {
      if (Get(ix, iy) == static_cast<uint8_t>(c))
        out.push_back({(ox_ + ix + 0.5) * kSeenCell, (oy_ + iy + 0.5) * kSeenCell});
    }
  }
  return out;
}

SeenMap::Cell SweepSeen(const SeenMap& map, std::span<const Pose2> poses, const BodyExtent& body,
                        double half_width, size_t* first_not_free) {
  // The body's points every half cell, its edges included.
  const double len = body.front + body.rear;
  const int nx = std::max(1, static_cast<int>(std::ceil(len / (kSeenCell / 2))));
  const int ny = std::max(1, static_cast<int>(std::ceil(2 * half_width / (kSeenCell / 2))));
  SeenMap::Cell worst = SeenMap::Cell::Free;
  if (first_not_free != nullptr) *first_not_free = poses.size();
  for (size_t k = 0; k < poses.size(); ++k) {
    const Pose2& p = poses[k];
    const double c = std::cos(p.h), s = std::sin(p.h);
    for (int i = 0; i <= nx; ++i) {
      const double ax = -body.rear + len * i / nx;
      for (int j = 0; j <= ny; ++j) {
        const double ay = -half_width + 2 * half_width * j / ny;
        const SeenMap::Cell cell = map.At(p.x + c * ax - s * ay, p.y + s * ax + c * ay);
        if (cell == SeenMap::Cell::Free) continue;
        if (worst == SeenMap::Cell::Free && first_not_free != nullptr) *first_not_free = k;
        if (cell == SeenMap::Cell::Occupied) return cell;
        worst = cell;
      }
    }
  }
  return worst;
}

}  // namespace ilmr::motion
