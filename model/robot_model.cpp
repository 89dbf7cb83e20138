// The ROBO.INI parser (seed Figure 39): text to RobotModel. It fails closed:
// every problem is a diagnostic naming the file and line and saying what was
// assumed; a bad value takes its key's OnBad rule from the key table (its
// conservative value, degrading the model, or refusal). Lines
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
#include <set>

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

// How a [PARAMETERS] entry was bad (BAD-INPUTS M-04, M-07).
enum class Bad : uint8_t { OutOfRange, NotANumber, Misspelt };

// A bad key, said once the file is read (its assumed value depends on the
// rest of the file: a range end collapses onto its partner).
struct PendingKey {
  const ParameterSpec* spec;
  SourceRange at;
  Bad how;
  std::string written;  // the value as written, or the misspelt key
};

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
  void SetKey(const ParameterSpec& spec, const Token& name, const Token& value);
  void Misspelt(const Token& name, const std::vector<const ParameterSpec*>& meant);
  void MarkBad(const ParameterSpec& spec, SourceRange at, Bad how, std::string written);
  void SetNamedNumber(std::map<std::string, double>& map, const Token& name, const Token& value,
                      bool refuse_bad);
  void AddDevice(DeviceSpec d, const Token& name);
  std::optional<double> DeviceNumber(const Token& t);
  int DeviceInt(const Token& t, std::string_view what, double lo, int assumed);
  // After the last line: each bad key takes its OnBad rule, contradictions
  // collapse, a degraded model's speed is capped; then the bad keys are said.
  void Resolve();
  void CheckOrder(const ParameterSpec& min, const ParameterSpec& max);
  void CheckDefaultSpeed();
  void SayPending(const PendingKey& p);
  std::string Assumed(const ParameterSpec& spec) const;
  void SyncParameter(const ParameterSpec& spec);
  // A row that cannot be read; `syntax` (all but an unknown [ROBOT] key,
  // which M-07 makes a degradation) rejects the file.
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
    if (Budget()) local_.Emit(id, r, args...);
  }
  // A warning that degrades the model, recorded as one of its reasons.
  template <typename... Args>
  void Degrade(DiagId id, SourceRange r, std::string_view key, const Args&... args) {
    if (Budget()) Reason(local_.Emit(id, r, args...), key);
  }
  // The model is refused: `what` was seen, and no value of `key` is safe.
  void Refuse(SourceRange r, std::string_view what, std::string_view key);
  void Reason(const Diagnostic& d, std::string_view key);

  const SourceFile& file_;
  FileId id_;
  DiagnosticEngine& diags_;
  // This file's diagnostics, put in line order at the end (the bad keys are
  // said after the last line) and then moved to diags_.
  DiagnosticEngine local_;
  RobotModel m_;
  Section section_ = Section::None;
  std::string section_name_ = "no section";
  DeviceKind device_kind_ = DeviceKind::Any;
  bool ended_ = false;
  bool gave_up_ = false;
  size_t warnings_ = 0;
  bool has_name_ = false;
  bool refused_ = false;
  // Syntax errors (ModelBadLine) and where the first was: they reject the
  // file whole (BAD-INPUTS M-03).
  size_t syntax_errors_ = 0;
  SourceRange first_syntax_error_;
  // Where each known parameter was set, for the checks between parameters.
  std::map<std::string_view, SourceRange> set_at_;
  std::vector<PendingKey> pending_;
  std::set<const ParameterSpec*> bad_;
};

bool Parser::Budget() {
  if (gave_up_) return false;
  if (++warnings_ <= limits::kMaxModelWarnings) return true;
  gave_up_ = true;
  return false;
}

void Parser::Reason(const Diagnostic& d, std::string_view key) {
  const LineCol at = file_.Position(d.range.begin);
  m_.reasons.push_back({d.range.Valid() ? at.line : 0, d.range.Valid() ? at.col : 0,
                        std::string(key), d.message, d.id});
}

void Parser::Refuse(SourceRange r, std::string_view what, std::string_view key) {
  refused_ = true;
  if (Budget()) local_.Emit(DiagId::ModelRefused, r, what, key);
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
  if (syntax) {
    SyntaxError(r);
    Warn(DiagId::ModelBadLine, r, text, section_name_);
  } else {
    Degrade(DiagId::ModelBadLine, r, t.empty() ? "" : AsciiLower(t[0].text), text, section_name_);
  }
}

void Parser::SyntaxError(SourceRange r) {
  if (syntax_errors_++ == 0) first_syntax_error_ = r;
}

