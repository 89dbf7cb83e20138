// The MCP protocol core (server.h): lifecycle, tools, resources, prompts.
#include "tools/mcp/server.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "grammar/limits.h"

namespace ilmr::mcp {

json RpcError(const json& id, int code, const std::string& message, json data) {
  json e{{"code", code}, {"message", message}};
  if (!data.is_null()) e["data"] = std::move(data);
  return {{"jsonrpc", "2.0"}, {"id", id}, {"error", std::move(e)}};
}

namespace {

json Reply(const json& id, json result) {
  return {{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result)}};
}

std::string TypeOf(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "boolean";
  if (v.is_number_integer() || v.is_number_unsigned()) return "integer";
  if (v.is_number()) return "number";
  if (v.is_string()) return "string";
  if (v.is_array()) return "array";
  return "object";
}

bool HasType(const json& v, const std::string& type) {
  if (type == "number") return v.is_number();
  if (type == "integer")
    return v.is_number_integer() || v.is_number_unsigned() ||
           (v.is_number_float() && std::isfinite(v.get<double>()) &&
            std::floor(v.get<double>()) == v.get<double>());
  return TypeOf(v) == type;
}

}  // namespace

std::string SchemaViolation(const json& schema, const json& value, const std::string& path) {
  if (schema.contains("type")) {
    const json& t = schema["type"];
    bool ok = false;
    if (t.is_string()) ok = HasType(value, t);
    for (const json& one : t.is_array() ? t : json::array()) ok = ok || HasType(value, one);
    if (!ok) return fmt::format("{}: expected {}, found {}", path, t.dump(), TypeOf(value));
  }
  if (schema.contains("enum")) {
    const json& e = schema["enum"];
    if (std::find(e.begin(), e.end(), value) == e.end())
      return fmt::format("{}: {} is not one of {}", path, value.dump(), e.dump());
  }
  if (value.is_number()) {
    const double v = value.get<double>();
    if (!std::isfinite(v)) return fmt::format("{}: not a finite number", path);
    if (schema.contains("minimum") && v < schema["minimum"].get<double>())
      return fmt::format("{}: {} is below the minimum {}", path, value.dump(),
                         schema["minimum"].dump());
    if (schema.contains("maximum") && v > schema["maximum"].get<double>())
      return fmt::format("{}: {} is above the maximum {}", path, value.dump(),
                         schema["maximum"].dump());
  }
  if (value.is_string()) {
    const size_t n = value.get_ref<const std::string&>().size();
    if (schema.contains("maxLength") && n > schema["maxLength"].get<size_t>())
      return fmt::format("{}: {} bytes long; the limit is {}", path, n,
                         schema["maxLength"].get<size_t>());
    if (schema.contains("minLength") && n < schema["minLength"].get<size_t>())
      return fmt::format("{}: shorter than {} characters", path, schema["minLength"].get<size_t>());
  }
  if (value.is_array()) {
    if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<size_t>())
      return fmt::format("{}: {} items; at most {}", path, value.size(),
                         schema["maxItems"].get<size_t>());
    if (schema.contains("items")) {
      for (size_t i = 0; i < value.size(); ++i) {
        std::string why =
            SchemaViolation(schema["items"], value[i], fmt::format("{}[{}]", path, i));
        if (!why.empty()) return why;
      }
    }
  }
  if (value.is_object()) {
    const json props = schema.value("properties", json::object());
    for (const json& r : schema.value("required", json::array()))
      if (!value.contains(r.get<std::string>()))
        return fmt::format("{}: `{}` is required", path, r.get<std::string>());
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (props.contains(it.key())) {
        std::string why = SchemaViolation(props[it.key()], it.value(), path + "." + it.key());
        if (!why.empty()) return why;
      } else if (schema.contains("additionalProperties") &&
                 schema["additionalProperties"] == false) {
        std::string known;
        for (auto p = props.begin(); p != props.end(); ++p)
          known += (known.empty() ? "" : ", ") + p.key();
        return fmt::format("{}: `{}` is not a parameter; expected {}", path, it.key(), known);
      }
    }
  }
  return {};
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint32_t(uint8_t(bytes[i])) << 16) |
                       (uint32_t(uint8_t(bytes[i + 1])) << 8) | uint8_t(bytes[i + 2]);
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

