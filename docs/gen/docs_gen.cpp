// The generated sections of the docs: the command reference expanded from
// the command catalog, the robot-model parameter table expanded from
// KnownParameters(), the markers that delimit them in a markdown file, and a
// small line diff for `ilmr-docs --check`.
#include "docs/gen/docs_gen.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <vector>

#include "grammar/command_catalog.h"
#include "grammar/fields.h"
#include "hal/robot_model.h"

namespace ilmr::docs {
namespace {

constexpr std::array kCategories = {CommandCategory::Define, CommandCategory::Movement,
                                    CommandCategory::Action, CommandCategory::Control};

constexpr GeneratedSection kSections[] = {
    {"commands", "the command reference of docs/LANGUAGE.md (from the command catalog)",
     &CommandReference},
    {"parameters", "the [PARAMETERS] table of docs/ROBOT_MODEL.md (from the robot model)",
     &ParameterReference},
    {"fields", "the variable fields table of docs/LANGUAGE.md (from grammar/fields.def)",
     &FieldReference},
};

// A markdown table cell: `|` escaped, never empty.
std::string Cell(std::string_view s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out.empty() ? "—" : out;
}

// Which robot-model parameters bound a value.
std::string_view RangeText(RangeKind r) {
  switch (r) {
    case RangeKind::None:
      return "";
    case RangeKind::Speed:
      return "±`max_speed`";
    case RangeKind::Curvature:
      return "±`max_curvature`";
    case RangeKind::HeadingDeg:
      return "−180…180";
    case RangeKind::BodyRoll:
      return "`body_roll_min`…`body_roll_max`";
    case RangeKind::BodyPitch:
      return "`body_pitch_min`…`body_pitch_max`";
    case RangeKind::Clearance:
      return "`clearance_min`…`clearance_max`";
    case RangeKind::ActuatorValue:
      return "the actuator's min…max ([SENSORSANDACTUATORS])";
    case RangeKind::Positive:
      return "> 0";
    case RangeKind::NonNegative:
      return "≥ 0";
  }
  return "";
}

std::string ParamName(const ParamSpec& p) {
  std::string out =
      p.key.empty() ? fmt::format("`{}`", p.name) : fmt::format("`{}=` {}", p.key, p.name);
  if (p.repeat) out += " (repeats)";
  return out;
}

std::string DefaultText(const ParamSpec& p) {
  if (!p.optional) return "required";
  return p.default_.empty() ? "optional" : fmt::format("optional: {}", p.default_);
}

std::string FormText(const FormSpec& f, std::string_view name) {
  std::string syntax = f.syntax.empty() ? std::string(name) : std::string(f.syntax);
  std::string out = fmt::format("- `{}`\n", syntax);
  if (f.params.empty()) return out;
  out += "\n  | parameter | accepts | unit | range | default | meaning |\n";
  out += "  |---|---|---|---|---|---|\n";
  for (const auto& p : f.params) {
    out +=
        fmt::format("  | {} | {} | {} | {} | {} | {} |\n", Cell(ParamName(p)), Cell(AcceptText(p)),
                    Cell(p.unit), Cell(RangeText(p.range)), Cell(DefaultText(p)), Cell(p.help));
  }
  return out + "\n";
}

std::string Traits(const CommandSpec& c) {
  std::vector<std::string_view> t;
  t.push_back(c.movement ? "takes the movement lock (one at a time, FIFO)"
                         : "runs beside other commands");
  if (c.blocks_cursor) t.push_back("holds its block's cursor until it ends");
  if (c.statement) t.push_back("a block statement the parser handles itself");
  if (c.parens_optional) t.push_back("may be written without parentheses");
  return fmt::format("*{}* — {}", CategoryName(c.category), fmt::join(t, "; "));
}

std::string Sentence(std::string_view s) {
  std::string out(s);
  if (!out.empty()) out[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(out[0])));
  return out + ".";
}

// The catalog's examples are one string, `a(1), b(2)`: one code span each.
std::string Examples(std::string_view s) {
  std::vector<std::string> parts;
  int depth = 0;
  size_t start = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '(') ++depth;
    if (s[i] == ')') --depth;
    if (depth == 0 && s.substr(i, 2) == ", ") {
      parts.push_back(fmt::format("`{}`", s.substr(start, i - start)));
      start = i + 2;
    }
  }
  parts.push_back(fmt::format("`{}`", s.substr(start)));
  return fmt::format("{}", fmt::join(parts, ", "));
}

