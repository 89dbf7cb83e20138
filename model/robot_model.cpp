// The ROBO.INI parser (seed Figure 39): text to RobotModel. It never fails:
// every problem is a warning naming the file and line and saying what was
// assumed, and whatever could not be read keeps its built-in default. Lines
// are split into tokens (comments `//`, `;`, `#` cut; `=` and `,` separate
// like spaces); a `[TAG]` switches section, and rows are read greedily by
// their section's shape, so the one-row-per-line form and the seed's
// flattened one-line form both parse. The tables, canonical form and
// loading live in robot_model_tables.cpp.
#include "model/robot_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>

#include "grammar/ascii.h"
#include "grammar/limits.h"

namespace ilmr {
namespace {

struct Token {
  std::string_view text;
  uint32_t begin = 0;  // file offset
};

enum class Section : uint8_t {
  None,
  Robot,
  Devices,
  Objects,
  Colors,
  Identifiers,
  Parameters,
  Unknown
};

struct SectionRow {
  std::string_view tag;  // lowercase, without brackets
  Section section;
  DeviceKind device_kind;  // kind of a device row without a kind column
};

// Every section tag. [SENSORS] and [ACTUATORS] are Figure 31's names for the
// two halves of [SENSORSANDACTUATORS]; their rows default to that kind.
constexpr SectionRow kSections[] = {
    {"robot", Section::Robot, DeviceKind::Any},
    {"sensorsandactuators", Section::Devices, DeviceKind::Any},
    {"sensors", Section::Devices, DeviceKind::Sensor},
    {"actuators", Section::Devices, DeviceKind::Actuator},
    {"objects", Section::Objects, DeviceKind::Any},
    {"colors", Section::Colors, DeviceKind::Any},
    {"identifiers", Section::Identifiers, DeviceKind::Any},
    {"parameters", Section::Parameters, DeviceKind::Any},
};

// The largest device id or count a row may give; beyond is surely garbage.
constexpr double kMaxDeviceInt = 1e6;

bool IsSeparator(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f' || c == '=' || c == ',';
}

// Cuts the comment off a line: `//`, `;` or `#` to the end.
std::string_view StripComment(std::string_view line) {
  for (size_t i = 0; i < line.size(); ++i) {
    if (line[i] == ';' || line[i] == '#') return line.substr(0, i);
    if (line[i] == '/' && i + 1 < line.size() && line[i + 1] == '/') return line.substr(0, i);
  }
  return line;
}

std::vector<Token> Tokenize(std::string_view line, uint32_t base) {
  std::vector<Token> out;
  line = StripComment(line);
  size_t i = 0;
  while (i < line.size()) {
    if (IsSeparator(line[i])) {
      ++i;
      continue;
    }
    size_t start = i;
    while (i < line.size() && !IsSeparator(line[i])) ++i;
    out.push_back({line.substr(start, i - start), base + static_cast<uint32_t>(start)});
  }
  return out;
}

// name = letter {letter | digit | "_"}
bool IsName(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// A whole token read as a real number (an optional `+` allowed). Non-finite
// spellings (`nan`, `inf`) are numbers here; callers decide what they mean.
std::optional<double> ToNumber(std::string_view s) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  double v = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

bool IsFiniteNumber(std::string_view s) {
  auto v = ToNumber(s);
  return v && std::isfinite(*v);
}

bool IsTag(std::string_view s) {
  return !s.empty() && s[0] == '[';
}

std::optional<DeviceKind> ToDeviceKind(std::string_view s) {
  for (auto k : {DeviceKind::Sensor, DeviceKind::Actuator, DeviceKind::Service}) {
    if (AsciiLower(s) == DeviceKindName(k)) return k;
  }
  return std::nullopt;
}

class Parser {
 public:
  Parser(const SourceManager& sm, FileId file, DiagnosticEngine& diags)
      : file_(sm.File(file)), id_(file), diags_(diags) {}
  RobotModel Run();

 private:
  void ParseLine(uint32_t line);
  // Each returns the number of tokens it used, or nullopt when the rest of
  // the line was given up on (already reported).
  std::optional<size_t> ParseRow(std::span<const Token> t, bool flattened);
  std::optional<size_t> ParseDevice(std::span<const Token> t, bool flattened);
  // A bad row: in a flattened line only its first `n` tokens are skipped
  // (the rows after it are still read); otherwise the rest of the line.
  std::optional<size_t> Skip(std::span<const Token> t, size_t n, bool flattened);
  std::optional<size_t> ParseObject(std::span<const Token> t, bool flattened);
  std::optional<size_t> ParsePair(std::span<const Token> t);
  void EnterSection(const Token& t);
  void SetRobotKey(const Token& key, const Token& value);
  void SetParameter(const Token& name, const Token& value);
  void SetKnown(const ParameterSpec& spec, const Token& name, const Token& value);
  void SetOptional(const OptionalParameterSpec& spec, const Token& name, const Token& value);
  void SetNamedNumber(std::map<std::string, double>& map, const Token& name, const Token& value);
  void AddDevice(DeviceSpec d, const Token& name);
  double DeviceNumber(const Token& t, double assumed);
  int DeviceInt(const Token& t, std::string_view what, double lo, int assumed);
  void CheckOrder(const ParameterSpec& min, const ParameterSpec& max);
  void CheckDefaultSpeed();
  // A row that cannot be read; `syntax` (all but an unknown [ROBOT] key,
  // which M-07 makes a warning) rejects the file.
  void BadRest(std::span<const Token> t, bool syntax = true);
  void SyntaxError(SourceRange r);
  RobotModel Rejected();
  SourceRange Range(const Token& t) const {
    return {id_, t.begin, t.begin + static_cast<uint32_t>(t.text.size())};
  }
  SourceRange LineRange(std::span<const Token> t) const;
  // Where the first of these known parameters was set, else the file start.
  SourceRange SetAt(std::string_view a, std::string_view b) const;
  // Counts a warning; false once the file has given too many.
  bool Budget();
  template <typename... Args>
  void Warn(DiagId id, SourceRange r, const Args&... args) {
    if (Budget()) diags_.Emit(id, r, args...);
  }

  const SourceFile& file_;
  FileId id_;
  DiagnosticEngine& diags_;
  RobotModel m_;
  Section section_ = Section::None;
  std::string section_name_ = "no section";
  DeviceKind device_kind_ = DeviceKind::Any;
  bool ended_ = false;
  bool gave_up_ = false;
  size_t warnings_ = 0;
  bool has_name_ = false;
  // Syntax errors (ModelBadLine) and where the first was: they reject the
  // file whole (BAD-INPUTS M-03).
  size_t syntax_errors_ = 0;
  SourceRange first_syntax_error_;
  // Where each known parameter was set, for the checks between parameters.
  std::map<std::string_view, SourceRange> set_at_;
};

bool Parser::Budget() {
  if (gave_up_) return false;
  if (++warnings_ <= limits::kMaxModelWarnings) return true;
  gave_up_ = true;
  diags_.Emit(DiagId::ModelTooManyWarnings, SourceRange{id_, 0, 0}, limits::kMaxModelWarnings);
  return false;
}

SourceRange Parser::LineRange(std::span<const Token> t) const {
  if (t.empty()) return {id_, 0, 0};
  return SourceRange::Join(Range(t.front()), Range(t.back()));
}

SourceRange Parser::SetAt(std::string_view a, std::string_view b) const {
  for (auto name : {a, b}) {
    auto it = set_at_.find(name);
    if (it != set_at_.end()) return it->second;
  }
  return {id_, 0, 0};
}

std::optional<size_t> Parser::Skip(std::span<const Token> t, size_t n, bool flattened) {
  if (!flattened) {
    BadRest(t);
    return std::nullopt;
  }
  BadRest(t.first(n));
  return n;
}

void Parser::BadRest(std::span<const Token> t, bool syntax) {
  SourceRange r = LineRange(t);
  std::string_view text = file_.Text().substr(r.begin, r.end - r.begin);
  if (syntax) SyntaxError(r);
  Warn(DiagId::ModelBadLine, r, text, section_name_);
}

void Parser::SyntaxError(SourceRange r) {
  if (syntax_errors_++ == 0) first_syntax_error_ = r;
}

// A file with a syntax error, or one that gave too many problems, is not
// used at all: the conservative defaults, with one warning at the first
// bad line that says so.
RobotModel Parser::Rejected() {
  const SourceRange at = syntax_errors_ > 0 ? first_syntax_error_ : SourceRange{id_, 0, 0};
  const std::string why = syntax_errors_ > 0
                              ? "a syntax error"
                              : fmt::format("more than {} problems", limits::kMaxModelWarnings);
  diags_.Emit(DiagId::ModelFileRejected, at, file_.Name(), why, file_.Position(at.begin).line,
              limits::kDegradedMaxSpeed);
  RobotModel m = ConservativeRobotModel();
  m.source = file_.Name() + " (rejected; built-in defaults, degraded)";
  return m;
}

RobotModel Parser::Run() {
  m_.source = file_.Name();
  for (uint32_t line = 1; line <= file_.LineCount() && !ended_ && !gave_up_; ++line)
    ParseLine(line);
  if (!has_name_) {
    // A file without [ROBOT] is named after its file: `ROBO.INI` is `robo`.
    std::string stem = AsciiLower(file_.Name());
    stem = stem.substr(stem.find_last_of('/') + 1);
    stem = stem.substr(0, stem.find('.'));
    for (char& c : stem) {
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    }
    if (IsName(stem)) m_.name = stem;
  }
  CheckDefaultSpeed();
  for (auto [lo, hi] :
       {std::pair{"body_roll_min", "body_roll_max"}, std::pair{"body_pitch_min", "body_pitch_max"},
        std::pair{"clearance_min", "clearance_max"}}) {
    CheckOrder(*FindKnownParameter(lo), *FindKnownParameter(hi));
  }
  if (!ended_ && !gave_up_) {
    // At the last line's end, not past its newline.
    auto end = static_cast<uint32_t>(file_.Text().size());
    if (end > 0 && file_.Text().back() == '\n') --end;
    Warn(DiagId::ModelMissingEnd, SourceRange{id_, end, end});
  }
  if (syntax_errors_ > 0 || gave_up_) return Rejected();
  return std::move(m_);
}

void Parser::ParseLine(uint32_t line) {
  std::vector<Token> tokens = Tokenize(file_.LineText(line), file_.LineStart(line));
  std::span<const Token> rest(tokens);
  // A line that opens with a tag and goes on is the seed's flattened form.
  bool flattened = false;
  while (!rest.empty() && !ended_ && !gave_up_) {
    if (IsTag(rest[0].text)) {
      EnterSection(rest[0]);
      rest = rest.subspan(1);
      flattened = true;
      continue;
    }
    if (section_ == Section::Unknown) {
      rest = rest.subspan(1);
      continue;
    }
    auto used = ParseRow(rest, flattened);
    if (!used) return;
    rest = rest.subspan(*used);
  }
}

void Parser::EnterSection(const Token& t) {
  std::string_view text = t.text;
  if (text.size() < 2 || text.back() != ']') {
    SyntaxError(Range(t));
    Warn(DiagId::ModelBadLine, Range(t), text, section_name_);
    section_ = Section::Unknown;
    return;
  }
  std::string tag = AsciiLower(text.substr(1, text.size() - 2));
  if (tag == "end") {
    ended_ = true;
    return;
  }
  section_name_ = tag;
  for (char& c : section_name_) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const auto& row : kSections) {
    if (row.tag == tag) {
      section_ = row.section;
      device_kind_ = row.device_kind;
      return;
    }
  }
  section_ = Section::Unknown;
  Warn(DiagId::ModelUnknownSection, Range(t), text.substr(1, text.size() - 2));
}

std::optional<size_t> Parser::ParseRow(std::span<const Token> t, bool flattened) {
  if (section_ == Section::None || !IsName(t[0].text)) return Skip(t, 1, flattened);
  switch (section_) {
    case Section::Devices:
      return ParseDevice(t, flattened);
    case Section::Objects:
      return ParseObject(t, flattened);
    default:
      return ParsePair(t);
  }
}

// device_row = name id min max [count] [kind]
std::optional<size_t> Parser::ParseDevice(std::span<const Token> t, bool flattened) {
  size_t n = std::min<size_t>(t.size(), 4);
  for (size_t i = 1; i < n; ++i) {
    // A word where a number belongs means the row is short.
    if (IsName(t[i].text) && !ToNumber(t[i].text)) n = i;
  }
  if (n < 4) return Skip(t, n, flattened);
  DeviceSpec d;
  d.name = AsciiLower(t[0].text);
  d.kind = device_kind_;
  int next_id = 0;
  for (const auto& dev : m_.devices) next_id = std::max(next_id, dev.id + 1);
  d.id = DeviceInt(t[1], d.name + " id", 0, next_id);
  d.min = DeviceNumber(t[2], 0);
  d.max = DeviceNumber(t[3], 0);
  size_t used = 4;
  if (used < t.size() && ToNumber(t[used].text))
    d.count = DeviceInt(t[used++], d.name + " count", 1, 1);
  if (used < t.size()) {
    if (auto k = ToDeviceKind(t[used].text)) {
      d.kind = *k;
      ++used;
    }
  }
  if (d.min > d.max) {
    Warn(DiagId::ModelDeviceRange, LineRange(t.first(4)), d.name, d.min, d.max);
    std::swap(d.min, d.max);
  }
  AddDevice(std::move(d), t[0]);
  return used;
}

double Parser::DeviceNumber(const Token& t, double assumed) {
  if (IsFiniteNumber(t.text)) return *ToNumber(t.text);
  Warn(DiagId::ModelBadNumber, Range(t), t.text, assumed);
  return assumed;
}

int Parser::DeviceInt(const Token& t, std::string_view what, double lo, int assumed) {
  if (!IsFiniteNumber(t.text)) {
    Warn(DiagId::ModelBadNumber, Range(t), t.text, assumed);
    return assumed;
  }
  double v = *ToNumber(t.text);
  if (v < lo || v > kMaxDeviceInt || v != std::floor(v)) {
    Warn(DiagId::ModelValueOutOfRange, Range(t), what, v, lo, kMaxDeviceInt, assumed);
    return assumed;
  }
  return static_cast<int>(v);
}

void Parser::AddDevice(DeviceSpec d, const Token& name) {
  for (const auto& other : m_.devices) {
    if (other.id == d.id && other.name != d.name) {
      Warn(DiagId::ModelDuplicateDeviceId, Range(name), d.id, d.name, other.name, other.name);
    }
  }
  for (auto& other : m_.devices) {
    if (other.name == d.name) {
      Warn(DiagId::ModelDuplicateName, Range(name), d.name);
      other = std::move(d);
      return;
    }
  }
  m_.devices.push_back(std::move(d));
}

// object_row = name {param}; in the flattened form a word after a number
// starts the next row (`user yellow 30 side_edge 200 30`).
std::optional<size_t> Parser::ParseObject(std::span<const Token> t, bool flattened) {
  ObjectSpec o;
  o.name = AsciiLower(t[0].text);
  size_t used = 1;
  for (; used < t.size() && !IsTag(t[used].text); ++used) {
    bool word = !ToNumber(t[used].text);
    if (flattened && word && used > 1 && ToNumber(t[used - 1].text)) break;
    o.params.push_back(AsciiLower(t[used].text));
  }
  for (auto& other : m_.objects) {
    if (other.name == o.name) {
      Warn(DiagId::ModelDuplicateName, Range(t[0]), o.name);
      other = std::move(o);
      return used;
    }
  }
  m_.objects.push_back(std::move(o));
  return used;
}

// pair_row = name value
std::optional<size_t> Parser::ParsePair(std::span<const Token> t) {
  if (t.size() < 2 || IsTag(t[1].text)) {
    BadRest(t.first(1));
    return 1;
  }
  switch (section_) {
    case Section::Robot:
      SetRobotKey(t[0], t[1]);
      break;
    case Section::Colors:
      SetNamedNumber(m_.colors, t[0], t[1]);
      break;
    case Section::Identifiers:
      SetNamedNumber(m_.identifiers, t[0], t[1]);
      break;
    default:
      SetParameter(t[0], t[1]);
      break;
  }
  return 2;
}

void Parser::SetRobotKey(const Token& key, const Token& value) {
  std::string k = AsciiLower(key.text);
  std::string v = AsciiLower(value.text);
  if (k == "name") {
    if (IsName(v)) {
      m_.name = v;
      has_name_ = true;
    } else {
      Warn(DiagId::ModelBadKeyword, Range(value), value.text, "robot name", "a name", m_.name);
    }
  } else if (k == "vehicle") {
    if (auto kind = ValueNamed<VehicleKind>(kVehicleKindNames, v)) {
      m_.vehicle = *kind;
      return;
    }
    std::string kinds;
    for (std::string_view n : kVehicleKindNames)
      kinds += fmt::format("{}`{}`", kinds.empty() ? "" : ", ", n);
    Warn(DiagId::ModelBadKeyword, Range(value), value.text, "vehicle", kinds,
         VehicleKindName(m_.vehicle));
  } else {
    Token row[] = {key, value};
    BadRest(row, /*syntax=*/false);
  }
}

void Parser::SetNamedNumber(std::map<std::string, double>& map, const Token& name,
                            const Token& value) {
  std::string n = AsciiLower(name.text);
  double v = 0;
  if (IsFiniteNumber(value.text)) {
    v = *ToNumber(value.text);
  } else {
    Warn(DiagId::ModelBadNumber, Range(value), value.text, 0);
  }
  if (map.count(n)) Warn(DiagId::ModelDuplicateName, Range(name), n);
  map[n] = v;
}

void Parser::SetParameter(const Token& name, const Token& value) {
  if (const ParameterSpec* spec = FindKnownParameter(name.text)) {
    SetKnown(*spec, name, value);
    return;
  }
  if (const OptionalParameterSpec* spec = FindOptionalParameter(name.text)) {
    SetOptional(*spec, name, value);
    return;
  }
  std::vector<std::string_view> known;
  for (const auto& p : KnownParameters()) known.push_back(p.name);
  for (const auto& p : OptionalParameters()) known.push_back(p.name);
  std::string n = AsciiLower(name.text);
  Warn(DiagId::ModelUnknownParameter, Range(name), n, DidYouMean(n, known));
  SetNamedNumber(m_.parameters, name, value);
}

void Parser::SetKnown(const ParameterSpec& spec, const Token& name, const Token& value) {
  std::string n = AsciiLower(name.text);
  if (set_at_.count(spec.name)) Warn(DiagId::ModelDuplicateName, Range(name), n);
  set_at_[spec.name] = Range(name);
  double& field = m_.*spec.field;
  auto v = ToNumber(value.text);
  if (!v) {
    Warn(DiagId::ModelBadNumber, Range(value), value.text, field);
  } else if (!std::isfinite(*v) || *v < spec.min || *v > spec.max) {
    Warn(DiagId::ModelValueOutOfRange, Range(value), n, value.text, spec.min, spec.max, field);
  } else {
    field = *v;
  }
  m_.parameters[n] = field;
}

void Parser::SetOptional(const OptionalParameterSpec& spec, const Token& name, const Token& value) {
  std::string n = AsciiLower(name.text);
  if (m_.parameters.count(n)) Warn(DiagId::ModelDuplicateName, Range(name), n);
  const std::string assumed = fmt::format("{} (derived)", spec.derived);
  auto v = ToNumber(value.text);
  if (!v) {
    Warn(DiagId::ModelBadNumber, Range(value), value.text, assumed);
  } else if (!std::isfinite(*v) || *v < spec.min || *v > spec.max) {
    Warn(DiagId::ModelValueOutOfRange, Range(value), n, value.text, spec.min, spec.max, assumed);
  } else {
    m_.parameters[n] = *v;
    return;
  }
  m_.parameters.erase(n);
}

// default_speed must not exceed max_speed; it is clamped.
void Parser::CheckDefaultSpeed() {
  if (m_.default_speed <= m_.max_speed) return;
  Warn(DiagId::ModelValueOutOfRange, SetAt("default_speed", "max_speed"), "default_speed",
       m_.default_speed, 0, m_.max_speed, m_.max_speed);
  m_.default_speed = m_.max_speed;
  if (m_.parameters.count("default_speed")) m_.parameters["default_speed"] = m_.max_speed;
}

// A min above its max: both go back to their defaults.
void Parser::CheckOrder(const ParameterSpec& min, const ParameterSpec& max) {
  double& lo = m_.*min.field;
  double& hi = m_.*max.field;
  if (lo <= hi) return;
  const RobotModel defaults;
  Warn(DiagId::ModelValueOutOfRange, SetAt(min.name, max.name), min.name, lo, min.min, hi,
       defaults.*min.field);
  lo = defaults.*min.field;
  hi = defaults.*max.field;
  for (const auto* spec : {&min, &max}) {
    for (auto key : {spec->name, spec->alias}) {
      auto it = m_.parameters.find(std::string(key));
      if (it != m_.parameters.end()) it->second = m_.*spec->field;
    }
  }
}

}  // namespace

RobotModel ParseRobotModel(const SourceManager& sm, FileId file, DiagnosticEngine& diags) {
  return Parser(sm, file, diags).Run();
}

}  // namespace ilmr
