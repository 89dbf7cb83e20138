// Hover, snippet and word lists from the command catalog (catalog_text.h).
#include "tools/lsp/catalog_text.h"

#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "frontend/lexer.h"

namespace ilmr::lsp {
namespace {

std::vector<std::string_view> Split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  while (!s.empty()) {
    size_t i = s.find(sep);
    out.push_back(s.substr(0, i));
    if (i == std::string_view::npos) break;
    s.remove_prefix(i + 1);
  }
  return out;
}

std::string Span(double lo, double hi, std::string_view unit) {
  return fmt::format("{}…{}{}{}", lo, hi, unit.empty() ? "" : " ", unit);
}

}  // namespace

std::string RangeText(const ParamSpec& p, const RobotModel& m) {
  switch (p.range) {
    case RangeKind::None:
      return "";
    case RangeKind::Speed:
      return Span(-m.max_speed, m.max_speed, p.unit);
    case RangeKind::Curvature:
      return Span(-m.max_curvature, m.max_curvature, p.unit);
    case RangeKind::HeadingDeg:
      return Span(-180, 180, p.unit);
    case RangeKind::BodyRoll:
      return Span(m.body_roll_min, m.body_roll_max, p.unit);
    case RangeKind::BodyPitch:
      return Span(m.body_pitch_min, m.body_pitch_max, p.unit);
    case RangeKind::Clearance:
      return Span(m.clearance_min, m.clearance_max, p.unit);
    case RangeKind::ActuatorValue: {
      std::string out = "the actuator's range:";
      for (const DeviceSpec& d : m.devices) {
        if (d.IsActuator()) out += fmt::format(" {} {}…{};", d.name, d.min, d.max);
      }
      if (out.back() == ';') out.pop_back();
      return out;
    }
    case RangeKind::Positive:
      return fmt::format("> 0{}{}", p.unit.empty() ? "" : " ", p.unit);
    case RangeKind::NonNegative:
      return fmt::format("≥ 0{}{}", p.unit.empty() ? "" : " ", p.unit);
  }
  return "";
}

std::string FormLabel(const CommandSpec& spec, const FormSpec& form) {
  std::string_view s = form.syntax;
  if (s.substr(0, 4) == "v = ") s.remove_prefix(4);
  if (s.empty()) return std::string(spec.name);
  return std::string(s);
}

static std::string ParamLine(const ParamSpec& p, const RobotModel* model) {
  std::string line = fmt::format("- `{}{}{}`", p.key, p.key.empty() ? "" : "=", p.name);
  line += " — " + std::string(p.help);
  std::string accepts = AcceptText(p);
  if (!accepts.empty()) line += "; " + accepts;
  if (model) {
    std::string r = RangeText(p, *model);
    if (!r.empty()) line += fmt::format("; range on `{}`: {}", model->name, r);
  } else if (!p.unit.empty()) {
    line += fmt::format(" ({})", p.unit);
  }
  if (p.optional && !p.default_.empty()) line += fmt::format("; default: {}", p.default_);
  return line;
}

std::string CommandHover(const CommandSpec& spec, const RobotModel* model) {
  std::string out =
      fmt::format("**{}** — {} command{}\n\n{}\n", spec.name, CategoryName(spec.category),
                  spec.movement ? ", takes the movement lock" : "", spec.help);
  out += "\n```ilmr\n";
  for (const FormSpec& f : spec.forms) {
    if (!f.syntax.empty()) out += std::string(f.syntax) + "\n";
  }
  out += "```\n";
  std::set<std::string> seen;
  std::string params;
  for (const FormSpec& f : spec.forms) {
    for (const ParamSpec& p : f.params) {
      std::string line = ParamLine(p, model);
      if (seen.insert(line).second) params += line + "\n";
    }
  }
  if (!params.empty()) out += "\nParameters:\n" + params;
  if (!spec.writes.empty()) out += fmt::format("\nA bound variable gets: {}\n", spec.writes);
  if (!spec.example.empty()) out += fmt::format("\nExample: `{}`\n", spec.example);
  return out;
}

std::string ParamHover(const CommandSpec& spec, const FormSpec& form, const ParamSpec& p,
                       const RobotModel* model) {
  return fmt::format("parameter of `{}`\n\n{}\n", FormLabel(spec, form), ParamLine(p, model));
}

std::string FormSnippet(const CommandSpec& spec, const FormSpec& form) {
  std::string args;
  int n = 0;
  bool repeat_done = false;
  for (const ParamSpec& p : form.params) {
    if (p.optional && !p.repeat) continue;
    if (p.repeat) {
      // One group of a repeat (createpath's x, y) unless it may be empty.
      if (repeat_done || spec.id == CommandId::Init) continue;
    }
    if (!args.empty()) args += ", ";
    ++n;
    std::string_view name = p.name;
    if (!p.key.empty()) args += std::string(p.key) + "=";
    if (p.accept == kAcceptKeyword && !p.choices.empty()) {
      std::string choices;
      for (auto c : Split(p.choices, '|')) choices += (choices.empty() ? "" : ",") + std::string(c);
      args += fmt::format("${{{}|{}|}}", n, choices);
    } else {
      args += fmt::format("${{{}:{}}}", n, name);
    }
    if (p.repeat && &p != &form.params.back()) continue;
    if (p.repeat) repeat_done = true;
  }
  if (args.empty() && spec.parens_optional) return std::string(spec.name);
  return fmt::format("{}({})", spec.name, args);
}

std::vector<std::string> ReservedWords() {
  std::vector<std::string> out;
#define TOKEN(name, spelling)
#define KEYWORD(name, word) out.emplace_back(word);
#include "frontend/tokens.def"
  out.emplace_back("highest");
  return out;
}

std::vector<std::string> ParameterWords() {
  std::set<std::string> words;
  for (const CommandSpec& c : Catalog()) {
    for (const FormSpec& f : c.forms) {
      for (const ParamSpec& p : f.params) {
        for (auto w : Split(p.choices, '|')) {
          if (!w.empty()) words.emplace(w);
        }
      }
    }
  }
  return {words.begin(), words.end()};
}

std::vector<std::string> CommandNames() {
  std::vector<std::string> out;
  for (const CommandSpec& c : Catalog()) {
    if (!c.statement) out.emplace_back(c.name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace ilmr::lsp
