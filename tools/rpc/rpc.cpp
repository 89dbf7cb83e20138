// JSON-RPC 2.0 messages (rpc.h): the builders and Decode/Validate.
#include "tools/rpc/rpc.h"

#include <string>

namespace ilmr::rpc {

namespace {

Message Invalid(json reply) {
  Message m;
  m.kind = Message::Kind::kInvalid;
  m.body = std::move(reply);
  return m;
}

bool ValidId(const json& id, const Dialect& d) {
  return id.is_string() || id.is_number_integer() || (d.null_id && id.is_null());
}

}  // namespace

json ErrorObject(int code, std::string_view message, json data) {
  json e{{"code", code}, {"message", message}};
  if (!data.is_null()) e["data"] = std::move(data);
  return e;
}

json Error(const json& id, int code, std::string_view message, json data) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"error", ErrorObject(code, message, std::move(data))}};
}

json Error(const json& id, json error_object) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"error", std::move(error_object)}};
}

json Reply(const json& id, json result) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result)}};
}

json Notify(std::string_view method, json params) {
  return {{"jsonrpc", "2.0"}, {"method", method}, {"params", std::move(params)}};
}

json Call(const json& id, std::string_view method, json params) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"method", method}, {"params", std::move(params)}};
}

json MethodNotFound(const json& id, std::string_view method) {
  return Error(id, kMethodNotFound, "no method `" + std::string(method) + "`");
}

json ParseError(const Dialect& dialect) {
  std::string why = "malformed JSON";
  if (!dialect.framing_hint.empty()) why += "; " + std::string(dialect.framing_hint);
  return Error(nullptr, kParseError, why);
}

std::string Dump(const json& message) {
  return message.dump(-1, ' ', false, json::error_handler_t::replace);
}

Message Decode(std::string_view text, const Dialect& dialect) {
  json msg = json::parse(text, nullptr, /*allow_exceptions=*/false);
  return msg.is_discarded() ? Invalid(ParseError(dialect)) : Validate(msg, dialect);
}

Message Validate(const json& msg, const Dialect& dialect) {
  if (!msg.is_object())
    return Invalid(Error(nullptr, kInvalidRequest,
                         msg.is_array() ? "batches are not supported; send one object a message"
                                        : "a message is one JSON-RPC 2.0 object"));
  const bool has_id = msg.contains("id");
  const json id = has_id ? msg["id"] : json(nullptr);
  if (has_id && !ValidId(id, dialect))
    return Invalid(Error(nullptr, kInvalidRequest, "`id` must be a string or an integer"));
  // (Not value("jsonrpc", ""): it throws when the member has another type.)
  if (!msg.contains("jsonrpc") || msg["jsonrpc"] != "2.0")
    return Invalid(Error(id, kInvalidRequest, "`jsonrpc` must be \"2.0\""));
  if (!msg.contains("method")) {
    if (has_id && (msg.contains("result") || msg.contains("error"))) {
      Message m;
      m.kind = Message::Kind::kResponse;
      m.id = id;
      m.body = msg;
      return m;
    }
    return Invalid(Error(id, kInvalidRequest, "no `method`"));
  }
  if (!msg["method"].is_string())
    return Invalid(Error(id, kInvalidRequest, "`method` must be a string"));
  Message m;
  m.kind = has_id ? Message::Kind::kRequest : Message::Kind::kNotification;
  m.id = id;
  m.method = msg["method"].get<std::string>();
  m.params = msg.contains("params") && !msg["params"].is_null() ? msg["params"] : json::object();
  if (!m.params.is_object() && !(dialect.array_params && m.params.is_array())) {
    const char* want = dialect.array_params ? "`params` must be an object or an array"
                                            : "`params` must be an object";
    return Invalid(has_id ? Error(id, kInvalidParams, want) : json(nullptr));
  }
  return m;
}

}  // namespace ilmr::rpc
