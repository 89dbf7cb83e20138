// The language server in process (tools/lsp/server.h): each request on
// small tasks, and the drift checks of the editor support against the
// tables — the TextMate grammar is what ilmr-tmgrammar generates, and its
// word lists are the catalog's.
#include "tools/lsp/server.h"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "grammar/command_catalog.h"
#include "grammar/result.h"
#include "tests/common/temp_dir.h"
#include "tools/lsp/catalog_text.h"
#include "tools/lsp/semantic_legend.h"
#include "tools/lsp/textmate.h"
#include "tools/lsp/uri.h"

namespace ilmr::lsp {
namespace {

// The test process's workspace folder, removed at exit: the task document
// lives there, and so do the files a test puts beside it.
const test::TempDir& Workspace() {
  static const test::TempDir dir("ilmr-lsp-unit");
  return dir;
}
// The URI of the task document every test opens.
const std::string& TaskUri() {
  static const std::string uri = PathToUri(Workspace().File("task.ilmr"));
  return uri;
}

struct Harness {
  std::vector<Json> out;
  Server server{[this](const Json& j) { out.push_back(j); }, DefaultSettings()};
  int64_t next_id = 100;

  static Settings DefaultSettings() {
    Settings s;
    s.data_dir = ILMR_DATA_DIR;
    return s;
  }

