// The server's message loop body: JSON-RPC decoding, lifecycle, document
// sync and settings (server.h). The features live in diagnostics.cpp,
// assist.cpp and navigation.cpp.
#include "tools/lsp/server.h"

#include <fmt/format.h>

#include "tools/lsp/semantic_legend.h"
#include "tools/lsp/uri.h"

namespace ilmr::lsp {

Server::Server(Sender send, Settings defaults) : send_(std::move(send)) {
  ws_.settings = std::move(defaults);
}

void Server::Reply(const Json& id, Json result) {
  send_(rpc::Reply(id, std::move(result)));
}

void Server::ReplyError(const Json& id, int code, const std::string& message) {
  send_(rpc::Error(id, code, message));
}

void Server::SendRequest(const std::string& method, Json params) {
  send_(rpc::Call(fmt::format("ilmr-{}", next_request_id_++), method, std::move(params)));
}

void Server::Log(int type, const std::string& message) {
  send_(rpc::Notify("window/logMessage", {{"type", type}, {"message", message}}));
}

void Server::BadFrame(const std::string& why) {
  ReplyError(nullptr, kParseError, "unreadable message: " + why);
}

void Server::Handle(std::string_view body) {
  rpc::Message m = rpc::Decode(body, kDialect);
  if (m.kind == rpc::Message::Kind::kInvalid) {
    if (!m.body.is_null()) send_(m.body);
    return;
  }
  // A response to one of our requests (registerCapability, refresh).
  if (m.kind == rpc::Message::Kind::kResponse) return;
  try {
    Dispatch(m);
  } catch (const std::exception& e) {
    // Dispatch answers every request itself; this is the last guard.
    Log(1, fmt::format("ilmr-lsp: internal error: {}", e.what()));
  }
}

void Server::Dispatch(const rpc::Message& m) {
  const Json& id = m.id;
  const std::string& method = m.method;
  const Json& params = m.params;
  const bool has_id = m.kind == rpc::Message::Kind::kRequest;
  if (!has_id) {
    try {
      Notification(method, params);
    } catch (const Json::exception& e) {
      Log(1, fmt::format("ilmr-lsp: bad parameters for `{}`: {}", method, e.what()));
    } catch (const RpcError& e) {
      Log(1, fmt::format("ilmr-lsp: `{}`: {}", method, e.message));
    }
    return;
  }
  if (shutdown_) {
    ReplyError(id, kInvalidRequest, fmt::format("`{}` after `shutdown`", method));
    return;
  }
  if (!initialized_ && method != "initialize") {
    ReplyError(id, kServerNotInitialized, fmt::format("`{}` before `initialize`", method));
    return;
  }
  try {
    Reply(id, Request(method, params));
  } catch (const RpcError& e) {
    ReplyError(id, e.code, e.message);
  } catch (const Json::exception& e) {
    ReplyError(id, kInvalidParams, fmt::format("bad parameters for `{}`: {}", method, e.what()));
  } catch (const std::exception& e) {
    ReplyError(id, kInternalError, fmt::format("`{}` failed: {}", method, e.what()));
  }
}

Json Server::Request(const std::string& method, const Json& params) {
  if (method == "initialize") {
    if (initialized_) throw RpcError{kInvalidRequest, "`initialize` was already sent"};
    return Initialize(params);
  }
  if (method == "shutdown") {
    shutdown_ = true;
    return nullptr;
  }
  using Handler = Json (Server::*)(const Json&);
  static const std::pair<std::string_view, Handler> kHandlers[] = {
      {"textDocument/diagnostic", &Server::PullDiagnostics},
      {"textDocument/codeAction", &Server::CodeActions},
      {"textDocument/hover", &Server::Hover},
      {"textDocument/completion", &Server::Completion},
      {"textDocument/signatureHelp", &Server::SignatureHelp},
      {"textDocument/definition", &Server::Definition},
      {"textDocument/references", &Server::References},
      {"textDocument/prepareRename", &Server::PrepareRename},
      {"textDocument/rename", &Server::Rename},
      {"textDocument/documentSymbol", &Server::DocumentSymbols},
      {"textDocument/foldingRange", &Server::FoldingRanges},
      {"textDocument/semanticTokens/full", &Server::SemanticTokens},
  };
  for (const auto& [name, handler] : kHandlers) {
    if (name == method) {
      if (!params.is_object()) throw RpcError{kInvalidParams, "`params` must be an object"};
      return (this->*handler)(params);
    }
  }
  throw RpcError{kMethodNotFound, fmt::format("no method `{}`", method)};
}

void Server::Notification(const std::string& method, const Json& params) {
  if (method == "exit") {
    exited_ = true;
    return;
  }
  if (!initialized_ || shutdown_) return;
  if (method == "initialized") return Initialized();
  if (method == "textDocument/didOpen") return DidOpen(params);
  if (method == "textDocument/didChange") return DidChange(params);
  if (method == "textDocument/didClose") return DidClose(params);
  if (method == "textDocument/didSave") return;
  if (method == "workspace/didChangeWatchedFiles") return DidChangeWatchedFiles(params);
  if (method == "workspace/didChangeConfiguration") {
    if (params.contains("settings") && params["settings"].is_object()) {
      const Json& s = params["settings"];
      ReadSettings(s.contains("ilmr") ? s["ilmr"] : s);
      Changed();
    }
    return;
  }
  // $/cancelRequest, $/setTrace and other optional notifications.
  if (method.rfind("$/", 0) == 0) return;
  Log(3, fmt::format("ilmr-lsp: ignored unknown notification `{}`", method));
}

static bool Flag(const Json& j, std::initializer_list<const char*> path) {
  const Json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return false;
    p = &(*p)[k];
  }
  return p->is_boolean() && p->get<bool>();
}