std::string CommandText(const CommandSpec& c) {
  std::string out = fmt::format("#### {}\n\n{}\n\n{}\n\n", c.name, Traits(c), Sentence(c.help));
  for (const auto& f : c.forms) out += FormText(f, c.name);
  if (out.back() != '\n' || out[out.size() - 2] != '\n') out += "\n";
  out += c.writes.empty()
             ? "Writes no variable fields.\n\n"
             : fmt::format("Writes, when bound (`v = {}(…)`): {}.\n\n", c.name, c.writes);
  return out + fmt::format("Example: {}\n\n", Examples(c.example));
}

std::string Summary() {
  std::string out = "| category | commands |\n|---|---|\n";
  for (auto cat : kCategories) {
    std::vector<std::string> names;
    for (const auto& c : Catalog()) {
      if (c.category == cat) names.push_back(fmt::format("[{0}](#{0})", c.name));
    }
    out += fmt::format("| {} | {} |\n", CategoryName(cat), fmt::join(names, ", "));
  }
  return out + "\n";
}

std::vector<std::string_view> SplitLines(std::string_view s) {
  std::vector<std::string_view> out;
  while (!s.empty()) {
    size_t nl = s.find('\n');
    out.push_back(s.substr(0, nl));
    if (nl == std::string_view::npos) break;
    s.remove_prefix(nl + 1);
  }
  return out;
}

// The offset of the line that is exactly `marker`, searching from `from`;
// npos when there is none.
size_t FindMarkerLine(std::string_view text, std::string_view marker, size_t from = 0) {
  for (size_t pos = text.find(marker, from); pos != std::string_view::npos;
       pos = text.find(marker, pos + 1)) {
    bool at_start = pos == 0 || text[pos - 1] == '\n';
    size_t end = pos + marker.size();
    bool at_end = end == text.size() || text[end] == '\n' || text[end] == '\r';
    if (at_start && at_end) return pos;
  }
  return std::string_view::npos;
}

struct Bounds {
  size_t body_begin;  // first byte after the begin marker's line
  size_t body_end;    // first byte of the end marker's line
};

Result<Bounds> FindBounds(std::string_view text, std::string_view name) {
  std::string begin = BeginMarker(name), end = EndMarker(name);
  size_t b = FindMarkerLine(text, begin);
  if (b == std::string_view::npos) return Error{fmt::format("no `{}` line", begin)};
  if (FindMarkerLine(text, begin, b + 1) != std::string_view::npos) {
    return Error{fmt::format("`{}` appears twice", begin)};
  }
  size_t e = FindMarkerLine(text, end, b);
  if (e == std::string_view::npos) return Error{fmt::format("no `{}` line after `{}`", end, begin)};
  size_t body = text.find('\n', b);
  return Bounds{body == std::string_view::npos ? text.size() : body + 1, e};
}

}  // namespace

std::span<const GeneratedSection> Sections() {
  return kSections;
}

