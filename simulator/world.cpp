// The `.world` parser and the bundled worlds. One element per line; the
// element table below is the whole vocabulary (docs/SIMULATOR.md lists the
// same rows, and a test checks that). After reading, doors cut their gaps
// into the walls they lie on. Worlds fail closed: every line that does not
// parse is an error (reported, and the parser goes on to the next line), and
// LoadWorld refuses a world with any error, bundled or not.
#include "simulator/world.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <span>
#include <utility>

#include "grammar/ascii.h"
#include "grammar/geometry.h"
#include "grammar/limits.h"
#include "grammar/result.h"
#include "simulator/limits.h"
#include "simulator/occupancy_map.h"

namespace ilmr::sim {

extern const std::span<const std::pair<std::string_view, std::string_view>> kBundledWorlds;

namespace {

// The element table: keyword, the syntax a warning quotes, one line of help.
// Units: metres, degrees, metres per second.
constexpr WorldElementSpec kWorldElements[] = {
    {"name", "name NAME", "the world's name (default: the file name)"},
    {"start", "start X Y H_DEG", "the robot's start pose"},
    {"wall", "wall X1 Y1 X2 Y2 [X3 Y3 ...]", "a wall along a polyline of two or more points"},
    {"door", "door X1 Y1 X2 Y2 [NAME]",
     "a door opening (0.8-1.2 m) cut into the wall it lies on; kept as ground truth for door "
     "finders"},
    {"box", "box CX CY LENGTH WIDTH [H_DEG]", "a rectangular obstacle, centre, size and heading"},
    {"target", "target NAME COLOR X Y [RADIUS] [path SPEED X Y ...]",
     "a coloured round target (radius 0.15 m by default), solid to the scanner and the robot's "
     "body; with a path it moves back and forth along start point and path points at SPEED (a "
     "target that moves is a person)"},
    {"person", "person NAME COLOR X Y [RADIUS] [path SPEED X Y ...]",
     "a person, standing or (with a path) walking: a target of radius 0.25 m by default that "
     "contacts name as `person NAME`"},
    {"charger", "charger X Y H_DEG [WIDTH DEPTH]",
     "the charging station: the centre of its docking face, looking along H_DEG; its body "
     "(0.5 x 0.3 m by default) is an obstacle with retro-reflectors; a robot whose front stands "
     "still within 0.3 m of the face centre charges"},
    {"map", "map FILE.yaml",
     "the walls of a ROS map_server map (YAML + PGM occupancy grid), relative to this file"},
};

struct Token {
  std::string_view text;
  uint32_t offset = 0;
};

// State of one parse: the tokens of the current line and where to report.
class WorldParser {
 public:
  WorldParser(SourceManager& sm, FileId file, DiagnosticEngine& diags)
      : sm_(sm), file_(file), diags_(diags) {}
  World Run();

  // The parser of each element, in the order of kWorldElements.
  using ParseFn = bool (WorldParser::*)();
  static const ParseFn kParsers[];

 private:
  bool ParseName();
  bool ParseStart();
  bool ParseWall();
  bool ParseDoor();
  bool ParseBox();
  bool ParseTarget();
  bool ParsePerson();
  bool ParseCharger();
  bool ParseMap();

  void Tokenize(std::string_view line, uint32_t offset);
  void ParseLine();
  bool Number(size_t i, double* out);
  bool Numbers(size_t from, size_t count, double* out);
  bool Fail(std::string_view syntax);
  bool Budget();
  // Counts `n` more obstacle segments; false (and the world refused) past
  // limits::kMaxWorldSegments.
  bool AddSegments(size_t n);
  SourceRange LineRange() const;
  void CutDoors();
  // The file's first byte that is no text (a control byte other than a tab
  // or a line end), refused with WorldNotText; false when there is one.
  bool IsText(const SourceFile& f);
  // After the last line: the start pose on a free cell of every map loaded
  // (WorldStartOutsideMap, WorldMapStartNotFree).
  void CheckStartOnMaps();
  template <typename T>
  std::string UniqueName(const std::vector<T>& taken, std::string name, std::string_view what);

