// The REPL of `ilmr-run --live`. On a terminal: libedit (line editing,
// history, completion of command names, keywords, variables and skills from
// the catalog and the running program); without one: lines from standard
// input, so a session can be scripted. Every line gets its answer at once:
// accepted, held (an open if/while/check waits for its end) or rejected with
// the checker's `line:col: error: … [Id]`. `stop`, `cont`, `break`,
// `break(name)` act at once; `:status`, `:help`, `:quit` are the REPL's own.
#pragma once

#include <cstdio>
#include <string>

#include "tools/live/live_robot.h"

namespace ilmr::live {

class Repl {
 public:
  // `tty`: standard input is a terminal (libedit); else plain lines.
  Repl(LiveRobot& robot, bool tty);
  ~Repl();
  Repl(const Repl&) = delete;
  Repl& operator=(const Repl&) = delete;

  int Fd() const { return 0; }
  // Standard input is readable.
  void OnReadable();
  // `:quit`, end of input on a terminal (Ctrl-D), or Ctrl-C.
  bool QuitRequested() const { return quit_; }
  void RequestQuit() { quit_ = true; }
  // End of scripted input: the host lets what runs finish, then quits.
  bool InputEnded() const { return eof_; }
  // A message between the user's typing (events, the host's notes).
  void Print(const std::string& text);
  // The answer to one line (also used for the banner and :status).
  void HandleLine(const std::string& line);
  // The `:status` text.
  std::string StatusText() const;

 private:
  void OnEvent(const Event& e);
  void ReadPlain();
  void UpdatePrompt();

  LiveRobot& robot_;
  bool tty_;
  bool quit_ = false;
  bool eof_ = false;
  std::string partial_;  // plain mode: bytes of an unfinished line
  int listener_ = 0;
  int line_no_ = 0;
};

}  // namespace ilmr::live