// A file with a syntax error, or one that gave too many problems, is not
// used at all: the conservative defaults, with one warning at the first
// bad line that says so.
RobotModel Parser::Rejected() {
  if (gave_up_)
    diags_.Emit(DiagId::ModelTooManyWarnings, SourceRange{id_, 0, 0}, limits::kMaxModelWarnings);
  const SourceRange at = syntax_errors_ > 0 ? first_syntax_error_ : SourceRange{id_, 0, 0};
  const std::string why = syntax_errors_ > 0
                              ? "a syntax error"
                              : fmt::format("more than {} problems", limits::kMaxModelWarnings);
  const uint32_t line = file_.Position(at.begin).line;
  const Diagnostic& d = diags_.Emit(DiagId::ModelFileRejected, at, file_.Name(), why, line,
                                    limits::kDegradedMaxSpeed);
  RobotModel m = ConservativeRobotModel();
  m.source = file_.Name() + " (rejected; built-in defaults, degraded)";
  m.reasons.push_back({line, file_.Position(at.begin).col, "", d.message, d.id});
  m.refused = refused_;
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
  if (!ended_ && !gave_up_) {
    // At the last line's end, not past its newline: a truncated file.
    auto end = static_cast<uint32_t>(file_.Text().size());
    if (end > 0 && file_.Text().back() == '\n') --end;
    Degrade(DiagId::ModelMissingEnd, SourceRange{id_, end, end}, "");
  }
  Resolve();
  local_.SortByOffset();
  std::stable_sort(m_.reasons.begin(), m_.reasons.end(), [](const auto& a, const auto& b) {
    return std::pair(a.line, a.col) < std::pair(b.line, b.col);
  });
  diags_.Absorb(std::move(local_));
  if (syntax_errors_ > 0 || gave_up_) return Rejected();
  m_.degraded = !m_.reasons.empty();
  m_.refused = refused_;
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
  // A misspelt [PARAMETERS] would leave every key at moro's value.
  Degrade(DiagId::ModelUnknownSection, Range(t), tag, text.substr(1, text.size() - 2));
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
// A bad min or max collapses onto the other end (a range of one point);
// min above max refuses the model (M-10: no range is safe to assume).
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
  const std::optional<double> lo = DeviceNumber(t[2]), hi = DeviceNumber(t[3]);
  d.min = lo.value_or(hi.value_or(0));
  d.max = hi.value_or(lo.value_or(0));
  for (size_t i : {2, 3}) {
    if ((i == 2 ? lo : hi).has_value()) continue;
    Degrade(
        DiagId::ModelBadNumber, Range(t[i]), d.name, t[i].text,
        fmt::format("{} (a range of one point); the model is degraded", i == 2 ? d.min : d.max));
  }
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
    refused_ = true;
    Warn(DiagId::ModelDeviceRange, LineRange(t.first(4)), d.name, d.min, d.max);
  }
  AddDevice(std::move(d), t[0]);
  return used;
}

std::optional<double> Parser::DeviceNumber(const Token& t) {
  if (IsFiniteNumber(t.text)) return *ToNumber(t.text);
  return std::nullopt;
}

int Parser::DeviceInt(const Token& t, std::string_view what, double lo, int assumed) {
  const std::string key(what.substr(0, what.find(' ')));
  const std::string as = fmt::format("{}; the model is degraded", assumed);
  if (!IsFiniteNumber(t.text)) {
    Degrade(DiagId::ModelBadNumber, Range(t), key, t.text, as);
    return assumed;
  }
  double v = *ToNumber(t.text);
  if (v < lo || v > kMaxDeviceInt || v != std::floor(v)) {
    Degrade(DiagId::ModelValueOutOfRange, Range(t), key, what, v, lo, kMaxDeviceInt, as);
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
      SetNamedNumber(m_.colors, t[0], t[1], /*refuse_bad=*/true);
      break;
    case Section::Identifiers:
      SetNamedNumber(m_.identifiers, t[0], t[1], /*refuse_bad=*/true);
      break;
    default:
      SetParameter(t[0], t[1]);
      break;
  }
  return 2;
}

// The [ROBOT] keys. A bad or misspelt `vehicle` refuses the model (the
// kinematics cannot be guessed); another unknown key degrades it.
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
    Refuse(Range(value),
           fmt::format("`{}` is not a valid vehicle; expected one of {}", value.text, kinds),
           "vehicle");
  } else if (!DidYouMean(k, {"vehicle"}).empty()) {
    Refuse(Range(key), fmt::format("unknown [ROBOT] key `{}`, most likely `vehicle`", k),
           "vehicle");
  } else {
    Token row[] = {key, value};
    BadRest(row, /*syntax=*/false);
  }
}

