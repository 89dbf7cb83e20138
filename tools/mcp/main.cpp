// ilmr-mcp: the Model Context Protocol server of the ILMR toolchain, for LLM
// agents and planners (docs/MCP.md).
//   ilmr-mcp                         stdio (a client starts it as a subprocess)
//   ilmr-mcp --http 127.0.0.1:PORT   Streamable HTTP on loopback, POST /mcp
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "tools/cli_checks.h"
#include "tools/ilmrc_driver.h"
#include "tools/mcp/limits.h"
#include "tools/mcp/server.h"
#include "tools/mcp/transports.h"

int main(int argc, char** argv) {
  using namespace ilmr;
  CLI::App app{fmt::format(
      "ilmr-mcp: a Model Context Protocol server (revision 2025-06-18; also 2025-11-25 and "
      "2025-03-26) that lets an LLM agent check, explain, simulate and drive ILMR tasks.\n"
      "Tools: check_task, explain_diagnostic, simulate_task, start_session, feed, status, stop, "
      "cont, break, end_session.\n"
      "Resources: ilmr://language, ilmr://catalog, ilmr://robots/NAME, ilmr://worlds/NAME (and "
      "/plot), ilmr://skills (and /NAME). Prompt: write_task.\n"
      "Without --http it serves stdio: one JSON-RPC message per line; the client starting it "
      "as a subprocess is the usual set-up (docs/MCP.md shows a client configuration).\n"
      "Live sessions drive the simulated robot in real time (or, with start_session's "
      "`attach`, the robot of an `ilmr-run --listen` on this machine). A session's robot is\n"
      "brought to a controlled stop when no call comes for --silence-timeout seconds, and "
      "stopped and ended when its client disconnects (end of stdin, HTTP DELETE or idle "
      "expiry)\n"
      "or on SIGINT/SIGTERM. Limits: {} live sessions, {} HTTP clients, task text {} bytes, "
      "message {} bytes, {} s of simulated time per simulate_task, {} s per live session.\n"
      "Robots and worlds are the bundled ones only: ilmr-mcp reads no model, world or task file "
      "an agent names (the one file it reads is `attach`'s token_file, sent only to that "
      "loopback ilmr-run).\n"
      "Exit status: 0 after a clean end, 2 usage errors or when HTTP cannot listen.",
      limits::kMaxMcpLiveSessions, limits::kMaxMcpClients, limits::kMaxMcpTaskBytes,
      limits::kMaxMcpMessageBytes, limits::kMaxMcpSimTime, limits::kMaxMcpSessionTime)};
  app.set_version_flag("--version", std::string("ilmr-mcp ") + ILMR_MCP_VERSION);
  std::string http;
  app.add_option("--http", http,
                 "serve Streamable HTTP on HOST:PORT instead of stdio; HOST must be loopback "
                 "(127.0.0.1, ::1, localhost); PORT 0 picks a free one (the banner on stderr "
                 "says which)");
  mcp::ServerOptions opts;
  app.add_option("--silence-timeout", opts.live.silence_timeout,
                 fmt::format("seconds without a call on a live session before its robot is "
                             "brought to a controlled stop (default {}, at most {})",
                             limits::kMcpSilenceS, limits::kMaxMcpSilenceS))
      ->check(tools::FiniteNumber(0.05, limits::kMaxMcpSilenceS));
  mcp::HttpOptions hopts;
  app.add_option("--idle-timeout", hopts.idle_timeout,
                 "HTTP: seconds without a request before an MCP session ends (its live "
                 "sessions stop and end); default 600")
      ->check(tools::FiniteNumber(1, 86400));
  CLI11_PARSE(app, argc, argv);

  std::string error;
  if (!http.empty() && !mcp::ParseHttpAddress(http, hopts, error)) {
    std::cerr << "ilmr-mcp: --http " << error << '\n';
    return 2;
  }
  mcp::BlockStopSignals();
  opts.data_dir = tools::DataDir();
  mcp::Server server(opts);
  return http.empty() ? mcp::ServeStdio(server, std::cerr)
                      : mcp::ServeHttp(server, hopts, std::cerr);
}
