// Go to definition, find references and rename (skills across files,
// variables and skill parameters within their file), document symbols,
// folding ranges and semantic tokens.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <functional>
#include <set>

#include "frontend/lexer.h"
#include "frontend/parser.h"
#include "tools/lsp/semantic_legend.h"
#include "tools/lsp/server.h"
#include "tools/lsp/uri.h"

namespace ilmr::lsp {
namespace {

bool IsSkill(OccKind k) {
  return k == OccKind::SkillCall || k == OccKind::SkillDef;
}
bool IsVariable(OccKind k) {
  return k == OccKind::VarDef || k == OccKind::VarRead;
}
bool IsParam(OccKind k) {
  return k == OccKind::ParamDef || k == OccKind::ParamRead;
}

// Same symbol: same name and family (a parameter only within its skill).
bool SameSymbol(const Occurrence& a, const Occurrence& b) {
  if (a.name != b.name) return false;
  if (IsSkill(a.kind)) return IsSkill(b.kind);
  if (IsVariable(a.kind)) return IsVariable(b.kind);
  if (IsParam(a.kind)) return IsParam(b.kind) && a.skill_def == b.skill_def;
  return false;
}

// Calls of and headers named `name` in a parsed (unchecked) file: ranges.
void SkillMentions(const Level& level, const std::string& name, std::vector<SourceRange>& out) {
  for (const Block& b : level.blocks) {
    for (const Stmt& s : b.stmts) {
      if (s.kind == StmtKind::Command && s.callee == name) out.push_back(s.callee_range);
      if (s.kind == StmtKind::Assign && s.expr && s.expr->kind == ExprKind::Name &&
          s.expr->name == name) {
        out.push_back(s.expr->range);
      }
      if (s.body) SkillMentions(*s.body, name, out);
    }
  }
}

constexpr int kSymbolNamespace = 3, kSymbolFunction = 12, kSymbolVariable = 13, kSymbolEvent = 24,
              kSymbolOperator = 25, kSymbolStruct = 23;

}  // namespace

Json Server::Definition(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  const Occurrence* o = a.At(OffsetOf(d, params.at("position")));
  if (!o) return nullptr;
  if (IsSkill(o->kind) || o->kind == OccKind::Unknown) {
    int k = a.skills.Find(o->name);
    if (k < 0) return nullptr;
    return Location(d, a, a.skills.At(k).name_range);
  }
  if (IsVariable(o->kind)) {
    const Occurrence* def = a.FirstDef(o->name);
    return def ? Location(d, a, def->range) : Json(nullptr);
  }
  if (IsParam(o->kind)) {
    for (const Occurrence& x : a.occurrences) {
      if (x.kind == OccKind::ParamDef && SameSymbol(x, *o)) return Location(d, a, x.range);
    }
  }
  return nullptr;
}

// Every place of the symbol at the position, as {uri: [ranges]}.
static Json Mentions(Server& server, Workspace& ws, const Analysis& a, const OpenDocument& d,
                     const Occurrence& o, bool include_decl,
                     const std::function<Json(const Document&, uint32_t, uint32_t)>& range) {
  Json out = Json::object();
  auto push = [&](const std::string& uri, Json r) {
    if (!out.contains(uri)) out[uri] = Json::array();
    out[uri].push_back(std::move(r));
  };
  if (!IsSkill(o.kind)) {
    for (const Occurrence& x : a.occurrences) {
      if (!SameSymbol(x, o)) continue;
      if (!include_decl && (x.kind == OccKind::ParamDef)) continue;
      push(d.doc.Uri(), range(d.doc, x.range.begin, x.range.end));
    }
    return out;
  }
  // Skills: every open document and every library file not open.
  std::set<std::string> done;
  for (auto& [uri, od] : ws.Documents()) {
    Analysis* oa = ws.Analyzed(uri);
    done.insert(Workspace::DocPath(uri));
    for (const Occurrence& x : oa->occurrences) {
      if (x.name != o.name || !(IsSkill(x.kind) || x.kind == OccKind::Unknown)) continue;
      if (!include_decl && x.kind == OccKind::SkillDef) continue;
      push(uri, range(od.doc, x.range.begin, x.range.end));
    }
  }
  for (FileId f : a.library_files) {
    const std::string& path = a.sm.File(f).Name();
    if (done.count(path)) continue;
    SourceManager sm;
    DiagnosticEngine diags;
    FileId id = sm.Add(path, std::string(a.sm.File(f).Text()));
    Ast ast = Parse(sm, id, diags);
    std::vector<SourceRange> ranges;
    SkillMentions(ast.main, o.name, ranges);
    for (const SkillDef& def : ast.skills) {
      if (include_decl && def.name == o.name) ranges.push_back(def.name_range);
      SkillMentions(def.body, o.name, ranges);
    }
    if (ranges.empty()) continue;
    Document doc(PathToUri(path), std::string(sm.File(id).Text()), 0);
    for (SourceRange r : ranges) push(doc.Uri(), range(doc, r.begin, r.end));
  }
  (void)server;
  return out;
}

Json Server::References(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  const Occurrence* o = a.At(OffsetOf(d, params.at("position")));
  if (!o || !(IsSkill(o->kind) || IsVariable(o->kind) || IsParam(o->kind))) return Json::array();
  bool decl = params.value("context", Json::object()).value("includeDeclaration", true);
  Occurrence key = *o;
  Json by_uri = Mentions(
      *this, ws_, a, d, key, decl,
      [this](const Document& doc, uint32_t b, uint32_t e) { return RangeJson(doc, b, e); });
  Json out = Json::array();
  for (auto& [uri, ranges] : by_uri.items()) {
    for (auto& r : ranges) out.push_back({{"uri", uri}, {"range", r}});
  }
  return out;
}

Json Server::PrepareRename(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  const Occurrence* o = a.At(OffsetOf(d, params.at("position")));
  if (!o || !(IsSkill(o->kind) || IsVariable(o->kind) || IsParam(o->kind))) {
    throw RpcError{kRequestFailed, "only variables, skill parameters and skills can be renamed"};
  }
  return {{"range", RangeJson(d.doc, o->range.begin, o->range.end)},
          {"placeholder", a.Text(o->range)}};
}

Json Server::Rename(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  const Occurrence* o = a.At(OffsetOf(d, params.at("position")));
  std::string name = params.at("newName");
  bool valid = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
               std::all_of(name.begin(), name.end(), [](char c) {
                 return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
               });
  if (!valid) throw RpcError{kInvalidParams, fmt::format("`{}` is not an ILMR name", name)};
  if (KeywordKind(name) != TokenKind::Identifier || FindCommand(name)) {
    throw RpcError{kInvalidParams, fmt::format("`{}` is a reserved word or a command", name)};
  }
  if (!o || !(IsSkill(o->kind) || IsVariable(o->kind) || IsParam(o->kind))) {
    throw RpcError{kRequestFailed, "only variables, skill parameters and skills can be renamed"};
  }
  Occurrence key = *o;
  Json by_uri = Mentions(
      *this, ws_, a, d, key, true,
      [this](const Document& doc, uint32_t b, uint32_t e) { return RangeJson(doc, b, e); });
  Json changes = Json::object();
  for (auto& [uri, ranges] : by_uri.items()) {
    changes[uri] = Json::array();
    for (auto& r : ranges) changes[uri].push_back({{"range", r}, {"newText", name}});
  }
  return {{"changes", changes}};
}

namespace {

struct SymbolBuilder {
  const Server* server;
  const Analysis& a;
  const Document& doc;
  std::function<Json(uint32_t, uint32_t)> range;

