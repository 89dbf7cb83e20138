// ilmr-lsp: the ILMR language server, LSP 3.17 over stdin/stdout. Editors
// start it (VS Code through tools/lsp/vscode, Neovim through vim.lsp.start);
// it is not meant to be run by hand. The loop reads one frame at a time and,
// whenever no more input is waiting, lets the server analyse what changed.
#include <poll.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>

#include "tools/ilmrc_driver.h"
#include "tools/lsp/server.h"
#include "tools/lsp/transport.h"

namespace {

bool InputWaiting(int fd) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, 0) > 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "ilmr-lsp: the ILMR language server (LSP 3.17 over stdin/stdout).\n"
      "Started by an editor; diagnostics, hover, completion, signature help, go to\n"
      "definition, references, rename, symbols, folding and semantic tokens for .ilmr\n"
      "files. The robot model is the file's `// robot:` directive, else --robot (or\n"
      "the client's `robot` setting), else moro. See docs/EDITORS.md."};
  ilmr::lsp::Settings settings;
  settings.data_dir = ilmr::tools::DataDir();
  bool stdio = true;
  bool no_stdlib = false;
  app.add_flag("--stdio", stdio, "talk LSP over stdin/stdout (the default and only transport)");
  app.add_option(
      "--robot", settings.robot,
      "robot model for files without a `// robot:` directive (bundled name or ROBO.INI)");
  app.add_option("--skills", settings.skill_folders, "another skill folder (repeatable)")
      ->allow_extra_args(false);
  app.add_flag("--no-stdlib", no_stdlib, "do not load the bundled stdlib_skills/");
  app.set_version_flag("--version", std::string("ilmr-lsp ") + ILMR_LSP_VERSION);
  CLI11_PARSE(app, argc, argv);
  settings.stdlib = !no_stdlib;
  std::signal(SIGPIPE, SIG_IGN);

  ilmr::lsp::Transport transport(STDIN_FILENO, STDOUT_FILENO);
  bool peer_gone = false;
  ilmr::lsp::Server server(
      [&](const ilmr::lsp::Json& msg) {
        if (!transport.Write(msg.dump(-1, ' ', false, ilmr::lsp::Json::error_handler_t::replace))) {
          peer_gone = true;
        }
      },
      settings);
  while (!server.Exited() && !peer_gone) {
    if (!transport.Buffered() && !InputWaiting(STDIN_FILENO)) server.Idle();
    auto frame = transport.Read();
    if (!frame) return 1;  // the client went away without `exit`
    if (!frame->error.empty()) {
      server.BadFrame(frame->error);
      transport.Skip(frame->skip);
    } else {
      server.Handle(frame->body);
    }
  }
  return server.ExitCode();
}