  SourceManager& sm_;
  FileId file_;
  DiagnosticEngine& diags_;
  World world_;
  std::vector<Token> tokens_;
  const WorldElementSpec* current_ = nullptr;
  size_t warnings_ = 0;
  bool gave_up_ = false;
  size_t segments_ = 0;
  size_t elements_ = 0;      // lines with an element (known or not)
  bool start_line_ = false;  // a `start` line, even one refused
  std::vector<Segment> raw_walls_;
  std::vector<OccupancyGrid> grids_;  // of the `map` lines, for the start check
  SourceRange charger_at_;
};

const WorldParser::ParseFn WorldParser::kParsers[] = {
    &WorldParser::ParseName,   &WorldParser::ParseStart,   &WorldParser::ParseWall,
    &WorldParser::ParseDoor,   &WorldParser::ParseBox,     &WorldParser::ParseTarget,
    &WorldParser::ParsePerson, &WorldParser::ParseCharger, &WorldParser::ParseMap,
};
static_assert(std::size(WorldParser::kParsers) == std::size(kWorldElements));

bool WorldParser::Budget() {
  if (gave_up_) return false;
  if (++warnings_ <= kMaxWorldWarnings) return true;
  diags_.Emit(DiagId::WorldTooManyWarnings, LineRange(), kMaxWorldWarnings);
  gave_up_ = true;
  return false;
}

bool WorldParser::AddSegments(size_t n) {
  segments_ += n;
  if (segments_ <= limits::kMaxWorldSegments) return true;
  diags_.Emit(DiagId::WorldTooManySegments, LineRange(), limits::kMaxWorldSegments,
              limits::kMaxWorldSegments);
  gave_up_ = true;
  return false;
}

SourceRange WorldParser::LineRange() const {
  if (tokens_.empty()) return {file_, 0, 0};
  const Token& last = tokens_.back();
  return {file_, tokens_.front().offset, last.offset + static_cast<uint32_t>(last.text.size())};
}

void WorldParser::Tokenize(std::string_view line, uint32_t offset) {
  tokens_.clear();
  const size_t hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() &&
           (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == ',')) {
      ++i;
    }
    const size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r' &&
           line[i] != ',') {
      ++i;
    }
    if (i > b) tokens_.push_back({line.substr(b, i - b), offset + static_cast<uint32_t>(b)});
  }
}

bool WorldParser::Number(size_t i, double* out) {
  if (i >= tokens_.size()) return Fail(current_->syntax);
  const std::string_view t = tokens_[i].text;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), *out);
  if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(*out)) {
    if (Budget()) {
      diags_.Emit(DiagId::WorldBadNumber,
                  SourceRange{file_, tokens_[i].offset,
                              tokens_[i].offset + static_cast<uint32_t>(t.size())},
                  t);
    }
    return false;
  }
  if (std::abs(*out) > limits::kMaxWorldCoordinate) {
    diags_.Emit(
        DiagId::WorldCoordinateTooLarge,
        SourceRange{file_, tokens_[i].offset, tokens_[i].offset + static_cast<uint32_t>(t.size())},
        t, limits::kMaxWorldCoordinate);
    gave_up_ = true;
    return false;
  }
  return true;
}

bool WorldParser::Numbers(size_t from, size_t count, double* out) {
  for (size_t k = 0; k < count; ++k) {
    if (!Number(from + k, &out[k])) return false;
  }
  return true;
}

bool WorldParser::Fail(std::string_view syntax) {
  if (Budget()) {
    diags_.Emit(DiagId::WorldBadLine, LineRange(), sm_.Text(LineRange()), syntax);
  }
  return false;
}

// name = "name" NAME
bool WorldParser::ParseName() {
  if (tokens_.size() != 2) return Fail(current_->syntax);
  world_.name = std::string(tokens_[1].text);
  return true;
}

// start = "start" X Y H_DEG
bool WorldParser::ParseStart() {
  start_line_ = true;
  double v[3];
  if (tokens_.size() != 4) return Fail(current_->syntax);
  if (!Numbers(1, 3, v)) return false;
  if (world_.has_start && Budget()) {
    diags_.Emit(DiagId::WorldDuplicate, LineRange(), "start", sm_.Begin(world_.start_at).line);
  }
  world_.start = {v[0], v[1], Deg2Rad(v[2])};
  world_.has_start = true;
  world_.start_at = LineRange();
  return true;
}

