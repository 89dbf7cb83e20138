// Fuzz target `lsp`: bytes from an editor → ilmr-lsp's server
// (tools/lsp/server.h), the way main.cpp drives it. The first byte picks
// the mode: even, the rest is a byte stream read through the LSP base
// protocol (Content-Length frames, tools/lsp/transport.h) from a pipe; odd,
// each line of the rest is one message body handed to Server::Handle. In
// both, unless bit 1 of the first byte is set, an `initialize` request goes
// first so the fuzzer reaches the requests behind it; Idle() (analysis and
// pushed diagnostics) runs whenever no input is waiting, as in main.cpp.
// Properties: never a crash, hang or uncaught exception; every message the
// server sends is a JSON-RPC 2.0 object; no handler fails with anything but
// its own error reply or a JSON type error (bad parameters): the server's
// guards for other exceptions (an "internal error" log, a -32603 reply)
// are never reached.
#include <fcntl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_stack.h"
#include "tools/ilmrc_driver.h"
#include "tools/lsp/server.h"
#include "tools/lsp/transport.h"

namespace {

using ilmr::fuzz::Violation;
using ilmr::lsp::Json;

constexpr std::string_view kInitialize =
    R"({"jsonrpc":"2.0","id":0,"method":"initialize","params":{"capabilities":{},"rootUri":"file:///tmp/ilmr-fuzz"}})";

void Check(const Json& m) {
  if (!m.is_object() || m.value("jsonrpc", "") != "2.0")
    Violation("the server sent a message that is no JSON-RPC 2.0 object: " + m.dump());
  if (m.contains("error") && m["error"].value("code", 0) == ilmr::lsp::kInternalError)
    Violation("a request failed inside its handler: " + m.dump());
  if (m.value("method", "") == "window/logMessage" ||
      m.value("method", "") == "window/showMessage") {
    const std::string text = m["params"].value("message", "");
    // The server's own guard line (tools/lsp/server.cpp); a logged method
    // name that happens to hold the words is not it.
    if (text.rfind("ilmr-lsp: internal error:", 0) == 0)
      Violation("a handler threw out of the server: " + text);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ilmr;
  if (size == 0 || size > 16384) return 0;
  lsp::Settings settings;
  settings.data_dir = tools::DataDir();
  settings.stdlib = true;
  lsp::Server server([](const Json& m) { Check(m); }, settings);
  if ((data[0] & 2) == 0) server.Handle(kInitialize);
  std::string_view rest(reinterpret_cast<const char*>(data + 1), size - 1);
  if (data[0] & 1) {
    while (!rest.empty() && !server.Exited()) {
      const size_t nl = rest.find('\n');
      server.Handle(rest.substr(0, nl));
      server.Idle();
      rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    }
    return 0;
  }
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) Violation("no pipe");
  // The input fits the pipe's buffer (64 KiB), so one write never blocks.
  if (::write(p[1], rest.data(), rest.size()) != static_cast<ssize_t>(rest.size()))
    Violation("short write to the pipe");
  ::close(p[1]);
  int out = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  lsp::Transport transport(p[0], out);
  while (!server.Exited()) {
    if (!transport.Buffered()) server.Idle();
    auto frame = transport.Read();
    if (!frame) break;
    if (!frame->error.empty()) {
      server.BadFrame(frame->error);
      transport.Skip(frame->skip);
    } else {
      server.Handle(frame->body);
    }
  }
  server.Idle();
  ::close(p[0]);
  ::close(out);
  return 0;
}
