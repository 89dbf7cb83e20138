// The ILMR language server: LSP 3.17 requests and notifications on top of the
// workspace (workspace.h) and its analyses. The server is a function from
// incoming messages to outgoing ones, so tests drive it in process and
// main.cpp drives it from stdio:
//   1. Handle(body) decodes one message. Malformed JSON, a message that is no
//      JSON-RPC object, a request before `initialize` or after `shutdown`, an
//      unknown method or bad parameters each get an error reply (or, for
//      notifications, a log message); nothing a client sends can throw out.
//   2. Edits only mark their document stale; Idle() — called by the loop
//      when no more input is waiting — analyses stale documents and pushes
//      their diagnostics (to clients that do not pull them), so a burst of
//      keystrokes costs one analysis.
//   3. Requests that need an analysis make it at once (Workspace::Analyzed).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "tools/lsp/workspace.h"
#include "tools/rpc/rpc.h"

namespace ilmr::lsp {

using Json = nlohmann::json;

// JSON-RPC and LSP error codes: rpc::kCodes (tools/rpc/codes.def).
using rpc::kInternalError;
using rpc::kInvalidParams;
using rpc::kInvalidRequest;
using rpc::kMethodNotFound;
using rpc::kParseError;
using rpc::kRequestFailed;
inline constexpr int kServerNotInitialized = rpc::kNotInitialized;
// JSON-RPC as the LSP speaks it: `params` may be an array, `"id": null` is
// an id.
inline constexpr rpc::Dialect kDialect{.null_id = true, .array_params = true, .framing_hint = {}};

// A request handler's way to fail with a JSON-RPC error.
struct RpcError {
  int code;
  std::string message;
};

class Server {
 public:
  using Sender = std::function<void(const Json&)>;
  Server(Sender send, Settings defaults);

  // One message body (the JSON text of a frame).
  void Handle(std::string_view body);
  // A frame that could not be read: answered with a parse error.
  void BadFrame(const std::string& why);
  // Analyse stale documents and push their diagnostics.
  void Idle();
  bool Exited() const { return exited_; }
  // The process exit code after `exit`: 0 when `shutdown` came first.
  int ExitCode() const { return shutdown_ ? 0 : 1; }
  PositionEncoding Encoding() const { return enc_; }
  Workspace& Space() { return ws_; }

 private:
  void Dispatch(const rpc::Message& m);
  Json Request(const std::string& method, const Json& params);
  void Notification(const std::string& method, const Json& params);
  void Reply(const Json& id, Json result);
  void ReplyError(const Json& id, int code, const std::string& message);
  void SendRequest(const std::string& method, Json params);
  void Log(int type, const std::string& message);

  // lifecycle and sync (server.cpp)
  Json Initialize(const Json& params);
  void Initialized();
  void ReadSettings(const Json& s);
  void DidOpen(const Json& params);
  void DidChange(const Json& params);
  void DidClose(const Json& params);
  void DidChangeWatchedFiles(const Json& params);
  void Changed();  // settings or files changed: re-check everything
  // diagnostics and code actions (diagnostics.cpp)
  Json Diagnostics(const OpenDocument& d, const Analysis& a);
  void Publish(OpenDocument& d);
  Json PullDiagnostics(const Json& params);
  Json CodeActions(const Json& params);
  // hover, completion, signature help (assist.cpp)
  Json Hover(const Json& params);
  Json Completion(const Json& params);
  Json SignatureHelp(const Json& params);
  // navigation and structure (navigation.cpp)
  Json Definition(const Json& params);
  Json References(const Json& params);
  Json PrepareRename(const Json& params);
  Json Rename(const Json& params);
  Json DocumentSymbols(const Json& params);
  Json FoldingRanges(const Json& params);
  Json SemanticTokens(const Json& params);

  // Shared helpers.
  OpenDocument& Doc(const Json& params);
  Analysis& Analyzed(OpenDocument& d);
  uint32_t OffsetOf(const OpenDocument& d, const Json& position) const;
  Json RangeJson(const Document& doc, uint32_t begin, uint32_t end) const;
  // The URI and LSP range of a SourceRange of `a` (the document or a library file).
  Json Location(const OpenDocument& d, const Analysis& a, SourceRange r) const;
  std::string UriOf(const OpenDocument& d, const Analysis& a, FileId file) const;

  Sender send_;
  Workspace ws_;
  PositionEncoding enc_ = PositionEncoding::Utf16;
  bool initialized_ = false;
  bool shutdown_ = false;
  bool exited_ = false;
  bool client_pulls_ = false;     // the client asks with textDocument/diagnostic
  bool refresh_support_ = false;  // workspace/diagnostic/refresh
  bool watch_registration_ = false;
  bool snippets_ = false;
  bool hierarchical_symbols_ = true;
  bool markdown_ = true;
  int64_t next_request_id_ = 1;
};

}  // namespace ilmr::lsp