// wall = "wall" X1 Y1 X2 Y2 { X Y }
bool WorldParser::ParseWall() {
  const size_t n = tokens_.size() - 1;
  if (n < 4 || n % 2 != 0) return Fail(current_->syntax);
  if (!AddSegments(n / 2 - 1)) return false;
  std::vector<double> v(n);
  if (!Numbers(1, n, v.data())) return false;
  for (size_t k = 2; k + 1 < n; k += 2) {
    const Segment seg{{v[k - 2], v[k - 1]}, {v[k], v[k + 1]}};
    if (seg.Length() > 0) {
      raw_walls_.push_back(seg);
    } else if (Budget()) {  // BAD-INPUTS W-07: degenerate geometry is dropped, said once
      diags_.Emit(DiagId::WorldZeroLengthWall, LineRange(), seg.a.x, seg.a.y);
    }
  }
  return true;
}

// Door and target names are unique (BAD-INPUTS W-07): a second one with a
// name already taken gets the first free `NAME_2`, `NAME_3`, … and a warning.
template <typename T>
std::string WorldParser::UniqueName(const std::vector<T>& taken, std::string name,
                                    std::string_view what) {
  auto used = [&](const std::string& n) {
    return std::any_of(taken.begin(), taken.end(), [&](const T& t) { return t.name == n; });
  };
  if (!used(name)) return name;
  std::string renamed;
  for (int k = 2; renamed.empty() || used(renamed); ++k) renamed = fmt::format("{}_{}", name, k);
  if (Budget()) diags_.Emit(DiagId::WorldDuplicateName, LineRange(), what, name, renamed);
  return renamed;
}

// door = "door" X1 Y1 X2 Y2 [ NAME ]
bool WorldParser::ParseDoor() {
  double v[4];
  if (tokens_.size() != 5 && tokens_.size() != 6) return Fail(current_->syntax);
  if (!Numbers(1, 4, v)) return false;
  Door d{{{v[0], v[1]}, {v[2], v[3]}}, "", false};
  d.name = UniqueName(world_.doors,
                      tokens_.size() == 6 ? std::string(tokens_[5].text)
                                          : "door" + std::to_string(world_.doors.size() + 1),
                      "door");
  if ((d.Width() < kMinDoorWidth || d.Width() > kMaxDoorWidth) && Budget()) {
    diags_.Emit(DiagId::WorldDoorWidth, LineRange(), fmt::format("{:.2f}", d.Width()));
  }
  world_.doors.push_back(std::move(d));
  return true;
}

// box = "box" CX CY LENGTH WIDTH [ H_DEG ]
bool WorldParser::ParseBox() {
  double v[5] = {0, 0, 0, 0, 0};
  if (tokens_.size() != 5 && tokens_.size() != 6) return Fail(current_->syntax);
  if (!Numbers(1, tokens_.size() - 1, v)) return false;
  if (v[2] <= 0 || v[3] <= 0) return Fail(current_->syntax);
  if (!AddSegments(4)) return false;
  world_.boxes.push_back({{v[0], v[1]}, Deg2Rad(v[4]), v[2] / 2, v[3] / 2});
  return true;
}

// person = "person" NAME COLOR X Y [ RADIUS ] [ "path" SPEED X Y { X Y } ]
bool WorldParser::ParsePerson() {
  return ParseTarget();
}

// target = "target" NAME COLOR X Y [ RADIUS ] [ "path" SPEED X Y { X Y } ]
bool WorldParser::ParseTarget() {
  if (tokens_.size() < 5) return Fail(current_->syntax);
  const bool person = current_->keyword == "person";
  Target t{std::string(tokens_[1].text),
           std::string(tokens_[2].text),
           {},
           person ? 0.25 : 0.15,
           0,
           {},
           person};
  double v[2];
  if (!Numbers(3, 2, v)) return false;
  t.position = {v[0], v[1]};
  size_t i = 5;
  if (i < tokens_.size() && tokens_[i].text != "path") {
    if (!Number(i++, &t.radius)) return false;
    if (t.radius <= 0) return Fail(current_->syntax);
  }
  if (i < tokens_.size()) {
    const size_t n = tokens_.size() - i - 2;
    if (tokens_[i].text != "path" || tokens_.size() < i + 4 || n % 2 != 0) {
      return Fail(current_->syntax);
    }
    if (!Number(i + 1, &t.speed)) return false;
    if (t.speed < 0) return Fail(current_->syntax);
    std::vector<double> p(n);
    if (!Numbers(i + 2, n, p.data())) return false;
    for (size_t k = 0; k + 1 < n; k += 2) t.path.push_back({p[k], p[k + 1]});
  }
  t.name = UniqueName(world_.targets, std::move(t.name), "target");
  world_.targets.push_back(std::move(t));
  return true;
}