  Json Symbol(const std::string& name, int kind, SourceRange whole, SourceRange sel,
              const std::string& detail, Json children) {
    if (!sel.Valid()) sel = whole;
    Json s = {{"name", name.empty() ? "?" : name},
              {"kind", kind},
              {"range", range(whole.begin, std::max(whole.end, sel.end))},
              {"selectionRange", range(sel.begin, sel.end)}};
    if (!detail.empty()) s["detail"] = detail;
    if (!children.empty()) s["children"] = std::move(children);
    return s;
  }

  Json Level(const struct Level& level, bool name_blocks) {
    Json out = Json::array();
    int n = 0;
    for (const Block& b : level.blocks) {
      Json kids = Json::array();
      for (const Stmt& s : b.stmts) Statement(s, kids);
      ++n;
      if (!name_blocks) {
        for (auto& k : kids) out.push_back(std::move(k));
        continue;
      }
      if (b.stmts.empty()) continue;
      uint32_t line = doc.At(b.range.begin, PositionEncoding::Utf8).line + 1;
      out.push_back(Symbol(fmt::format("block {}", n), kSymbolNamespace, b.range,
                           b.stmts.front().range, fmt::format("line {}", line), std::move(kids)));
    }
    return out;
  }

  void Statement(const Stmt& s, Json& out) {
    switch (s.kind) {
      case StmtKind::If:
      case StmtKind::While:
      case StmtKind::Check: {
        std::string head(
            a.Text(s.expr ? SourceRange::Join(s.opener_range, s.expr->range) : s.opener_range));
        if (s.kind == StmtKind::If) head += ")";
        if (s.kind == StmtKind::While) head += ")";
        int kind = s.kind == StmtKind::If      ? kSymbolEvent
                   : s.kind == StmtKind::While ? kSymbolOperator
                                               : kSymbolStruct;
        if (!s.binding.empty()) head = s.binding + " = " + head;
        Json kids = s.body ? Level(*s.body, s.body->blocks.size() > 1) : Json::array();
        out.push_back(Symbol(head, kind, s.range, s.opener_range, "", std::move(kids)));
        break;
      }
      case StmtKind::Command:
      case StmtKind::Assign:
        if (!s.binding.empty()) {
          out.push_back(Symbol(s.binding, kSymbolVariable, s.range, s.binding_range,
                               std::string(a.Text(s.range)), Json::array()));
        }
        break;
      default:
        break;
    }
  }
};

}  // namespace

Json Server::DocumentSymbols(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  SymbolBuilder b{this, a, d.doc, [&](uint32_t x, uint32_t y) { return RangeJson(d.doc, x, y); }};
  Json out = b.Level(a.ast.main, true);
  for (const SkillDef& def : a.ast.skills) {
    std::string header(a.Text(def.name_range));
    if (!def.params.empty()) {
      header += "(";
      for (size_t i = 0; i < def.params.size(); ++i) header += (i ? ", " : "") + def.params[i].name;
      header += ")";
    }
    std::string name(a.Text(def.name_range));
    out.push_back(b.Symbol(name.empty() ? def.name : name, kSymbolFunction, def.range,
                           def.name_range, "skill " + header,
                           b.Level(def.body, def.body.blocks.size() > 1)));
  }
  if (hierarchical_symbols_) return out;
  // Flat SymbolInformation for clients without hierarchy support.
  Json flat = Json::array();
  std::function<void(const Json&, const std::string&)> walk = [&](const Json& list,
                                                                  const std::string& container) {
    for (const Json& s : list) {
      Json info = {{"name", s["name"]},
                   {"kind", s["kind"]},
                   {"location", {{"uri", d.doc.Uri()}, {"range", s["range"]}}}};
      if (!container.empty()) info["containerName"] = container;
      flat.push_back(info);
      if (s.contains("children")) walk(s["children"], s["name"]);
    }
  };
  walk(out, "");
  return flat;
}

Json Server::FoldingRanges(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  Json out = Json::array();
  auto line = [&](uint32_t off) { return d.doc.At(off, enc_).line; };
  auto fold = [&](uint32_t from, uint32_t to, const char* kind) {
    if (to <= from) return;
    Json f = {{"startLine", from}, {"endLine", to}};
    if (kind) f["kind"] = kind;
    out.push_back(f);
  };
  std::function<void(const Level&)> level = [&](const Level& l) {
    for (const Block& b : l.blocks) {
      for (const Stmt& s : b.stmts) {
        if (!s.body) continue;
        uint32_t end = s.closer_range.Valid() ? line(s.closer_range.begin) : line(s.range.end);
        fold(line(s.range.begin), end, nullptr);
        level(*s.body);
      }
    }
  };
  level(a.ast.main);
  for (const SkillDef& def : a.ast.skills) {
    uint32_t end = def.range.end > 0 ? def.range.end - 1 : 0;
    fold(line(def.name_range.begin), line(std::max(end, def.name_range.end)), nullptr);
    level(def.body);
  }
  // Runs of two or more comment lines.
  uint32_t run = 0;
  for (uint32_t i = 0; i <= d.doc.LineCount(); ++i) {
    std::string_view t = i < d.doc.LineCount() ? d.doc.Line(i) : std::string_view();
    size_t b = t.find_first_not_of(" \t");
    bool comment = b != std::string_view::npos && t.substr(b, 2) == "//";
    if (comment) {
      ++run;
      continue;
    }
    if (run >= 2) fold(i - run, i - 1, "comment");
    run = 0;
  }
  return out;
}

Json Server::SemanticTokens(const Json& params) {
  OpenDocument& d = Doc(params);
  Analysis& a = Analyzed(d);
  struct Tok {
    uint32_t begin, end;
    TokenType type;
    int mods;
  };
  std::vector<Tok> toks;
  for (const Occurrence& o : a.occurrences) {
    TokenType t = TokenType::Variable;
    int mods = 0;
    switch (o.kind) {
      case OccKind::Command:
        t = TokenType::Function, mods = 1 << kDefaultLibraryBit;
        break;
      case OccKind::SkillCall:
        t = TokenType::Method;
        break;
      case OccKind::SkillDef:
        t = TokenType::Method, mods = 1 << kDeclarationBit;
        break;
      case OccKind::Unknown:
      case OccKind::Value:
        continue;
      case OccKind::VarDef:
        mods = 1 << kDeclarationBit;
        break;
      case OccKind::VarRead:
        break;
      case OccKind::ParamDef:
        t = TokenType::Parameter, mods = 1 << kDeclarationBit;
        break;
      case OccKind::ParamRead:
        t = TokenType::Parameter;
        break;
      case OccKind::Keyword:
        t = TokenType::EnumMember;
        break;
      case OccKind::Key:
        t = TokenType::Property;
        break;
      case OccKind::Sensor:
      case OccKind::Object:
        t = TokenType::Type;
        break;
      case OccKind::Identifier:
        t = TokenType::Macro, mods = 1 << kReadonlyBit;
        break;
      case OccKind::Name:
        t = TokenType::String;
        break;
    }
    toks.push_back({o.range.begin, o.range.end, t, mods});
  }
  DiagnosticEngine scratch;
  for (const Token& tk : Lex(a.sm, a.file, scratch)) {
    TokenType t;
    switch (tk.kind) {
      case TokenKind::Number:
        t = TokenType::Number;
        break;
      case TokenKind::Identifier:
        // `highest` and the statement words the catalog owns (break, stop…)
        // are covered by occurrences; a bare identifier left is unresolved.
        if (tk.text.size() == 7 && (tk.text == "highest" || tk.text == "HIGHEST")) {
          t = TokenType::Keyword;
          break;
        }
        continue;
      default:
        if (KeywordKind(tk.text) != TokenKind::Identifier && tk.kind == KeywordKind(tk.text)) {
          t = TokenType::Keyword;
          break;
        }
        continue;
    }
    toks.push_back({tk.range.begin, tk.range.end, t, 0});
  }
  std::string_view text = d.doc.Text();
  for (uint32_t i = 0; i < d.doc.LineCount(); ++i) {
    std::string_view l = d.doc.Line(i);
    size_t c = l.find("//");
    if (c == std::string_view::npos) continue;
    // Not inside break(...)'s raw text: only when no `(` is open before it.
    size_t opens = std::count(l.begin(), l.begin() + static_cast<long>(c), '(');
    size_t closes = std::count(l.begin(), l.begin() + static_cast<long>(c), ')');
    if (opens > closes) continue;
    uint32_t b = d.doc.LineStart(i) + static_cast<uint32_t>(c);
    toks.push_back(
        {b, d.doc.LineStart(i) + static_cast<uint32_t>(l.size()), TokenType::Comment, 0});
  }
  std::sort(toks.begin(), toks.end(), [](const Tok& x, const Tok& y) { return x.begin < y.begin; });
  Json data = Json::array();
  uint32_t prev_line = 0, prev_char = 0, last_end = 0;
  for (const Tok& t : toks) {
    if (t.begin < last_end || t.end <= t.begin) continue;
    Position b = d.doc.At(t.begin, enc_);
    Position e = d.doc.At(t.end, enc_);
    if (e.line != b.line) continue;
    uint32_t dl = b.line - prev_line;
    uint32_t dc = dl == 0 ? b.character - prev_char : b.character;
    data.push_back(dl);
    data.push_back(dc);
    data.push_back(e.character - b.character);
    data.push_back(static_cast<int>(t.type));
    data.push_back(t.mods);
    prev_line = b.line;
    prev_char = b.character;
    last_end = t.end;
  }
  (void)text;
  return {{"data", data}};
}

}  // namespace ilmr::lsp
