// JSON-RPC 2.0 for every ILMR server (the planner link of `ilmr-run
// --listen`, ilmr-lsp, ilmr-mcp) and client (ilmr-mcp's attach): the error
// codes (codes.def, one table), the builders of what goes out (a result, an
// error, a notification, a request) and the one reading of what comes in:
//   1. Decode(text) parses it: malformed JSON is a parse error;
//   2. Validate(message) checks, in this order, that it is one object
//      (an array is a batch, which no server takes), that `id`, when there,
//      is a string or an integer (or null where the dialect allows it), that
//      `jsonrpc` is "2.0", that a message without `method` is a response (it
//      has `result` or `error`, and goes to the caller), that `method` is a
//      string and that `params` is an object (or an array, where the dialect
//      allows it); absent or null `params` reads as {};
//   3. a fault found before the id was known is answered with id null, one
//      after it with the id; a notification is never answered (Message::reply
//      is null), as JSON-RPC 2.0 says.
// Error messages follow docs STYLE's wording: lowercase, no trailing
// period, code in backticks. JSON goes through nlohmann-json. The framing
// (lines, Content-Length, HTTP bodies) is the transport's; sockets are
// socket.h's.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace ilmr::rpc {

using json = nlohmann::json;

#define ILMR_RPC_CODE(name, code, who, meaning) inline constexpr int k##name = code;
#include "tools/rpc/codes.def"

struct CodeInfo {
  std::string_view name;
  int code;
  std::string_view who, meaning;
};
inline constexpr CodeInfo kCodes[] = {
#define ILMR_RPC_CODE(name, code, who, meaning) {#name, code, who, meaning},
#include "tools/rpc/codes.def"
};

// What a server accepts beyond the common rules (step 2 above).
struct Dialect {
  // `"id": null` is a request answered with id null (the LSP, the link);
  // MCP forbids it.
  bool null_id = true;
  // `params` may be an array (the LSP); else only an object.
  bool array_params = false;
  // Appended to the parse error after "; " (the link: one message per line).
  std::string_view framing_hint;
};

// One message read. kInvalid carries the error reply to send, or null when
// nothing is sent (a notification with bad params).
struct Message {
  enum class Kind { kRequest, kNotification, kResponse, kInvalid };
  Kind kind = Kind::kInvalid;
  json id;             // kRequest: its id; kResponse: the id it answers
  std::string method;  // kRequest, kNotification
  json params;         // kRequest, kNotification: an object (or an array)
  json body;           // kResponse: the whole message; kInvalid: the reply (or null)
};

Message Decode(std::string_view text, const Dialect& dialect = {});
Message Validate(const json& message, const Dialect& dialect = {});

// {"code", "message"[, "data"]}: the `error` member of a reply.
json ErrorObject(int code, std::string_view message, json data = nullptr);
// {"jsonrpc": "2.0", "id": id, "error": ErrorObject(...)}.
json Error(const json& id, int code, std::string_view message, json data = nullptr);
// The same with an error object already made (ErrorObject's).
json Error(const json& id, json error_object);
// {"jsonrpc": "2.0", "id": id, "result": result}.
json Reply(const json& id, json result);
// {"jsonrpc": "2.0", "method": method, "params": params}.
json Notify(std::string_view method, json params);
// {"jsonrpc": "2.0", "id": id, "method": method, "params": params}.
json Call(const json& id, std::string_view method, json params);
// The reply to text that is not JSON: "malformed JSON[; HINT]", id null.
json ParseError(const Dialect& dialect = {});
// The reply to a method no server has: "no method `NAME`".
json MethodNotFound(const json& id, std::string_view method);

// One message as it goes on the wire: compact, invalid UTF-8 replaced
// (a string from a robot or a file must not end the server).
std::string Dump(const json& message);

}  // namespace ilmr::rpc