Server::Server(ServerOptions opts) : opts_(std::move(opts)) {
  live_ = std::make_unique<LiveSessions>(opts_.live);
  tools_ = MakeTools(*this);
  resources_ = MakeResources(opts_.data_dir);
}

Server::~Server() = default;

void Server::Disconnected(Connection& c) {
  live_->EndAllOf(c.id);
}

std::optional<json> Server::HandleText(Connection& c, std::string_view text) {
  if (text.size() > limits::kMaxMcpMessageBytes)
    return RpcError(nullptr, rpc::kTooLarge,
                    fmt::format("message is {} bytes long; the limit is {} "
                                "(limits::kMaxMcpMessageBytes)",
                                text.size(), limits::kMaxMcpMessageBytes));
  json msg = json::parse(text, nullptr, false);
  if (msg.is_discarded()) return RpcError(nullptr, rpc::kParseError, "malformed JSON");
  return Handle(c, msg);
}

json Server::Initialize(Connection& c, const json& params) {
  const std::string asked = params.value("protocolVersion", "");
  std::string version(kProtocolVersions[0]);
  for (std::string_view v : kProtocolVersions)
    if (asked == v) version = asked;
  c.initialized = true;
  c.protocol_version = version;
  c.client_info = params.value("clientInfo", json::object());
  return {{"protocolVersion", version},
          {"capabilities",
           {{"tools", {{"listChanged", false}}},
            {"resources", {{"listChanged", false}, {"subscribe", false}}},
            {"prompts", {{"listChanged", false}}}}},
          {"serverInfo",
           {{"name", kServerName}, {"title", "ILMR toolchain"}, {"version", ILMR_MCP_VERSION}}},
          {"instructions",
           "ILMR is a task language for mobile robots. Write a task, check it with check_task "
           "(fix every error it reports: ids, ranges and fix-its), see what it does with "
           "simulate_task, and only then drive a robot: start_session, then feed lines (each is "
           "checked before it runs), status, stop / cont / break, end_session. Read "
           "ilmr://language and ilmr://catalog first, or get the write_task prompt."}};
}

