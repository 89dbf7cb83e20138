// Hover, completion and signature help. The words offered come from the
// command catalog (commands, forms, parameter words), the robot model
// (sensors, objects, identifiers), the skill table and the check result
// (variables); hover texts from catalog_text.h.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <set>

#include "frontend/lexer.h"
#include "frontend/parser.h"
#include "grammar/ascii.h"
#include "tools/lsp/catalog_text.h"
#include "tools/lsp/server.h"

namespace ilmr::lsp {
namespace {

// LSP CompletionItemKind values.
enum CompletionKind : int {
  kText = 1,
  kFunction = 3,
  kField = 5,
  kVariable = 6,
  kModule = 9,
  kProperty = 10,
  kKeyword = 14,
  kSnippet = 15,
  kEnumMember = 20,
  kConstant = 21,
};

bool IsWordChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

std::string_view TrimView(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// What the text before the cursor on its line says about what may follow.
struct CursorContext {
  bool in_comment = false;
  bool in_call = false;
  std::string callee;             // lowercase, when in_call
  int arg_index = 0;              // 0-based argument under the cursor
  std::string key;                // `d` when the current argument is `d=…`
  std::vector<std::string> args;  // the arguments before the current one, trimmed, lowercase
  std::string prefix;             // the word being typed
  bool after_dot = false;         // `door.` — a field
  bool statement_start = false;   // nothing but the word on the line
  bool after_assign = false;      // `v = ` then the word
};

CursorContext ContextOf(std::string_view before) {
  CursorContext c;
  size_t comment = before.find("//");
  if (comment != std::string_view::npos) {
    c.in_comment = true;
    return c;
  }
  size_t p = before.size();
  while (p > 0 && IsWordChar(before[p - 1])) --p;
  c.prefix = AsciiLower(before.substr(p));
  c.after_dot = p > 0 && before[p - 1] == '.';
  std::vector<size_t> opens;
  for (size_t i = 0; i < p; ++i) {
    if (before[i] == '(') opens.push_back(i);
    if (before[i] == ')' && !opens.empty()) opens.pop_back();
  }
  std::string_view head = TrimView(before.substr(0, p));
  if (opens.empty()) {
    c.statement_start = head.empty();
    c.after_assign = !head.empty() && head.back() == '=' &&
                     (head.size() < 2 || std::string_view("=<>!").find(head[head.size() - 2]) ==
                                             std::string_view::npos);
    return c;
  }
  size_t open = opens.back();
  size_t e = open;
  while (e > 0 && std::isspace(static_cast<unsigned char>(before[e - 1]))) --e;
  size_t b = e;
  while (b > 0 && IsWordChar(before[b - 1])) --b;
  c.in_call = true;
  c.callee = AsciiLower(before.substr(b, e - b));
  std::string_view inside = before.substr(open + 1);
  int depth = 0;
  size_t start = 0;
  for (size_t i = 0; i < inside.size(); ++i) {
    if (inside[i] == '(') ++depth;
    if (inside[i] == ')') --depth;
    if (inside[i] == ',' && depth == 0) {
      c.args.push_back(AsciiLower(TrimView(inside.substr(start, i - start))));
      start = i + 1;
    }
  }
  c.arg_index = static_cast<int>(c.args.size());
  std::string_view current = inside.substr(start);
  size_t eq = current.find('=');
  if (eq != std::string_view::npos && (eq + 1 >= current.size() || current[eq + 1] != '=')) {
    c.key = AsciiLower(TrimView(current.substr(0, eq)));
  }
  return c;
}

// The comment lines just above line `line` (1-based) of `text`, without `//`.
std::string DocComment(const SourceFile& f, uint32_t line) {
  std::vector<std::string> lines;
  for (uint32_t l = line; l-- > 1;) {
    std::string_view t = TrimView(f.LineText(l));
    if (t.substr(0, 2) != "//") break;
    lines.emplace_back(TrimView(t.substr(2)));
  }
  std::string out;
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) out += (out.empty() ? "" : " ") + *it;
  return out;
}

std::string SkillHeader(const SkillDef& def, const SourceManager& sm) {
  std::string out(sm.Text(def.name_range));
  if (out.empty()) out = def.name;
  if (!def.params.empty()) {
    out += "(";
    for (size_t i = 0; i < def.params.size(); ++i) out += (i ? ", " : "") + def.params[i].name;
    out += ")";
  }
  return out + ":";
}

// The parameter of a command argument the checker matched, or nullptr.
const ParamSpec* ArgParam(const Stmt& s, int arg, const FormSpec** form) {
  if (s.target != CallTarget::Command || s.form < 0 || arg < 0) return nullptr;
  const CommandSpec& spec = Spec(s.command);
  const FormSpec& f = spec.forms[static_cast<size_t>(s.form)];
  int p = s.args[static_cast<size_t>(arg)].param;
  if (p < 0 || static_cast<size_t>(p) >= f.params.size()) return nullptr;
  *form = &f;
  return &f.params[static_cast<size_t>(p)];
}

// A form's parameters as the signature shows them: `d=angle`, `left|right`, `[w]`.
std::string ParamLabel(const ParamSpec& p) {
  std::string s = p.key.empty() ? "" : std::string(p.key) + "=";
  s += p.accept == kAcceptKeyword && !p.choices.empty() ? std::string(p.choices)
                                                        : std::string(p.name);
  if (p.repeat) s += "…";
  return p.optional ? "[" + s + "]" : s;
}

}  // namespace

Json Server::Hover(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  uint32_t at = OffsetOf(d, params.at("position"));
  const RobotModel* model = a.model ? &*a.model : nullptr;
  const Occurrence* o = a.At(at);
  std::string md;
  SourceRange range;
  if (o) {
    range = o->range;
    switch (o->kind) {
      case OccKind::Command:
        if (auto id = FindCommand(o->name)) md = CommandHover(Spec(*id), model);
        break;
      case OccKind::SkillCall:
      case OccKind::SkillDef: {
        int k = a.skills.Find(o->name);
        if (k < 0) break;
        const SkillDef& def = a.skills.At(k);
        const SourceFile& f = a.sm.File(def.name_range.file);
        uint32_t line = f.Position(def.name_range.begin).line;
        md = fmt::format("**skill** `{}`\n\ndefined in `{}` line {}{}\n", SkillHeader(def, a.sm),
                         f.Name(), line, a.skills.FromLibrary(k) ? " (skill library)" : "");
        std::string doc = DocComment(f, line);
        if (!doc.empty()) md += "\n" + doc + "\n";
        break;
      }
      case OccKind::VarDef:
      case OccKind::VarRead: {
        const Occurrence* def = a.FirstDef(o->name);
        md = fmt::format("**variable** `{}`", o->name);
        if (!def || !def->stmt) {
          md += "\n\nnot bound in this file";
          break;
        }
        uint32_t line = d.doc.At(def->range.begin, enc_).line + 1;
        const Stmt& s = *def->stmt;
        if (s.kind == StmtKind::Command && s.target == CallTarget::Command) {
          const CommandSpec& spec = Spec(s.command);
          md += fmt::format("\n\nbound at line {} by `{}`: `{}`", line, spec.name, a.Text(s.range));
          if (!spec.writes.empty()) md += fmt::format("\n\nfields: {}", spec.writes);
        } else if (s.kind == StmtKind::Command && s.target == CallTarget::Skill) {
          md += fmt::format("\n\nbound at line {} by skill `{}`", line, s.callee);
        } else if (s.kind == StmtKind::While) {
          md += fmt::format("\n\nbound at line {} by `while`: status 1 when the loop ends", line);
        } else if (s.assign_is_skill_call) {
          md += fmt::format("\n\nbound at line {} by skill `{}`", line, s.expr ? s.expr->name : "");
        } else {
          md += fmt::format("\n\nfirst assigned at line {}: `{}`", line, a.Text(s.range));
        }
        break;
      }
      case OccKind::ParamDef:
      case OccKind::ParamRead:
        md = fmt::format("**parameter** `{}` of skill `{}`", o->name,
                         o->skill_def ? SkillHeader(*o->skill_def, a.sm) : "?");
        break;
      case OccKind::Unknown:
        break;
      default: {
        const FormSpec* form = nullptr;
        const ParamSpec* p = o->stmt ? ArgParam(*o->stmt, o->arg, &form) : nullptr;
        if (p) md = ParamHover(Spec(o->stmt->command), *form, *p, model);
        if (model && o->kind == OccKind::Sensor) {
          if (const DeviceSpec* dev = model->FindDevice(o->name)) {
            md += fmt::format("\n`{}`: {} of robot `{}`, id {}, range {}…{}", dev->name,
                              DeviceKindName(dev->kind), model->name, dev->id, dev->min, dev->max);
          }
        } else if (model && o->kind == OccKind::Identifier) {
          if (auto v = ModelConstant(*model, o->name)) {
            md += fmt::format("\n`{}` = {} on robot `{}`", o->name, *v, model->name);
          }
        }
        break;
      }
    }
  }
  if (md.empty()) {
    // A reserved word (`if`, `while`, `check`): its catalog row.
    std::string_view text = d.doc.Text();
    uint32_t b = at, e = at;
    while (b > 0 && IsWordChar(text[b - 1])) --b;
    while (e < text.size() && IsWordChar(text[e])) ++e;
    auto id = FindCommand(text.substr(b, e - b));
    if (!id) return nullptr;
    md = CommandHover(Spec(*id), model);
    range = {a.file, b, e};
  }
  return {{"contents", {{"kind", "markdown"}, {"value", md}}},
          {"range", RangeJson(d.doc, range.begin, range.end)}};
}

Json Server::Completion(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  uint32_t at = OffsetOf(d, params.at("position"));
  Position pos = d.doc.At(at, enc_);
  uint32_t line_start = d.doc.LineStart(pos.line);
  CursorContext c = ContextOf(d.doc.Text().substr(line_start, at - line_start));
  Json items = Json::array();
  std::set<std::string> seen;
  auto add = [&](const std::string& label, int kind, const std::string& detail,
                 const std::string& doc = "", const std::string& snippet = "") {
    if (!seen.insert(std::to_string(kind) + label + detail).second) return;
    Json item = {{"label", label}, {"kind", kind}, {"detail", detail}};
    if (!doc.empty()) item["documentation"] = {{"kind", "markdown"}, {"value", doc}};
    if (!snippet.empty() && snippets_) {
      item["insertText"] = snippet;
      item["insertTextFormat"] = 2;
    }
    items.push_back(std::move(item));
  };
  if (c.in_comment) return items;
  const RobotModel* model = a.model ? &*a.model : nullptr;
  const SkillDef* in_skill = a.SkillAt(at);
  auto variables = [&] {
    for (const auto& v : a.check.variables) add(v, kVariable, "variable");
    for (const Occurrence& o : a.occurrences) {
      if (o.kind == OccKind::VarDef) add(o.name, kVariable, "variable");
    }
    if (in_skill) {
      for (const auto& p : in_skill->params) add(p.name, kVariable, "skill parameter");
    }
  };
  if (c.after_dot) {
    for (auto f : VariableFields()) add(std::string(f), kField, "field of a variable");
    return items;
  }
  if (c.in_call) {
    auto id = FindCommand(c.callee);
    if (id && !Spec(*id).statement) {
      const CommandSpec& spec = Spec(*id);
      for (const FormSpec& f : spec.forms) {
        for (size_t i = 0; i < f.params.size(); ++i) {
          const ParamSpec& p = f.params[i];
          bool here = c.key.empty() ? (p.key.empty() && (i == static_cast<size_t>(c.arg_index) ||
                                                         p.optional || p.repeat))
                                    : p.key == c.key;
          if (!c.key.empty() && !here) continue;
          if (c.key.empty() && !p.key.empty()) {
            add(std::string(p.key) + "=", kProperty, fmt::format("{} ({})", p.name, p.unit),
                std::string(p.help), std::string(p.key) + "=$0");
            continue;
          }
          if (!here) continue;
          size_t s = 0;
          std::string_view ch = p.choices;
          while (!ch.empty()) {
            s = ch.find('|');
            std::string w(ch.substr(0, s));
            add(w, kEnumMember, fmt::format("{} of {}", p.name, spec.name), std::string(p.help));
            if (s == std::string_view::npos) break;
            ch.remove_prefix(s + 1);
          }
          if (model && (p.accept & kAcceptSensor)) {
            for (const DeviceSpec& dev : model->devices) {
              add(dev.name, kField, fmt::format("{} {}", DeviceKindName(dev.kind), dev.id));
            }
          }
          if (model && (p.accept & kAcceptObject)) {
            for (const ObjectSpec& obj : model->objects) add(obj.name, kModule, "object");
          }
          if (model && (p.accept & kAcceptIdentifier)) {
            for (const auto& [name, v] : model->identifiers) {
              add(name, kConstant, fmt::format("identifier = {}", v));
            }
          }
          if (p.accept & (kAcceptVariable | kAcceptNumber)) variables();
        }
      }
      return items;
    }
    // A skill call, a condition or an expression: values.
    variables();
    if (model) {
      for (const auto& [name, v] : model->identifiers) add(name, kConstant, fmt::format("= {}", v));
    }
    return items;
  }
  if (c.statement_start || c.after_assign) {
    for (const CommandSpec& spec : Catalog()) {
      if (spec.statement) continue;
      for (const FormSpec& f : spec.forms) {
        add(std::string(spec.name), kFunction, FormLabel(spec, f), CommandHover(spec, model),
            FormSnippet(spec, f));
      }
    }
    for (auto name : a.skills.Names()) {
      int k = a.skills.Find(name);
      const SkillDef& def = a.skills.At(k);
      std::string label(a.sm.Text(def.name_range));
      if (label.empty()) label = def.name;
      std::string snippet = label;
      if (!def.params.empty()) {
        snippet += "(";
        for (size_t i = 0; i < def.params.size(); ++i) {
          snippet += fmt::format("{}${{{}:{}}}", i ? ", " : "", i + 1, def.params[i].name);
        }
        snippet += ")";
      }
      add(label, kModule, "skill " + SkillHeader(def, a.sm), "", snippet);
    }
  }
  if (c.statement_start) {
    for (const auto& w : ReservedWords()) {
      if (w == "highest") continue;
      std::string snippet;
      if (w == "if") snippet = "if(${1:condition})\n\t$0\nendif";
      if (w == "while") snippet = "while(${1:condition})\n\t$0\nendwhile";
      if (w == "check") snippet = "check\n\t$0\ncheckend";
      if (w == "priority") snippet = "priority = highest";
      add(w, kKeyword, "keyword", "", snippet);
    }
    variables();
  }
  if (c.after_assign) {
    add("while", kKeyword, "keyword", "", "while(${1:condition})\n\t$0\nendwhile");
    if (TrimView(d.doc.Line(pos.line)).substr(0, 8) == "priority")
      add("highest", kKeyword, "keyword");
    variables();
  }
  return items;
}

Json Server::SignatureHelp(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  uint32_t at = OffsetOf(d, params.at("position"));
  Position pos = d.doc.At(at, enc_);
  uint32_t line_start = d.doc.LineStart(pos.line);
  CursorContext c = ContextOf(d.doc.Text().substr(line_start, at - line_start));
  if (!c.in_call || c.in_comment) return nullptr;
  const RobotModel* model = a.model ? &*a.model : nullptr;
  Json sigs = Json::array();
  int active_sig = 0, active_param = 0;
  auto id = FindCommand(c.callee);
  if (id && !Spec(*id).statement) {
    const CommandSpec& spec = Spec(*id);
    int best_score = -1;
    for (size_t fi = 0; fi < spec.forms.size(); ++fi) {
      const FormSpec& f = spec.forms[fi];
      std::string label = std::string(spec.name) + "(";
      Json ps = Json::array();
      int active = -1;
      for (size_t i = 0; i < f.params.size(); ++i) {
        const ParamSpec& p = f.params[i];
        if (i) label += ", ";
        std::string pl = ParamLabel(p);
        uint32_t b = EncodedLength(label, enc_);
        label += pl;
        ps.push_back(
            {{"label", {b, b + EncodedLength(pl, enc_)}},
             {"documentation", {{"kind", "markdown"}, {"value", ParamHover(spec, f, p, model)}}}});
        if (!c.key.empty() && p.key == c.key) active = static_cast<int>(i);
      }
      label += ")";
      // Which form the arguments typed so far fit: keys, words, counts.
      int score = 0;
      if (active < 0 && c.key.empty()) {
        size_t n = f.params.size();
        bool rep = n > 0 && f.params.back().repeat;
        size_t ai = static_cast<size_t>(c.arg_index);
        active = n == 0 ? 0 : static_cast<int>(ai < n ? ai : (rep ? n - 1 : n - 1));
        if (ai < n || rep) score += 1;
      } else if (active >= 0) {
        score += 2;
      }
      for (size_t i = 0; i < c.args.size() && i < f.params.size(); ++i) {
        if (IsChoice(f.params[i], c.args[i])) score += 2;
        if (f.params[i].accept == kAcceptKeyword && !IsChoice(f.params[i], c.args[i])) score -= 3;
      }
      // The word being typed: a prefix of one of the parameter's choices.
      size_t ai = static_cast<size_t>(c.arg_index);
      if (c.key.empty() && !c.prefix.empty() && ai < f.params.size()) {
        const ParamSpec& p = f.params[ai];
        bool prefix_of_choice = false;
        for (std::string_view ch = p.choices; !ch.empty();) {
          size_t bar = ch.find('|');
          if (ch.substr(0, bar).substr(0, c.prefix.size()) == c.prefix) prefix_of_choice = true;
          if (bar == std::string_view::npos) break;
          ch.remove_prefix(bar + 1);
        }
        if (prefix_of_choice) score += 2;
        if (p.accept == kAcceptKeyword && !prefix_of_choice) score -= 3;
      }
      if (score > best_score) {
        best_score = score;
        active_sig = static_cast<int>(fi);
        active_param = active;
      }
      sigs.push_back({{"label", label},
                      {"documentation", {{"kind", "markdown"}, {"value", std::string(spec.help)}}},
                      {"parameters", ps},
                      {"activeParameter", std::max(active, 0)}});
    }
  } else {
    int k = a.skills.Find(c.callee);
    if (k < 0) return nullptr;
    const SkillDef& def = a.skills.At(k);
    std::string label = def.name + "(";
    Json ps = Json::array();
    for (size_t i = 0; i < def.params.size(); ++i) {
      if (i) label += ", ";
      uint32_t b = EncodedLength(label, enc_);
      label += def.params[i].name;
      ps.push_back({{"label", {b, b + EncodedLength(def.params[i].name, enc_)}}});
    }
    label += ")";
    active_param =
        std::min<int>(c.arg_index, std::max<int>(0, static_cast<int>(def.params.size()) - 1));
    sigs.push_back({{"label", label},
                    {"documentation", "skill"},
                    {"parameters", ps},
                    {"activeParameter", active_param}});
  }
  if (sigs.empty()) return nullptr;
  return {{"signatures", sigs},
          {"activeSignature", active_sig},
          {"activeParameter", std::max(active_param, 0)}};
}

}  // namespace ilmr::lsp
