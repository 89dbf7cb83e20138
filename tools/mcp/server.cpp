// The MCP protocol core (server.h): lifecycle, tools, resources, prompts.
#include "tools/mcp/server.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tools/mcp/limits.h"

namespace ilmr::mcp {

namespace {

using rpc::Reply;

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
    return rpc::Error(nullptr, rpc::kTooLarge,
                      fmt::format("message is {} bytes long; the limit is {} "
                                  "(limits::kMaxMcpMessageBytes)",
                                  text.size(), limits::kMaxMcpMessageBytes));
  return Dispatch(c, rpc::Decode(text, kDialect));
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
  return Dispatch(c, rpc::Validate(msg, kDialect));
}

std::optional<json> Server::Dispatch(Connection& c, const rpc::Message& m) {
  if (m.kind == rpc::Message::Kind::kInvalid) {
    if (m.body.is_null()) return std::nullopt;
    return m.body;
  }
  // Responses (the server sends no requests) and notifications
  // (initialized, cancelled, …): nothing to do, nothing to answer.
  if (m.kind != rpc::Message::Kind::kRequest) return std::nullopt;
  const json& id = m.id;
  const std::string& method = m.method;
  const json& params = m.params;

  try {
    if (method == "initialize") {
      if (!params.contains("protocolVersion") || !params["protocolVersion"].is_string())
        return rpc::Error(id, rpc::kInvalidParams, "initialize needs `protocolVersion`");
      return Reply(id, Initialize(c, params));
    }
    if (method == "ping") return Reply(id, json::object());
    if (!c.initialized)
      return rpc::Error(id, rpc::kNotInitialized,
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
        return rpc::Error(id, rpc::kInvalidParams, "resources/read needs `uri`");
      const std::string uri = params["uri"];
      auto r = std::find_if(resources_.begin(), resources_.end(),
                            [&](const Resource& x) { return x.uri == uri; });
      if (r == resources_.end())
        return rpc::Error(id, rpc::kResourceNotFound, fmt::format("no resource `{}`", uri),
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
        return rpc::Error(id, rpc::kInvalidParams, "prompts/get needs `name`");
      json args = params.value("arguments", json::object());
      if (!args.is_object())
        return rpc::Error(id, rpc::kInvalidParams, "`arguments` must be an object");
      std::string error;
      auto p = PromptGet(params["name"], args, opts_.data_dir, error);
      if (!error.empty()) return rpc::Error(id, rpc::kInvalidParams, error);
      if (!p)
        return rpc::Error(id, rpc::kInvalidParams,
                          fmt::format("no prompt `{}`; prompts/list has write_task",
                                      params["name"].get<std::string>()));
      return Reply(id, *p);
    }
    return rpc::MethodNotFound(id, method);
  } catch (const ToolError& e) {
    return rpc::Error(id, rpc::kInvalidParams, e.message);
  } catch (const std::exception& e) {
    return rpc::Error(id, rpc::kInternalError, fmt::format("internal error: {}", e.what()));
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