// charger = "charger" X Y H_DEG [ WIDTH DEPTH ]
bool WorldParser::ParseCharger() {
  double v[5] = {0, 0, 0, 0.5, 0.3};
  if (tokens_.size() != 4 && tokens_.size() != 6) return Fail(current_->syntax);
  if (!Numbers(1, tokens_.size() - 1, v)) return false;
  if (world_.charger && Budget()) {
    diags_.Emit(DiagId::WorldDuplicate, LineRange(), "charger", sm_.Begin(charger_at_).line);
  }
  if (!world_.charger && !AddSegments(4)) return false;
  if (v[3] < 0.1 || v[3] > 2 || v[4] < 0.1 || v[4] > 2) {
    if (Budget()) diags_.Emit(DiagId::WorldChargerSize, LineRange(), v[3], v[4]);
    return false;
  }
  charger_at_ = LineRange();
  world_.charger = hal::Pose{v[0], v[1], Deg2Rad(v[2])};
  world_.charger_width = v[3];
  world_.charger_depth = v[4];
  return true;
}

// map = "map" FILE
bool WorldParser::ParseMap() {
  if (tokens_.size() != 2) return Fail(current_->syntax);
  std::filesystem::path p(std::string(tokens_[1].text));
  if (p.is_relative()) p = std::filesystem::path(sm_.File(file_).Name()).parent_path() / p;
  const SourceRange where = LineRange();
  auto grid = LoadOccupancyMap(p.string(), sm_, diags_);
  if (!grid) return false;
  for (const Segment& s : GridWalls(*grid, diags_, where)) world_.walls_from_map.push_back(s);
  world_.map_source = p.string();
  grids_.push_back(std::move(*grid));
  return true;
}

void WorldParser::ParseLine() {
  const std::string word = AsciiLower(tokens_[0].text);
  for (size_t i = 0; i < std::size(kWorldElements); ++i) {
    if (kWorldElements[i].keyword == word) {
      current_ = &kWorldElements[i];
      (this->*kParsers[i])();
      return;
    }
  }
  std::vector<std::string_view> names;
  for (const WorldElementSpec& e : kWorldElements) names.push_back(e.keyword);
  if (Budget()) {
    diags_.Emit(DiagId::WorldUnknownElement,
                SourceRange{file_, tokens_[0].offset,
                            tokens_[0].offset + static_cast<uint32_t>(tokens_[0].text.size())},
                tokens_[0].text, DidYouMean(word, names));
  }
}

// Cuts each door's gap out of the wall segment it lies on.
void WorldParser::CutDoors() {
  for (Door& d : world_.doors) {
    for (size_t w = 0; w < raw_walls_.size(); ++w) {
      const Segment s = raw_walls_[w];
      if (PointSegmentDistance(d.opening.a, s) > kDoorOnWallTolerance ||
          PointSegmentDistance(d.opening.b, s) > kDoorOnWallTolerance) {
        continue;
      }
      const Vec2 e = s.b - s.a;
      const double len2 = Dot(e, e);
      double ua = Dot(d.opening.a - s.a, e) / len2, ub = Dot(d.opening.b - s.a, e) / len2;
      if (ua > ub) std::swap(ua, ub);
      raw_walls_.erase(raw_walls_.begin() + static_cast<std::ptrdiff_t>(w));
      if (ua > 1e-9) raw_walls_.push_back({s.a, s.a + ua * e});
      if (ub < 1 - 1e-9) raw_walls_.push_back({s.a + ub * e, s.b});
      d.on_wall = true;
      break;
    }
    if (!d.on_wall && Budget()) {
      diags_.Emit(DiagId::WorldDoorNotOnWall, SourceRange{file_, 0, 0}, d.opening.a.x,
                  d.opening.a.y, d.opening.b.x, d.opening.b.y);
    }
  }
  world_.walls = raw_walls_;
  world_.walls.insert(world_.walls.end(), world_.walls_from_map.begin(),
                      world_.walls_from_map.end());
  world_.walls_from_map.clear();
}

bool WorldParser::IsText(const SourceFile& f) {
  const std::string_view text = f.Text();
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 || c == '\t' || c == '\n' || c == '\r') continue;
    const auto at = static_cast<uint32_t>(i);
    diags_.Emit(DiagId::WorldNotText, SourceRange{file_, at, at + 1}, static_cast<unsigned>(c));
    return false;
  }
  return true;
}

