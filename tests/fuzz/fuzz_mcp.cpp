// Fuzz target `mcp`: lines from an agent → ilmr-mcp's JSON-RPC core
// (tools/mcp/server.h), as the stdio transport hands them over
// (Server::HandleText per line; transports.cpp), on one connection per
// input. Unless the first byte is odd, an `initialize` goes first so the
// fuzzer reaches tools/call, resources/read and prompts/get behind it.
// What the target leaves out, because it is fuzzed elsewhere or would only
// measure the wall clock: the live-session tools (start_session … end_session:
// the `link` target fuzzes the live robot's planner link) are skipped, and
// simulate_task's max_time is capped at 20 simulated seconds (the `run`
// target runs sources on the simulator).
// Properties: never a crash, hang or uncaught exception out of HandleText;
// every reply is a JSON-RPC 2.0 object with an id and a result or an error,
// and serialises as the stdio transport writes it (json::dump, strict UTF-8).
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "fuzz_stack.h"
#include "tools/ilmrc_driver.h"
#include "tools/mcp/server.h"

namespace {

using ilmr::fuzz::Violation;
using nlohmann::json;

constexpr std::string_view kInitialize =
    R"({"jsonrpc":"2.0","id":0,"method":"initialize","params":{"protocolVersion":"2025-06-18","capabilities":{},"clientInfo":{"name":"fuzz","version":"1"}}})";

bool LiveTool(const std::string& name) {
  return name == "start_session" || name == "feed" || name == "status" || name == "stop" ||
         name == "cont" || name == "break" || name == "end_session";
}

void Check(const std::optional<json>& reply) {
  if (!reply) return;
  std::string text;
  try {
    text = reply->dump();
  } catch (const std::exception& e) {
    Violation(std::string("a reply the stdio transport cannot write: ") + e.what());
  }
  if (!reply->is_object() || !reply->contains("jsonrpc") || (*reply)["jsonrpc"] != "2.0")
    Violation("a reply that is no JSON-RPC 2.0 object: " + text);
  if (!reply->contains("id")) Violation("a reply without an id: " + text);
  if (reply->contains("result") == reply->contains("error"))
    Violation("a reply without exactly one of result and error: " + text);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilmr;
  if (size == 0 || size > 16384) return 0;
  static mcp::Server* server = [] {
    mcp::ServerOptions opts;
    opts.data_dir = tools::DataDir();
    return new mcp::Server(opts);
  }();
  static uint64_t serial = 0;
  mcp::Connection conn;
  conn.id = "fuzz-" + std::to_string(++serial);
  if ((data[0] & 1) == 0) Check(server->HandleText(conn, kInitialize));
  std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  while (!rest.empty()) {
    const size_t nl = rest.find('\n');
    std::string line(rest.substr(0, nl));
    rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    json msg = json::parse(line, nullptr, false);
    if (msg.is_object() && msg.contains("method") && msg["method"] == "tools/call" &&
        msg.contains("params") && msg["params"].is_object()) {
      json& params = msg["params"];
      if (params.contains("name") && params["name"].is_string() &&
          LiveTool(params["name"].get<std::string>()))
        continue;
      if (params.contains("arguments") && params["arguments"].is_object()) {
        json& args = params["arguments"];
        if (!args.contains("max_time") || !args["max_time"].is_number() ||
            args["max_time"].get<double>() > 20)
          args["max_time"] = 20;
      }
      Check(server->Handle(conn, msg));
      continue;
    }
    Check(server->HandleText(conn, line));
  }
  server->Disconnected(conn);
  return 0;
}