  explicit Harness(Json caps = Json::object()) {
    Request("initialize", {{"capabilities", caps}});
    Notify("initialized", Json::object());
  }
  void Notify(const std::string& method, Json params) {
    server.Handle(Json{{"jsonrpc", "2.0"}, {"method", method}, {"params", params}}.dump());
  }
  // The reply's result, or its error object under "error".
  Json Request(const std::string& method, Json params) {
    int64_t id = next_id++;
    server.Handle(
        Json{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", params}}.dump());
    for (auto it = out.rbegin(); it != out.rend(); ++it) {
      if (it->contains("id") && (*it)["id"] == id) {
        return it->contains("error") ? Json{{"error", (*it)["error"]}} : (*it)["result"];
      }
    }
    ADD_FAILURE() << "no reply to " << method;
    return nullptr;
  }
  void Open(const std::string& text, const std::string& uri = TaskUri()) {
    Notify(
        "textDocument/didOpen",
        {{"textDocument", {{"uri", uri}, {"languageId", "ilmr"}, {"version", 1}, {"text", text}}}});
  }
  Json At(const char* method, uint32_t line, uint32_t ch, Json extra = Json::object()) {
    Json p = {{"textDocument", {{"uri", TaskUri()}}},
              {"position", {{"line", line}, {"character", ch}}}};
    p.update(extra);
    return Request(method, p);
  }
  Json Pull() {
    return Request("textDocument/diagnostic", {{"textDocument", {{"uri", TaskUri()}}}});
  }
  std::vector<std::string> Codes() {
    std::vector<std::string> codes;
    Json r = Pull();
    for (const Json& d : r["items"]) codes.push_back(d["code"]);
    return codes;
  }
};

std::string HoverText(const Json& h) {
  return h.is_null() ? "" : h["contents"]["value"].get<std::string>();
}

TEST(LspServer, DiagnosticsPushedOnIdleWithIdsAndNotes) {
  Harness h;
  h.Open("speed(2)\nLeft:\ngoahead(1)\nleft:\nstop\n");
  h.out.clear();
  h.server.Idle();
  ASSERT_EQ(h.out.size(), 1u);
  const Json& p = h.out[0]["params"];
  EXPECT_EQ(h.out[0]["method"], "textDocument/publishDiagnostics");
  std::set<std::string> codes;
  for (const Json& d : p["diagnostics"]) codes.insert(d["code"]);
  EXPECT_EQ(codes, (std::set<std::string>{"CheckSpeedAboveMax", "CheckDuplicateSkill"}));
  for (const Json& d : p["diagnostics"]) {
    if (d["code"] != "CheckDuplicateSkill") continue;
    ASSERT_EQ(d["relatedInformation"].size(), 1u);
    EXPECT_EQ(d["relatedInformation"][0]["location"]["range"]["start"]["line"], 1);
  }
  // Nothing changed: nothing pushed again.
  h.out.clear();
  h.server.Idle();
  EXPECT_TRUE(h.out.empty());
}

TEST(LspServer, UnknownRobotIsShownAtTheDirective) {
  Harness h;
  h.Open("// world: office\n// robot: robby\ngoahead(1)\n");
  Json items = h.Pull()["items"];
  ASSERT_EQ(items.size(), 1u);
  EXPECT_EQ(items[0]["code"], "ModelUnknownRobot");
  EXPECT_EQ(items[0]["range"]["start"]["line"], 1);
}

TEST(LspServer, RobotFromSettingsThenDirective) {
  Harness h;
  h.Open("speed(0.7)\n");
  EXPECT_TRUE(h.Codes().empty());
  h.Notify("workspace/didChangeConfiguration",
           Json::parse(R"({"settings": {"ilmr": {"robot": "diffdrive"}}})"));
  EXPECT_EQ(h.Codes(), std::vector<std::string>{"CheckSpeedAboveMax"});
  h.Notify("textDocument/didChange",
           {{"textDocument", {{"uri", TaskUri()}, {"version", 2}}},
            {"contentChanges", {{{"text", "// robot: moro\nspeed(0.7)\n"}}}}});
  EXPECT_TRUE(h.Codes().empty());
}

TEST(LspServer, RobotIniPathRelativeToTheDocument) {
  const std::string ini =
      Workspace().Write("slow.ini", "[PARAMETERS]\nmax_speed 0.2\ndefault_speed 0.1\n[END]\n");
  Harness h;
  h.Open("// robot: slow.ini\nspeed(0.3)\n");
  Json items = h.Pull()["items"];
  ASSERT_EQ(items.size(), 1u) << items.dump();
  EXPECT_EQ(items[0]["code"], "CheckSpeedAboveMax");
  EXPECT_NE(items[0]["message"].get<std::string>().find("±0.2"), std::string::npos);
  // The ROBO.INI changes on disk: the watched-file event re-checks with it.
  Workspace().Write("slow.ini", "[PARAMETERS]\nmax_speed 0.4\ndefault_speed 0.1\n[END]\n");
  EXPECT_EQ(h.Pull()["items"].size(), 1u);  // cached until told
  h.Notify("workspace/didChangeWatchedFiles",
           {{"changes", Json::array({{{"uri", PathToUri(ini)}, {"type", 2}}})}});
  EXPECT_TRUE(h.Codes().empty());
}

TEST(LspServer, HoverOnParameterWordsSensorsAndKeywords) {
  Harness h;
  h.Open("door = sensor(scanner,door,left)\nturn(d=90, c=0.5)\nif(door)\nstop\nendif\n");
  EXPECT_NE(HoverText(h.At("textDocument/hover", 0, 16)).find("scanner"), std::string::npos);
  std::string side = HoverText(h.At("textDocument/hover", 0, 28));
  EXPECT_NE(side.find("parameter of `sensor"), std::string::npos) << side;
  std::string curv = HoverText(h.At("textDocument/hover", 1, 14));
  EXPECT_NE(curv.find("range on `moro`: -1.333…1.333 1/m"), std::string::npos) << curv;
  EXPECT_NE(HoverText(h.At("textDocument/hover", 1, 5)).find("turning angle"), std::string::npos);
  EXPECT_NE(HoverText(h.At("textDocument/hover", 2, 1)).find("**if**"), std::string::npos);
  EXPECT_TRUE(h.At("textDocument/hover", 3, 9).is_null() ||
              !HoverText(h.At("textDocument/hover", 3, 9)).empty());
}

TEST(LspServer, CompletionContexts) {
  Harness h(
      Json{{"textDocument", {{"completion", {{"completionItem", {{"snippetSupport", true}}}}}}}});
  h.Open("x = 1\nfollowwall(\ngoahead(1) // fo\nx.\nobsavoid(o\n");
  auto labels = [&](uint32_t line, uint32_t ch) {
    std::set<std::string> out;
    for (const Json& i : h.At("textDocument/completion", line, ch)) out.insert(i["label"]);
    return out;
  };
  auto wall = labels(1, 11);
  for (auto w : {"left", "right", "middle"}) EXPECT_TRUE(wall.count(w)) << w;
  EXPECT_TRUE(labels(2, 16).empty());  // in a comment
  auto fields = labels(3, 2);
  EXPECT_TRUE(fields.count("status") && fields.count("x") && fields.count("dist"));
  auto modes = labels(4, 10);
  EXPECT_EQ(modes, (std::set<std::string>{"on", "off", "stop"}));
  // Every catalog command is offered at a statement's start, with a snippet.
  Json items = h.At("textDocument/completion", 5, 0);
  std::set<std::string> names;
  for (const Json& i : items) {
    if (i["kind"] == 3) {
      names.insert(i["label"]);
      EXPECT_EQ(i["insertTextFormat"], 2);
    }
  }
  for (const auto& n : CommandNames()) EXPECT_TRUE(names.count(n)) << n;
}

TEST(LspServer, SnippetsFollowTheCatalogForms) {
  EXPECT_EQ(FormSnippet(Spec(CommandId::Turn), Spec(CommandId::Turn).forms[0]),
            "turn(d=${1:angle}, c=${2:curvature})");
  EXPECT_EQ(FormSnippet(Spec(CommandId::Speed), Spec(CommandId::Speed).forms[0]),
            "speed(${1:value})");
  EXPECT_EQ(FormSnippet(Spec(CommandId::CreatePath), Spec(CommandId::CreatePath).forms[0]),
            "createpath(${1:name}, ${2:x}, ${3:y})");
  EXPECT_EQ(FormSnippet(Spec(CommandId::Init), Spec(CommandId::Init).forms[0]), "init");
  EXPECT_EQ(FormSnippet(Spec(CommandId::ObsAvoid), Spec(CommandId::ObsAvoid).forms[0]),
            "obsavoid(${1|on,off,stop|})");
}

TEST(LspServer, SignatureHelpPicksTheForm) {
  Harness h;
  h.Open("turn(left\ngotoxy(1, 2, \nwait(\n");
  Json a = h.At("textDocument/signatureHelp", 0, 9);
  EXPECT_EQ(a["signatures"][a["activeSignature"].get<int>()]["label"], "turn(left|right)");
  Json b = h.At("textDocument/signatureHelp", 1, 13);
  EXPECT_EQ(b["signatures"][b["activeSignature"].get<int>()]["label"], "gotoxy(x, y, [h], [r])");
  EXPECT_EQ(b["activeParameter"], 2);
  Json c = h.At("textDocument/signatureHelp", 2, 5);
  EXPECT_EQ(c["signatures"].size(), 2u);
}

TEST(LspServer, DefinitionReferencesAndRenameInOneFile) {
  Harness h;
  h.Open("Go(d):\ngoahead(d)\nturn(left)\n");
  h.Notify("textDocument/didChange",
           {{"textDocument", {{"uri", TaskUri()}, {"version", 2}}},
            {"contentChanges", {{{"text", "go(2)\nn = 1\nn = n + 1\n\nGo(d):\ngoahead(d)\n"}}}}});
  Json def = h.At("textDocument/definition", 0, 1);
  EXPECT_EQ(def["range"]["start"]["line"], 4);
  Json vdef = h.At("textDocument/definition", 2, 5);
  EXPECT_EQ(vdef["range"]["start"]["line"], 1);
  Json pdef = h.At("textDocument/definition", 5, 8);
  EXPECT_EQ(pdef["range"]["start"]["line"], 4);
  EXPECT_EQ(pdef["range"]["start"]["character"], 3);
  Json refs = h.At("textDocument/references", 1, 0, {{"context", {{"includeDeclaration", true}}}});
  EXPECT_EQ(refs.size(), 3u);
  Json edit = h.At("textDocument/rename", 5, 8, {{"newName", "dist"}});
  EXPECT_EQ(edit["changes"][TaskUri()].size(), 2u);
  Json bad = h.At("textDocument/rename", 1, 0, {{"newName", "9lives"}});
  EXPECT_EQ(bad["error"]["code"], kInvalidParams);
  Json cmd = h.At("textDocument/prepareRename", 5, 2);
  EXPECT_EQ(cmd["error"]["code"], kRequestFailed);
}

TEST(LspServer, FoldingAndSymbols) {
  Harness h;
  h.Open("// a\n// b\nif(1 < 2)\n  stop\nendif\n\nn = while(1 < 2)\nstop\nendwhile\nS:\nstop\n");
  Json folds = h.Request("textDocument/foldingRange", {{"textDocument", {{"uri", TaskUri()}}}});
  std::set<std::pair<int, int>> got;
  for (const Json& f : folds) got.insert({f["startLine"].get<int>(), f["endLine"].get<int>()});
  EXPECT_TRUE(got.count({0, 1}));  // comments
  EXPECT_TRUE(got.count({2, 4}));  // if … endif
  EXPECT_TRUE(got.count({6, 8}));  // while … endwhile
  Json syms = h.Request("textDocument/documentSymbol", {{"textDocument", {{"uri", TaskUri()}}}});
  // Flat SymbolInformation: this client did not offer hierarchy.
  std::set<std::string> names;
  for (const Json& s : syms) names.insert(s["name"]);
  EXPECT_TRUE(names.count("S") && names.count("block 1") && names.count("if(1 < 2)") &&
              names.count("n = while(1 < 2)"))
      << syms.dump();
}

TEST(LspServer, SemanticTokensAreSortedAndTyped) {
  Harness h;
  h.Open("speed(0.3) // go\nif(1 < 2)\nendif\n");
  Json r = h.Request("textDocument/semanticTokens/full", {{"textDocument", {{"uri", TaskUri()}}}});
  std::vector<int> d = r["data"];
  ASSERT_EQ(d.size() % 5, 0u);
  // speed, 0.3, comment, if, 1, 2, endif
  ASSERT_EQ(d.size(), 35u);
  EXPECT_EQ(d[3], static_cast<int>(TokenType::Function));
  EXPECT_EQ(d[5 + 3], static_cast<int>(TokenType::Number));
  EXPECT_EQ(d[10 + 1], 5);  // the comment starts 5 columns after `0.3`
  EXPECT_EQ(d[10 + 3], static_cast<int>(TokenType::Comment));
  EXPECT_EQ(d[15 + 3], static_cast<int>(TokenType::Keyword));
}

TEST(LspServer, LifecycleErrors) {
  std::vector<Json> out;
  Server s([&](const Json& j) { out.push_back(j); }, Settings{});
  s.Handle(R"({"jsonrpc":"2.0","id":1,"method":"textDocument/hover","params":{}})");
  EXPECT_EQ(out.back()["error"]["code"], kServerNotInitialized);
  s.Handle("not json");
  EXPECT_EQ(out.back()["error"]["code"], kParseError);
  s.Handle(R"({"jsonrpc":"2.0","id":2,"method":"initialize","params":{"capabilities":{}}})");
  EXPECT_TRUE(out.back().contains("result"));
  s.Handle(R"({"jsonrpc":"2.0","id":3,"method":"nope","params":{}})");
  EXPECT_EQ(out.back()["error"]["code"], kMethodNotFound);
  s.Handle(
      R"({"jsonrpc":"2.0","id":4,"method":"textDocument/hover","params":{"textDocument":{"uri":1}}})");
  EXPECT_EQ(out.back()["error"]["code"], kInvalidParams);
  s.Handle(R"({"jsonrpc":"2.0","id":5,"method":"shutdown"})");
  s.Handle(R"({"jsonrpc":"2.0","id":6,"method":"textDocument/hover","params":{}})");
  EXPECT_EQ(out.back()["error"]["code"], kInvalidRequest);
  EXPECT_FALSE(s.Exited());
  s.Handle(R"({"jsonrpc":"2.0","method":"exit"})");
  EXPECT_TRUE(s.Exited());
  EXPECT_EQ(s.ExitCode(), 0);
}

// The committed grammar is the generated one (refresh with ilmr-tmgrammar).
TEST(LspEditorSupport, TextMateGrammarIsGenerated) {
  auto have =
      ReadFile(std::string(ILMR_SOURCE_DIR) + "/tools/lsp/vscode/syntaxes/ilmr.tmLanguage.json");
  ASSERT_TRUE(have.ok()) << have.error();
  EXPECT_EQ(*have, TextMateGrammar())
      << "run: build/tools/lsp/ilmr-tmgrammar > tools/lsp/vscode/syntaxes/ilmr.tmLanguage.json";
}

// Every catalog command, reserved word and parameter word is in the grammar.
TEST(LspEditorSupport, TextMateGrammarNamesEveryWord) {
  Json g = Json::parse(TextMateGrammar());
  std::string all = g.dump();
  for (const CommandSpec& c : Catalog()) {
    std::string w(c.name);
    bool found = all.find("|" + w + "|") != std::string::npos ||
                 all.find("(" + w + "|") != std::string::npos ||
                 all.find("|" + w + ")") != std::string::npos ||
                 all.find("(" + w + ")") != std::string::npos;
    EXPECT_TRUE(found) << w;
  }
  for (const auto& w : ParameterWords()) EXPECT_NE(all.find(w), std::string::npos) << w;
  for (const auto& w : ReservedWords()) EXPECT_NE(all.find(w), std::string::npos) << w;
}

}  // namespace
}  // namespace ilmr::lsp
