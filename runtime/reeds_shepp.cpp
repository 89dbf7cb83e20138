// Reeds–Shepp manoeuvres (reeds_shepp.h). Lengths in the words are in units
// of the turning radius: an arc's is its angle (rad), signed by direction.
#include "runtime/reeds_shepp.h"

#include <array>
#include <cmath>
#include <limits>

namespace ilmr::motion {
namespace {

enum class Turn : int { L = 1, S = 0, R = -1 };

struct Word {
  std::array<Turn, 3> turns;
  std::array<double, 3> t;  // signed lengths
};

double Mod2Pi(double a) {
  double m = std::fmod(a, 2 * kPi);
  if (m < 0) m += 2 * kPi;
  return m;
}

void Polar(double x, double y, double* r, double* theta) {
  *r = std::hypot(x, y);
  *theta = std::atan2(y, x);
}

// The base words, for the goal (x, y, phi) in the start's frame at unit
// radius; each returns false when the word does not reach it.
bool LpSpLp(double x, double y, double phi, std::array<double, 3>& t) {
  double u, a;
  Polar(x - std::sin(phi), y - 1 + std::cos(phi), &u, &a);
  t = {Mod2Pi(a), u, Mod2Pi(phi - Mod2Pi(a))};
  return true;
}

bool LpSpRp(double x, double y, double phi, std::array<double, 3>& t) {
  double u1, t1;
  Polar(x + std::sin(phi), y - 1 - std::cos(phi), &u1, &t1);
  if (u1 * u1 < 4) return false;
  const double u = std::sqrt(u1 * u1 - 4);
  const double a = Mod2Pi(t1 + std::atan2(2.0, u));
  t = {a, u, Mod2Pi(a - phi)};
  return true;
}

bool LpRmLp(double x, double y, double phi, std::array<double, 3>& t) {
  const double xi = x - std::sin(phi), eta = y - 1 + std::cos(phi);
  double u1, theta;
  Polar(xi, eta, &u1, &theta);
  if (u1 > 4) return false;
  const double u = -2 * std::asin(u1 / 4);
  const double a = Mod2Pi(theta + u / 2 + kPi);
  t = {a, u, Mod2Pi(phi - a + u)};
  return true;
}

// A word under the transforms: time-flip (every piece the other way),
// reflection (left and right swapped), and for the CCC family backwards
// (the pieces in reverse order).
template <typename F>
void Transforms(F f, std::array<Turn, 3> turns, double x, double y, double phi, bool backwards,
                std::vector<Word>& out) {
  auto flip = [](Turn t) { return t == Turn::L ? Turn::R : t == Turn::R ? Turn::L : Turn::S; };
  for (int variant = 0; variant < (backwards ? 8 : 4); ++variant) {
    const bool timeflip = (variant & 1) != 0, reflect = (variant & 2) != 0,
               reverse = (variant & 4) != 0;
    double gx = x, gy = y;
    if (reverse) {
      // The word from the goal back to the start, read in the goal's frame.
      gx = x * std::cos(phi) + y * std::sin(phi);
      gy = x * std::sin(phi) - y * std::cos(phi);
    }
    const double px = timeflip ? -gx : gx, py = reflect ? -gy : gy;
    const double pphi = (timeflip != reflect) ? -phi : phi;
    std::array<double, 3> t{};
    if (!f(px, py, pphi, t)) continue;
    Word w{turns, t};
    if (timeflip) {
      for (double& v : w.t) v = -v;
    }
    if (reflect) {
      for (Turn& k : w.turns) k = flip(k);
    }
    if (reverse) {
      std::swap(w.turns[0], w.turns[2]);
      std::swap(w.t[0], w.t[2]);
    }
    out.push_back(w);
  }
}

Pose2 Drive(const Pose2& p, Turn turn, double signed_length, double radius) {
  return AdvanceOnArc(p, static_cast<int>(turn) / radius, signed_length * radius);
}

}  // namespace

std::optional<Manoeuvre> ShortestManoeuvre(const Pose2& start, const Pose2& goal, double radius,
                                           double cusp_cost) {
  if (!(radius > 0) || !std::isfinite(radius) || !std::isfinite(start.x) ||
      !std::isfinite(start.y) || !std::isfinite(start.h) || !std::isfinite(goal.x) ||
      !std::isfinite(goal.y) || !std::isfinite(goal.h))
    return std::nullopt;
  const Pose2 rel = ToFrame(start, goal);
  const double x = rel.x / radius, y = rel.y / radius, phi = WrapAngle(goal.h - start.h);
  std::vector<Word> words;
  Transforms(LpSpLp, {Turn::L, Turn::S, Turn::L}, x, y, phi, false, words);
  Transforms(LpSpRp, {Turn::L, Turn::S, Turn::R}, x, y, phi, false, words);
  Transforms(LpRmLp, {Turn::L, Turn::R, Turn::L}, x, y, phi, true, words);
  // Pieces shorter than kMinPiece are left out (a few millimetres the other
  // way would stop the robot twice for nothing); a candidate must then still
  // end within kEndTolerance m and kEndHeading rad of the goal.
  constexpr double kMinPiece = 0.005, kEndTolerance = 0.01, kEndHeading = 0.01;
  std::optional<Manoeuvre> best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (const Word& w : words) {
    Manoeuvre m;
    Pose2 p = start;
    int last_dir = 0;
    for (size_t i = 0; i < 3; ++i) {
      const double len = std::abs(w.t[i]) * radius;
      if (!std::isfinite(len)) break;
      if (len < kMinPiece) continue;
      p = Drive(p, w.turns[i], w.t[i], radius);
      const int dir = w.t[i] < 0 ? -1 : 1;
      if (last_dir != 0 && dir != last_dir) ++m.cusps;
      last_dir = dir;
      m.pieces.push_back({static_cast<int>(w.turns[i]) / radius, len, dir});
      m.length += len;
    }
    if (m.pieces.empty() || Distance(p, goal) > kEndTolerance ||
        std::abs(WrapAngle(p.h - goal.h)) > kEndHeading)
      continue;
    const double cost = m.length + cusp_cost * m.cusps;
    if (cost < best_cost) {
      best_cost = cost;
      best = std::move(m);
    }
  }
  return best;
}

}  // namespace ilmr::motion