void WorldParser::CheckStartOnMaps() {
  const Vec2 start{world_.start.x, world_.start.y};
  const SourceRange at = world_.has_start ? world_.start_at : SourceRange{file_, 0, 0};
  for (const OccupancyGrid& g : grids_) {
    int col = 0, row = 0;
    if (!g.CellOf(start, &col, &row)) {
      const Vec2 lo = g.Corner(0, 0), hi = g.Corner(g.width, g.height);
      diags_.Emit(DiagId::WorldStartOutsideMap, at, start.x, start.y, std::min(lo.x, hi.x),
                  std::max(lo.x, hi.x), std::min(lo.y, hi.y), std::max(lo.y, hi.y));
    } else if (g.At(col, row) != OccupancyGrid::kFree) {
      diags_.Emit(DiagId::WorldMapStartNotFree, at, start.x, start.y,
                  g.At(col, row) == OccupancyGrid::kOccupied ? "an occupied" : "an unknown");
    }
  }
}

World WorldParser::Run() {
  const SourceFile& f = sm_.File(file_);
  world_.source = f.Name();
  if (!IsText(f)) return std::move(world_);
  for (uint32_t line = 1; line <= f.LineCount() && !gave_up_; ++line) {
    Tokenize(f.LineText(line), f.LineStart(line));
    if (!tokens_.empty()) ++elements_, ParseLine();
  }
  tokens_.clear();
  if (elements_ == 0) {
    diags_.Emit(DiagId::WorldEmpty, SourceRange{file_, 0, 0});
    return std::move(world_);
  }
  CutDoors();
  if (!start_line_) diags_.Emit(DiagId::WorldNoStart, SourceRange{file_, 0, 0});
  CheckStartOnMaps();
  return std::move(world_);
}

}  // namespace

Vec2 Target::PositionAt(double t) const {
  if (path.empty() || speed <= 0) return position;
  std::vector<Vec2> pts{position};
  pts.insert(pts.end(), path.begin(), path.end());
  double total = 0;
  for (size_t i = 1; i < pts.size(); ++i) total += Norm(pts[i] - pts[i - 1]);
  if (total <= 0) return position;
  // Back and forth: the distance folds into [0, total].
  double s = std::fmod(speed * t, 2 * total);
  if (s > total) s = 2 * total - s;
  for (size_t i = 1; i < pts.size(); ++i) {
    const double len = Norm(pts[i] - pts[i - 1]);
    if (s <= len && len > 0) return pts[i - 1] + (s / len) * (pts[i] - pts[i - 1]);
    s -= len;
  }
  return pts.back();
}

std::optional<Rect> World::ChargerBody() const {
  if (!charger) return std::nullopt;
  const Vec2 n{std::cos(charger->h), std::sin(charger->h)};
  const Vec2 c = Vec2{charger->x, charger->y} - (charger_depth / 2) * n;
  return Rect{c, charger->h, charger_depth / 2, charger_width / 2};
}

std::vector<Segment> World::Reflectors() const {
  std::vector<Segment> out;
  if (auto body = ChargerBody()) {
    for (const Segment& e : body->Edges()) out.push_back(e);
  }
  return out;
}

std::vector<Segment> World::Obstacles() const {
  std::vector<Segment> out = walls;
  for (const Rect& b : boxes) {
    for (const Segment& e : b.Edges()) out.push_back(e);
  }
  for (const Segment& e : Reflectors()) out.push_back(e);
  return out;
}

std::string World::ObstacleName(size_t i) const {
  if (i < walls.size()) {
    const Segment& s = walls[i];
    return fmt::format("wall ({:.2f}, {:.2f})-({:.2f}, {:.2f})", s.a.x, s.a.y, s.b.x, s.b.y);
  }
  i -= walls.size();
  if (i / 4 < boxes.size()) {
    const Vec2 c = boxes[i / 4].center;
    return fmt::format("box at ({:.2f}, {:.2f})", c.x, c.y);
  }
  return "the charger";
}

std::string Target::Label() const {
  return (IsPerson() ? "person " : "target ") + name;
}

void World::Bounds(Vec2* lo, Vec2* hi) const {
  *lo = {start.x, start.y};
  *hi = *lo;
  auto grow = [&](Vec2 p) {
    lo->x = std::min(lo->x, p.x), lo->y = std::min(lo->y, p.y);
    hi->x = std::max(hi->x, p.x), hi->y = std::max(hi->y, p.y);
  };
  for (const Segment& s : Obstacles()) grow(s.a), grow(s.b);
  for (const Door& d : doors) grow(d.opening.a), grow(d.opening.b);
  for (const Target& t : targets) {
    grow(t.position);
    for (Vec2 p : t.path) grow(p);
  }
  if (charger) grow({charger->x, charger->y});
}