const GeneratedSection* FindSection(std::string_view name) {
  for (const auto& s : kSections) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::string CommandReference() {
  std::string out =
      "<!-- Generated by `ilmr-docs --write docs/LANGUAGE.md` from "
      "grammar/command_catalog.cpp; edit the catalog, not this section. -->\n\n";
  out += Summary();
  for (auto cat : kCategories) {
    out += fmt::format("### {}\n\n", CategoryTitle(cat));
    for (const auto& c : Catalog()) {
      if (c.category == cat) out += CommandText(c);
    }
  }
  while (out.size() > 1 && out[out.size() - 2] == '\n') out.pop_back();
  return out;
}

std::string ParameterReference() {
  const RobotModel defaults;
  std::string out =
      "<!-- Generated by `ilmr-docs --write docs/ROBOT_MODEL.md` from "
      "hal/robot_model_tables.cpp; edit the table, not this section. -->\n\n";
  out += "| parameter | unit | default (moro) | valid range | meaning |\n|---|---|---|---|---|\n";
  for (const auto& p : KnownParameters()) {
    std::string name = fmt::format("`{}`", p.name);
    if (!p.alias.empty()) name += fmt::format(" (or `{}`)", p.alias);
    out += fmt::format("| {} | {} | {} | {}…{} | {} |\n", name, Cell(p.unit), defaults.*p.field,
                       p.min, p.max, Cell(p.help));
  }
  for (const auto& p : OptionalParameters()) {
    out += fmt::format("| `{}` | {} | {} | {}…{} | {} |\n", p.name, Cell(p.unit), Cell(p.derived),
                       p.min, p.max, Cell(p.help));
  }
  return out;
}

std::string FieldReference() {
  std::string out =
      "<!-- Generated by `ilmr-docs --write docs/LANGUAGE.md` from "
      "grammar/fields.def; edit the table, not this section. -->\n\n";
  out += "| field | unit | meaning |\n|---|---|---|\n";
  for (const FieldInfo& f : kFieldTable) {
    out +=
        fmt::format("| `{}` | {} | {} |\n", f.name, f.unit.empty() ? "—" : f.unit, Cell(f.meaning));
  }
  return out;
}

std::string BeginMarker(std::string_view name) {
  return fmt::format("<!-- BEGIN GENERATED: {} -->", name);
}
std::string EndMarker(std::string_view name) {
  return fmt::format("<!-- END GENERATED: {} -->", name);
}

Result<std::string> ExtractSection(std::string_view text, std::string_view name) {
  auto b = FindBounds(text, name);
  if (!b) return Error{b.error()};
  return std::string(text.substr(b->body_begin, b->body_end - b->body_begin));
}

Result<std::string> ReplaceSection(std::string_view text, std::string_view name,
                                   std::string_view body) {
  auto b = FindBounds(text, name);
  if (!b) return Error{b.error()};
  std::string out(text.substr(0, b->body_begin));
  out += body;
  if (!body.empty() && body.back() != '\n') out += '\n';
  out += text.substr(b->body_end);
  return out;
}

std::vector<std::string_view> SectionsIn(std::string_view text) {
  std::vector<std::string_view> out;
  for (const auto& s : kSections) {
    if (FindMarkerLine(text, BeginMarker(s.name)) != std::string_view::npos) out.push_back(s.name);
  }
  return out;
}

std::string DiffLines(std::string_view have, std::string_view want, size_t first_line) {
  constexpr size_t kMaxShown = 12;
  auto a = SplitLines(have), b = SplitLines(want);
  size_t pre = 0;
  while (pre < a.size() && pre < b.size() && a[pre] == b[pre]) ++pre;
  if (pre == a.size() && pre == b.size()) return {};
  size_t suf = 0;
  while (suf < a.size() - pre && suf < b.size() - pre &&
         a[a.size() - 1 - suf] == b[b.size() - 1 - suf]) {
    ++suf;
  }
  std::string out = fmt::format("@@ line {} @@\n", first_line + pre);
  auto show = [&](const std::vector<std::string_view>& lines, char sign) {
    size_t end = lines.size() - suf;
    for (size_t i = pre; i < end && i < pre + kMaxShown; ++i) {
      out += fmt::format("{}{}\n", sign, lines[i]);
    }
    if (end > pre + kMaxShown)
      out += fmt::format("{} … {} more lines\n", sign, end - pre - kMaxShown);
  };
  show(a, '-');
  show(b, '+');
  return out;
}

}  // namespace ilmr::docs
