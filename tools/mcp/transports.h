// ilmr-mcp's two transports (MCP 2025-06-18 "Transports"):
//   - stdio: one JSON-RPC message per line on standard input, answers one
//     per line on standard output, logging on standard error; a line over
//     limits::kMaxMcpMessageBytes is answered with an error and skipped in
//     bounded chunks. End of input is the client disconnecting: its live
//     sessions stop (controlled) and end, and the server exits.
//   - Streamable HTTP (cpp-httplib): one endpoint, POST /mcp, on a loopback
//     address only. `initialize` opens a session named by the
//     `Mcp-Session-Id` header of its answer; every later request carries it
//     (400 without it, 404 for one that is unknown or ended); a request is
//     answered with application/json, a notification or response with 202;
//     DELETE /mcp ends the session (its live sessions stop and end); GET
//     /mcp is 405 (this server sends no messages of its own). A request whose
//     `Origin` is not a loopback origin is refused with 403 (DNS rebinding);
//     an `MCP-Protocol-Version` this server does not speak gets 400; a body
//     over the message limit 413; at most limits::kMaxMcpClients sessions
//     (when full, the least recently used one without a live session ends;
//     when all have one, 503), one silent for `idle_timeout` seconds is ended.
// Both end on SIGINT or SIGTERM the same way: every live session is brought
// to a controlled stop first.
#pragma once

#include <iosfwd>
#include <string>

#include "tools/mcp/server.h"

namespace ilmr::mcp {

// Blocks SIGINT and SIGTERM in the calling thread (and the threads it
// starts afterwards), so the transports can wait for them; call first in main.
void BlockStopSignals();

// Serves stdin/stdout until end of input or a stop signal; the exit status.
int ServeStdio(Server& server, std::ostream& log);

struct HttpOptions {
  std::string host = "127.0.0.1";  // a loopback address
  int port = 0;                    // 0: any free port (the banner says which)
  double idle_timeout = 600;       // s without a request before a session ends
};
// `--http HOST:PORT`: the options, or an error.
bool ParseHttpAddress(const std::string& text, HttpOptions& out, std::string& error);
// True for 127.0.0.0/8, ::1 and `localhost`.
bool IsLoopbackHost(const std::string& host);
// True when an Origin header value is one a local client sends
// (http(s)://localhost, 127.x.y.z or [::1], any port) or `null`-less empty.
bool IsLoopbackOrigin(const std::string& origin);

// Serves Streamable HTTP until a stop signal; the exit status. Prints
// `ilmr-mcp: listening on http://HOST:PORT/mcp` to `log` once it listens.
int ServeHttp(Server& server, const HttpOptions& opts, std::ostream& log);

}  // namespace ilmr::mcp