World ParseWorld(SourceManager& sm, FileId file, DiagnosticEngine& diags) {
  return WorldParser(sm, file, diags).Run();
}

std::optional<World> LoadMapWorld(const std::string& yaml_path, SourceManager& sm,
                                  DiagnosticEngine& diags) {
  auto grid = LoadOccupancyMap(yaml_path, sm, diags);
  if (!grid) return std::nullopt;
  World w;
  w.name = std::filesystem::path(yaml_path).stem().string();
  w.source = yaml_path;
  w.map_source = yaml_path;
  // Its diagnostics point at the YAML file, which LoadOccupancyMap added to `sm`.
  SourceRange at{};
  for (FileId f = 0; f < sm.FileCount(); ++f) {
    if (sm.File(f).Name() == yaml_path) at = {f, 0, 0};
  }
  const size_t errors = diags.ErrorCount();
  w.walls = GridWalls(*grid, diags, at);
  w.has_start = true;
  int col = 0, row = 0;
  if (!grid->CellOf({0, 0}, &col, &row)) {
    const Vec2 lo = grid->Corner(0, 0), hi = grid->Corner(grid->width, grid->height);
    diags.Emit(DiagId::WorldStartOutsideMap, at, 0, 0, std::min(lo.x, hi.x), std::max(lo.x, hi.x),
               std::min(lo.y, hi.y), std::max(lo.y, hi.y));
  } else if (grid->At(col, row) != OccupancyGrid::kFree) {
    diags.Emit(DiagId::WorldMapStartNotFree, at, 0, 0,
               grid->At(col, row) == OccupancyGrid::kOccupied ? "an occupied" : "an unknown");
  }
  // A map with its walls cut short, or the start off its free cells, is refused.
  if (diags.ErrorCount() > errors) return std::nullopt;
  return w;
}

std::span<const WorldElementSpec> WorldElements() {
  return kWorldElements;
}

std::vector<std::string_view> BundledWorldNames() {
  std::vector<std::string_view> names;
  for (const auto& [name, text] : kBundledWorlds) names.push_back(name);
  std::sort(names.begin(), names.end());
  return names;
}

std::optional<std::string_view> BundledWorldText(std::string_view name) {
  for (const auto& [n, text] : kBundledWorlds) {
    if (n == name) return text;
  }
  return std::nullopt;
}

std::optional<World> LoadWorld(std::string_view name_or_file, SourceManager& sm,
                               DiagnosticEngine& diags) {
  if (auto text = BundledWorldText(name_or_file)) {
    const FileId id = sm.Add(std::string(name_or_file) + ".world", std::string(*text));
    const size_t errors = diags.ErrorCount();
    World w = ParseWorld(sm, id, diags);
    if (diags.ErrorCount() > errors) return std::nullopt;
    w.source = "bundled";
    if (w.name.empty()) w.name = std::string(name_or_file);
    return w;
  }
  const bool looks_like_path = name_or_file.find_first_of("/.") != std::string_view::npos;
  if (!looks_like_path) {
    std::string list;
    for (std::string_view n : BundledWorldNames())
      list += (list.empty() ? "" : ", ") + std::string(n);
    diags.Emit(DiagId::WorldUnknown, SourceRange{}, name_or_file, list);
    return std::nullopt;
  }
  if (name_or_file.size() > 5 && name_or_file.substr(name_or_file.size() - 5) == ".yaml") {
    return LoadMapWorld(std::string(name_or_file), sm, diags);
  }
  Result<std::string> text = ReadFile(std::string(name_or_file));
  if (!text) {
    diags.Emit(DiagId::WorldFileMissing, SourceRange{}, name_or_file, text.error());
    return std::nullopt;
  }
  const FileId id = sm.Add(std::string(name_or_file), std::move(*text));
  const size_t errors = diags.ErrorCount();
  World w = ParseWorld(sm, id, diags);
  // An error (a line that does not parse, a limit, a map that did not load,
  // an empty or binary file, a start off the map) refuses the world whole:
  // a world with some of its walls missing is never run.
  if (diags.ErrorCount() > errors) return std::nullopt;
  if (w.name.empty()) w.name = std::string(name_or_file);
  return w;
}

}  // namespace ilmr::sim