void Server::ReadSettings(const Json& s) {
  if (!s.is_object()) return;
  if (s.contains("robot") && s["robot"].is_string()) ws_.settings.robot = s["robot"];
  if (s.contains("stdlib") && s["stdlib"].is_boolean()) ws_.settings.stdlib = s["stdlib"];
  if (s.contains("skillFolders") && s["skillFolders"].is_array()) {
    ws_.settings.skill_folders.clear();
    for (const Json& f : s["skillFolders"]) {
      if (f.is_string()) ws_.settings.skill_folders.push_back(f);
    }
  }
}

Json Server::Initialize(const Json& params) {
  initialized_ = true;
  const Json caps = params.value("capabilities", Json::object());
  // Position encoding: UTF-8 when the client offers it, else UTF-16.
  if (caps.contains("general") && caps["general"].contains("positionEncodings")) {
    for (const Json& e : caps["general"]["positionEncodings"]) {
      if (e.is_string() && e.get<std::string>() == EncodingName(PositionEncoding::Utf8))
        enc_ = PositionEncoding::Utf8;
    }
  }
  client_pulls_ = caps.contains("textDocument") && caps["textDocument"].contains("diagnostic");
  refresh_support_ = Flag(caps, {"workspace", "diagnostics", "refreshSupport"});
  watch_registration_ = Flag(caps, {"workspace", "didChangeWatchedFiles", "dynamicRegistration"});
  snippets_ = Flag(caps, {"textDocument", "completion", "completionItem", "snippetSupport"});
  hierarchical_symbols_ =
      Flag(caps, {"textDocument", "documentSymbol", "hierarchicalDocumentSymbolSupport"});
  markdown_ = true;
  if (params.contains("rootUri") && params["rootUri"].is_string()) {
    ws_.root = Workspace::DocPath(params["rootUri"]);
  } else if (params.contains("rootPath") && params["rootPath"].is_string()) {
    ws_.root = params["rootPath"];
  }
  if (params.contains("initializationOptions")) ReadSettings(params["initializationOptions"]);

  Json legend = {{"tokenTypes", SemanticTokenTypes()},
                 {"tokenModifiers", SemanticTokenModifiers()}};
  Json capabilities = {
      {"positionEncoding", EncodingName(enc_)},
      {"textDocumentSync",
       {{"openClose", true}, {"change", 2}, {"save", {{"includeText", false}}}}},
      {"diagnosticProvider",
       {{"identifier", "ilmr"}, {"interFileDependencies", true}, {"workspaceDiagnostics", false}}},
      {"codeActionProvider", {{"codeActionKinds", {"quickfix"}}}},
      {"hoverProvider", true},
      {"completionProvider",
       {{"triggerCharacters", {"(", ",", "=", "."}}, {"resolveProvider", false}}},
      {"signatureHelpProvider",
       {{"triggerCharacters", {"(", ","}}, {"retriggerCharacters", {","}}}},
      {"definitionProvider", true},
      {"referencesProvider", true},
      {"renameProvider", {{"prepareProvider", true}}},
      {"documentSymbolProvider", true},
      {"foldingRangeProvider", true},
      {"semanticTokensProvider", {{"legend", legend}, {"full", true}}},
  };
  return {{"capabilities", capabilities},
          {"serverInfo", {{"name", "ilmr-lsp"}, {"version", ILMR_LSP_VERSION}}}};
}

void Server::Initialized() {
  if (!watch_registration_) return;
  Json watchers =
      Json::array({{{"globPattern", "**/*.ilmr"}}, {{"globPattern", "**/*.{ini,INI}"}}});
  SendRequest("client/registerCapability", {{"registrations",
                                             {{{"id", "ilmr-watched-files"},
                                               {"method", "workspace/didChangeWatchedFiles"},
                                               {"registerOptions", {{"watchers", watchers}}}}}}});
}