std::optional<json> Server::Handle(Connection& c, const json& msg) {
  // (Not value("jsonrpc", ""): it throws when the member is there with
  // another type — `"jsonrpc": 3`, found by the fuzz target mcp.)
  if (!msg.is_object() || !msg.contains("jsonrpc") || msg["jsonrpc"] != "2.0")
    return RpcError(nullptr, rpc::kInvalidRequest,
                    msg.is_array() ? "batches are not supported (MCP 2025-06-18)"
                                   : "not a JSON-RPC 2.0 message object");
  const bool has_id = msg.contains("id");
  const json id = has_id ? msg["id"] : json(nullptr);
  if (has_id && !id.is_string() && !id.is_number_integer() && !id.is_number_unsigned())
    return RpcError(nullptr, rpc::kInvalidRequest, "`id` must be a string or an integer");
  if (!msg.contains("method")) {
    // A response to a request of ours: the server sends none, so ignore it.
    if (msg.contains("result") || msg.contains("error")) return std::nullopt;
    return RpcError(id, rpc::kInvalidRequest, "no `method`");
  }
  if (!msg["method"].is_string())
    return RpcError(id, rpc::kInvalidRequest, "`method` must be a string");
  const std::string method = msg["method"];
  json params = msg.value("params", json::object());
  if (!params.is_object()) {
    if (!has_id) return std::nullopt;
    return RpcError(id, rpc::kInvalidParams, "`params` must be an object");
  }
  if (!has_id) return std::nullopt;  // notifications: initialized, cancelled, …: nothing to do

  try {
    if (method == "initialize") {
      if (!params.contains("protocolVersion") || !params["protocolVersion"].is_string())
        return RpcError(id, rpc::kInvalidParams, "initialize needs `protocolVersion`");
      return Reply(id, Initialize(c, params));
    }
    if (method == "ping") return Reply(id, json::object());
    if (!c.initialized)
      return RpcError(id, rpc::kNotInitialized,
                      fmt::format("`{}` before `initialize`; initialize first", method));
    if (method == "tools/list") {
      json list = json::array();
      for (const Tool& t : tools_) {
        list.push_back({{"name", t.name},
                        {"title", t.title},
                        {"description", t.description},
                        {"inputSchema", t.input_schema},
                        {"outputSchema", t.output_schema},
                        {"annotations", t.annotations}});
      }
      return Reply(id, {{"tools", list}});
    }
    if (method == "tools/call") return Reply(id, CallTool(c, params));
    if (method == "resources/list") {
      json list = json::array();
      for (const Resource& r : resources_)
        list.push_back({{"uri", r.uri},
                        {"name", r.name},
                        {"title", r.title},
                        {"description", r.description},
                        {"mimeType", r.mime_type}});
      return Reply(id, {{"resources", list}});
    }
    if (method == "resources/templates/list")
      return Reply(id, {{"resourceTemplates", json::array()}});
    if (method == "resources/read") {
      if (!params.contains("uri") || !params["uri"].is_string())
        return RpcError(id, rpc::kInvalidParams, "resources/read needs `uri`");
      const std::string uri = params["uri"];
      auto r = std::find_if(resources_.begin(), resources_.end(),
                            [&](const Resource& x) { return x.uri == uri; });
      if (r == resources_.end())
        return RpcError(id, rpc::kResourceNotFound, fmt::format("no resource `{}`", uri),
                        {{"uri", uri}});
      json content{{"uri", r->uri}, {"mimeType", r->mime_type}};
      if (r->binary)
        content["blob"] = Base64(r->read());
      else
        content["text"] = r->read();
      return Reply(id, {{"contents", json::array({content})}});
    }
    if (method == "prompts/list") return Reply(id, {{"prompts", PromptList()}});
    if (method == "prompts/get") {
      if (!params.contains("name") || !params["name"].is_string())
        return RpcError(id, rpc::kInvalidParams, "prompts/get needs `name`");
      json args = params.value("arguments", json::object());
      if (!args.is_object())
        return RpcError(id, rpc::kInvalidParams, "`arguments` must be an object");
      std::string error;
      auto p = PromptGet(params["name"], args, opts_.data_dir, error);
      if (!error.empty()) return RpcError(id, rpc::kInvalidParams, error);
      if (!p)
        return RpcError(id, rpc::kInvalidParams,
                        fmt::format("no prompt `{}`; prompts/list has write_task",
                                    params["name"].get<std::string>()));
      return Reply(id, *p);
    }
    return RpcError(id, rpc::kMethodNotFound, fmt::format("no method `{}`", method));
  } catch (const ToolError& e) {
    return RpcError(id, rpc::kInvalidParams, e.message);
  } catch (const std::exception& e) {
    return RpcError(id, rpc::kInternalError, fmt::format("internal error: {}", e.what()));
  }
}

json Server::CallTool(Connection& c, const json& params) {
  if (!params.contains("name") || !params["name"].is_string())
    throw ToolError{"tools/call needs `name`"};
  const std::string name = params["name"];
  auto t =
      std::find_if(tools_.begin(), tools_.end(), [&](const Tool& x) { return x.name == name; });
  auto error_result = [](const std::string& message) {
    return json{{"content", json::array({{{"type", "text"}, {"text", message}}})},
                {"isError", true}};
  };
  if (t == tools_.end()) {
    std::string names;
    for (const Tool& x : tools_) names += (names.empty() ? "" : ", ") + x.name;
    throw ToolError{fmt::format("no tool `{}`; the tools are {}", name, names)};
  }
  json args = params.value("arguments", json::object());
  if (args.is_null()) args = json::object();
  std::string why = SchemaViolation(t->input_schema, args);
  if (!why.empty()) return error_result(fmt::format("{}: {}", name, why));
  try {
    ToolResult r = t->run(c, args);
    // A summary for a person, then the structured result as JSON text (for
    // clients that read only text), then images.
    json content = json::array();
    if (!r.text.empty()) content.push_back({{"type", "text"}, {"text", r.text}});
    content.push_back({{"type", "text"}, {"text", r.structured.dump()}});
    for (json& extra : r.extra_content) content.push_back(std::move(extra));
    return {{"content", content}, {"structuredContent", r.structured}, {"isError", false}};
  } catch (const ToolError& e) {
    return error_result(fmt::format("{}: {}", name, e.message));
  }
}

}  // namespace ilmr::mcp