// Colours and identifiers are values tasks pass to commands (`on` is 1):
// none is safe to assume, so a bad one refuses the model. An unknown
// parameter's bad value is 0 and degrades it.
void Parser::SetNamedNumber(std::map<std::string, double>& map, const Token& name,
                            const Token& value, bool refuse_bad) {
  std::string n = AsciiLower(name.text);
  double v = 0;
  if (IsFiniteNumber(value.text)) {
    v = *ToNumber(value.text);
  } else if (refuse_bad) {
    Refuse(Range(value), fmt::format("`{}` is not a number", value.text), n);
  } else {
    Degrade(DiagId::ModelBadNumber, Range(value), n, value.text, "0; the model is degraded");
  }
  if (map.count(n)) Warn(DiagId::ModelDuplicateName, Range(name), n);
  map[n] = v;
}

// Every key of the table nearest to `word` (edit distance, as DidYouMean
// judges "near"), or none.
std::vector<const ParameterSpec*> NearestKeys(std::string_view word) {
  size_t best = SIZE_MAX;
  std::vector<const ParameterSpec*> out;
  for (const auto& k : ModelKeys()) {
    for (std::string_view spelling : {k.name, k.alias}) {
      if (spelling.empty()) continue;
      const size_t d = EditDistance(word, spelling);
      if (d < best) out.clear(), best = d;
      if (d == best && (out.empty() || out.back() != &k)) out.push_back(&k);
    }
  }
  if (best > std::max<size_t>(1, word.size() / 3)) out.clear();
  return out;
}

void Parser::SetParameter(const Token& name, const Token& value) {
  if (const ParameterSpec* spec = FindModelKey(name.text)) {
    SetKey(*spec, name, value);
    return;
  }
  std::vector<const ParameterSpec*> meant = NearestKeys(AsciiLower(name.text));
  if (meant.empty()) {
    std::string n = AsciiLower(name.text);
    Degrade(DiagId::ModelUnknownParameter, Range(name), n, n,
            fmt::format("; it is kept for tasks to read, but no built-in behaviour uses it; "
                        "the model is degraded (speed at most {} m/s)",
                        limits::kDegradedMaxSpeed));
  } else {
    Misspelt(name, meant);
  }
  SetNamedNumber(m_.parameters, name, value, /*refuse_bad=*/false);
}

// M-07: a misspelt key counts as the key it most likely meant, missing: that
// key's OnBad rule applies, whatever the file gives it elsewhere.
void Parser::Misspelt(const Token& name, const std::vector<const ParameterSpec*>& meant) {
  for (const ParameterSpec* spec : meant)
    MarkBad(*spec, Range(name), Bad::Misspelt, AsciiLower(name.text));
}

void Parser::SetKey(const ParameterSpec& spec, const Token& name, const Token& value) {
  std::string n = AsciiLower(name.text);
  if (set_at_.count(spec.name)) Warn(DiagId::ModelDuplicateName, Range(name), n);
  set_at_[spec.name] = Range(name);
  auto v = ToNumber(value.text);
  if (!v) {
    MarkBad(spec, Range(value), Bad::NotANumber, std::string(value.text));
  } else if (!std::isfinite(*v) || *v < spec.min || *v > spec.max) {
    MarkBad(spec, Range(value), Bad::OutOfRange, std::string(value.text));
  } else {
    if (spec.field != nullptr) m_.*spec.field = *v;
    m_.parameters[n] = *v;
  }
}

void Parser::MarkBad(const ParameterSpec& spec, SourceRange at, Bad how, std::string written) {
  if (spec.on_bad == OnBad::Refuse) {
    std::string what;
    switch (how) {
      case Bad::OutOfRange:
        what = fmt::format("parameter `{}` = {} is outside {}…{}", spec.name, written, spec.min,
                           spec.max);
        break;
      case Bad::NotANumber:
        what = fmt::format("`{}` is not a number", written);
        break;
      case Bad::Misspelt:
        what = fmt::format("unknown parameter `{}`, most likely `{}`", written, spec.name);
        break;
    }
    Refuse(at, what, spec.name);
    return;
  }
  if (!Budget()) return;
  pending_.push_back({&spec, at, how, std::move(written)});
  bad_.insert(&spec);
}

void Parser::SyncParameter(const ParameterSpec& spec) {
  if (spec.field == nullptr) return;
  for (auto key : {spec.name, spec.alias}) {
    auto it = m_.parameters.find(std::string(key));
    if (it != m_.parameters.end()) it->second = m_.*spec.field;
  }
  if (bad_.count(&spec)) m_.parameters[std::string(spec.name)] = m_.*spec.field;
}