void Server::DidOpen(const Json& params) {
  const Json& td = params.at("textDocument");
  std::string uri = td.at("uri");
  std::string text = td.at("text");
  int64_t version = td.value("version", int64_t{0});
  ws_.Documents().erase(uri);
  ws_.Documents().emplace(uri, OpenDocument{Document(uri, std::move(text), version), nullptr});
  // Other documents may call this one's skills: re-check them too.
  ws_.FileChanged(Workspace::DocPath(uri));
}

void Server::DidChange(const Json& params) {
  const Json& td = params.at("textDocument");
  std::string uri = td.at("uri");
  OpenDocument* d = ws_.Find(uri);
  if (!d) throw RpcError{kInvalidParams, fmt::format("didChange of `{}`, which is not open", uri)};
  for (const Json& c : params.at("contentChanges")) {
    std::string text = c.at("text");
    if (!c.contains("range")) {
      d->doc.SetText(std::move(text));
      continue;
    }
    const Json& r = c["range"];
    auto pos = [](const Json& p) {
      return Position{p.at("line").get<uint32_t>(), p.at("character").get<uint32_t>()};
    };
    d->doc.Replace(pos(r.at("start")), pos(r.at("end")), text, enc_);
  }
  if (td.contains("version") && td["version"].is_number_integer()) d->doc.SetVersion(td["version"]);
  // A skill file's edit changes what its callers mean; any other edit only
  // its own document.
  d->analysis.reset();
  d->published = false;
  if (ws_.InSkillFolder(Workspace::DocPath(uri))) ws_.InvalidateAll();
}

void Server::DidClose(const Json& params) {
  std::string uri = params.at("textDocument").at("uri");
  ws_.Documents().erase(uri);
  ws_.FileChanged(Workspace::DocPath(uri));
  // Clear the squiggles of a closed file.
  send_(rpc::Notify("textDocument/publishDiagnostics",
                    {{"uri", uri}, {"diagnostics", Json::array()}}));
}

void Server::DidChangeWatchedFiles(const Json& params) {
  for (const Json& c : params.at("changes")) {
    ws_.FileChanged(Workspace::DocPath(c.at("uri")));
  }
  Changed();
}

void Server::Changed() {
  ws_.InvalidateAll();
  if (client_pulls_ && refresh_support_) SendRequest("workspace/diagnostic/refresh", nullptr);
}

void Server::Idle() {
  if (client_pulls_ || !initialized_ || shutdown_) return;
  for (auto& [uri, d] : ws_.Documents()) {
    if (!d.published) Publish(d);
  }
}

OpenDocument& Server::Doc(const Json& params) {
  std::string uri = params.at("textDocument").at("uri");
  OpenDocument* d = ws_.Find(uri);
  if (!d) throw RpcError{kInvalidParams, fmt::format("document `{}` is not open", uri)};
  return *d;
}

Analysis& Server::Analyzed(OpenDocument& d) {
  return *ws_.Analyzed(d.doc.Uri());
}

uint32_t Server::OffsetOf(const OpenDocument& d, const Json& position) const {
  const Json& l = position.at("line");
  const Json& c = position.at("character");
  if (!l.is_number_unsigned() || !c.is_number_unsigned()) {
    throw RpcError{kInvalidParams, "a position's line and character must be non-negative integers"};
  }
  return d.doc.Offset({l.get<uint32_t>(), c.get<uint32_t>()}, enc_);
}

Json Server::RangeJson(const Document& doc, uint32_t begin, uint32_t end) const {
  Position b = doc.At(begin, enc_);
  Position e = doc.At(end, enc_);
  return {{"start", {{"line", b.line}, {"character", b.character}}},
          {"end", {{"line", e.line}, {"character", e.character}}}};
}

std::string Server::UriOf(const OpenDocument& d, const Analysis& a, FileId file) const {
  if (file == a.file) return d.doc.Uri();
  const std::string& name = a.sm.File(file).Name();
  for (auto& [uri, other] : const_cast<Workspace&>(ws_).Documents()) {
    if (Workspace::DocPath(uri) == name) return uri;
  }
  return PathToUri(name);
}

Json Server::Location(const OpenDocument& d, const Analysis& a, SourceRange r) const {
  if (r.file == a.file) return {{"uri", d.doc.Uri()}, {"range", RangeJson(d.doc, r.begin, r.end)}};
  Document other(UriOf(d, a, r.file), std::string(a.sm.File(r.file).Text()), 0);
  return {{"uri", other.Uri()}, {"range", RangeJson(other, r.begin, r.end)}};
}

}  // namespace ilmr::lsp
