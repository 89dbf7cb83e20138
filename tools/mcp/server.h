// ilmr-mcp's protocol core: the Model Context Protocol (revision 2025-06-18,
// also 2025-11-25 and 2025-03-26 when a client asks for them) over JSON-RPC
// 2.0, independent of the transport. The stdio loop and the Streamable HTTP
// endpoint (transports.h) hand it one parsed message at a time and send back
// what it returns. JSON goes through nlohmann-json.
//
// What it serves (docs/MCP.md lists each with its schema):
//   - tools (tools.cpp): check_task and explain_diagnostic (the compile
//     pipeline's checker and the diagnostic registry), simulate_task (the
//     run session `ilmr-run` uses), and start_session / feed / status / stop
//     / cont / break / end_session on a live robot (live.h);
//   - resources (content.cpp): the language reference and the command
//     catalog (generated from the catalog), each bundled robot model, each
//     bundled world with its plot, the skill library;
//   - the prompt write_task (content.cpp).
// Every tool's arguments are checked against its input schema before it
// runs; an argument an agent gets wrong is a tool error (isError) naming it,
// a message that is not JSON-RPC is a protocol error; nothing crashes.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tools/mcp/live.h"
#include "tools/random_hex.h"
#include "tools/rpc/rpc.h"

namespace ilmr::mcp {

using json = nlohmann::json;

// The protocol revisions served, newest first; an initialize asking for
// another gets the newest.
inline constexpr std::string_view kProtocolVersions[] = {"2025-11-25", "2025-06-18", "2025-03-26"};
inline constexpr std::string_view kServerName = "ilmr-mcp";

// JSON-RPC as MCP speaks it: an id is never null (MCP 2025-06-18), params
// an object; the codes are rpc::kCodes (tools/rpc/codes.def).
inline constexpr rpc::Dialect kDialect{.null_id = false, .array_params = false, .framing_hint = {}};

struct ServerOptions {
  LiveOptions live;  // live sessions: silence timeout, limits
  // The folder of the bundled data (docs/, stdlib_skills/): tools::DataDir().
  std::string data_dir;
};

// One client: stdio has one for the process; HTTP one per Mcp-Session-Id.
struct Connection {
  std::string id;            // owner of its live sessions
  bool initialized = false;  // `initialize` answered
  std::string protocol_version;
  json client_info;
};

// A tool: its name, what it does, its schemas and what runs it. The
// handler gets arguments already checked against input_schema and returns
// the structured result (conforming to output_schema) or throws ToolError.
struct ToolError {
  std::string message;
};
struct ToolResult {
  json structured;
  std::vector<json> extra_content;  // e.g. the plot as an image
  std::string text;                 // the text content (default: structured as JSON)
};
struct Tool {
  std::string name;
  std::string title;
  std::string description;
  json input_schema;
  json output_schema;
  json annotations;
  std::function<ToolResult(Connection&, const json&)> run;
};

// A resource (content.cpp): text or binary (base64 in `blob`).
struct Resource {
  std::string uri;
  std::string name;
  std::string title;
  std::string description;
  std::string mime_type;
  std::function<std::string()> read;  // the text, or the bytes of a blob
  bool binary = false;
};

class Server {
 public:
  explicit Server(ServerOptions opts);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // One JSON-RPC message; the reply for a request, nullopt for a
  // notification or a response. Thread-safe (HTTP serves clients at once).
  std::optional<json> Handle(Connection& c, const json& msg);
  // The same from text: a parse error or an oversized message gets an
  // error reply with a null id.
  std::optional<json> HandleText(Connection& c, std::string_view text);
  // The client has gone (stdio closed, HTTP session deleted or expired):
  // its live sessions come to a controlled stop and end.
  void Disconnected(Connection& c);

  const std::vector<Tool>& Tools() const { return tools_; }
  const std::vector<Resource>& Resources() const { return resources_; }
  LiveSessions& Live() { return *live_; }
  const ServerOptions& Options() const { return opts_; }

 private:
  // A message Validate (or Decode) has read: the reply, if any.
  std::optional<json> Dispatch(Connection& c, const rpc::Message& m);
  json Initialize(Connection& c, const json& params);
  json CallTool(Connection& c, const json& params);
  json ReadResource(const json& params);
  json GetPrompt(const json& params);

  ServerOptions opts_;
  std::unique_ptr<LiveSessions> live_;
  std::vector<Tool> tools_;
  std::vector<Resource> resources_;
};

// The tools (tools.cpp) and the resources and prompt (content.cpp).
std::vector<Tool> MakeTools(Server& server);
std::vector<Resource> MakeResources(const std::string& data_dir);
json PromptList();
// prompts/get: the messages, or nullopt for an unknown prompt; `error` set
// for bad arguments.
std::optional<json> PromptGet(const std::string& name, const json& args,
                              const std::string& data_dir, std::string& error);
// A bundled robot model and world as the resources give them (null when
// the name is not bundled), and a world's plot (SVG).
json RobotJson(std::string_view name);
json WorldJson(std::string_view name);
std::string WorldPlot(std::string_view name);

// Checks `value` against the subset of JSON Schema the tools' schemas use
// (type, properties, required, additionalProperties, enum, minimum,
// maximum, minLength, maxLength, items, maxItems); empty when it conforms,
// else what is wrong, naming the path (`arguments.seed: …`).
std::string SchemaViolation(const json& schema, const json& value,
                            const std::string& path = "arguments");

// `bytes` random bytes (getrandom) in hex: session ids (tools/random_hex.h).
using tools::RandomHex;
// Base64 (RFC 4648, with padding) of bytes: image content and blobs.
std::string Base64(std::string_view bytes);

}  // namespace ilmr::mcp