void Parser::Resolve() {
  for (const ParameterSpec* spec : bad_) {
    if (spec->on_bad == OnBad::Derived) {
      m_.parameters.erase(std::string(spec->name));
      continue;
    }
    const ParameterSpec* pair = spec->pair.empty() ? nullptr : FindModelKey(spec->pair);
    const bool collapse = pair != nullptr && !bad_.count(pair);
    m_.*spec->field = collapse ? m_.*pair->field : spec->conservative;
  }
  for (auto [lo, hi] :
       {std::pair{"body_roll_min", "body_roll_max"}, std::pair{"body_pitch_min", "body_pitch_max"},
        std::pair{"clearance_min", "clearance_max"}}) {
    CheckOrder(*FindKnownParameter(lo), *FindKnownParameter(hi));
  }
  CheckDefaultSpeed();
  const bool degraded = !pending_.empty() || !m_.reasons.empty();
  if (degraded) {
    const ParameterSpec& max_speed = *FindKnownParameter("max_speed");
    m_.max_speed = std::min(m_.max_speed, max_speed.conservative);
    m_.default_speed = std::min(m_.default_speed, m_.max_speed);
  }
  for (const auto& k : KnownParameters()) SyncParameter(k);
  for (const PendingKey& p : pending_) SayPending(p);
}

// What a bad key became, for its warning.
std::string Parser::Assumed(const ParameterSpec& spec) const {
  if (spec.on_bad == OnBad::Derived)
    return fmt::format("{} (derived); the model is degraded", spec.derived);
  const double v = m_.*spec.field;
  const ParameterSpec* pair = spec.pair.empty() ? nullptr : FindModelKey(spec.pair);
  if (pair != nullptr && !bad_.count(pair))
    return fmt::format("{} (`{}`'s value: a range of one point); the model is degraded", v,
                       pair->name);
  return fmt::format("{}, the conservative value; the model is degraded", v);
}

void Parser::SayPending(const PendingKey& p) {
  const ParameterSpec& spec = *p.spec;
  const std::string as = Assumed(spec);
  const Diagnostic* d = nullptr;
  switch (p.how) {
    case Bad::OutOfRange:
      d = &local_.Emit(DiagId::ModelValueOutOfRange, p.at, spec.name, p.written, spec.min, spec.max,
                       as);
      break;
    case Bad::NotANumber:
      d = &local_.Emit(DiagId::ModelBadNumber, p.at, p.written, as);
      break;
    case Bad::Misspelt:
      d = &local_.Emit(DiagId::ModelUnknownParameter, p.at, p.written,
                       fmt::format("; did you mean `{}`? it counts as a missing `{}`: assuming {}",
                                   spec.name, spec.name, as));
      break;
  }
  Reason(*d, spec.name);
}

// default_speed above max_speed contradicts it: the conservative
// default_speed (at most max_speed), and the model is degraded.
void Parser::CheckDefaultSpeed() {
  if (m_.default_speed <= m_.max_speed) return;
  const ParameterSpec& spec = *FindKnownParameter("default_speed");
  // A bad max_speed or default_speed is said already; the cap lowers it.
  if (bad_.count(&spec) || bad_.count(FindKnownParameter("max_speed"))) return;
  const double was = m_.default_speed;
  m_.default_speed = std::min(spec.conservative, m_.max_speed);
  Degrade(DiagId::ModelValueOutOfRange, SetAt("default_speed", "max_speed"), "default_speed",
          "default_speed", was, 0, m_.max_speed,
          fmt::format("{}, the conservative value; the model is degraded", m_.default_speed));
}

// A min above its max contradicts it: both ends become the one of the two
// nearer the key's conservative value (a range of one point), degraded.
void Parser::CheckOrder(const ParameterSpec& min, const ParameterSpec& max) {
  double& lo = m_.*min.field;
  double& hi = m_.*max.field;
  if (lo <= hi) return;
  const double c = min.conservative;
  const double point = std::fabs(lo - c) <= std::fabs(hi - c) ? lo : hi;
  const double was_lo = lo, was_hi = hi;
  lo = hi = point;
  Degrade(DiagId::ModelValueOutOfRange, SetAt(min.name, max.name), min.name, min.name, was_lo,
          min.min, was_hi,
          fmt::format("{} for both `{}` and `{}` (a range of one point); the model is degraded",
                      point, min.name, max.name));
}

}  // namespace

RobotModel ParseRobotModel(const SourceManager& sm, FileId file, DiagnosticEngine& diags) {
  return Parser(sm, file, diags).Run();
}

}  // namespace ilmr
