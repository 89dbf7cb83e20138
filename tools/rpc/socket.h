// The sockets JSON-RPC goes over between ILMR processes: an address
// (`unix:PATH` or `tcp:HOST:PORT`) read once, and listening, accepting and
// connecting on it. Every descriptor made here is close-on-exec and
// non-blocking (a server on the robot's thread must never wait on a
// client), and a TCP stream has TCP_NODELAY (one short message per call:
// Nagle's delay would sit on each reply). Errors are values: -1 with
// `error` set, worded as STYLE.md's diagnostics are.
#pragma once

#include <sys/socket.h>

#include <optional>
#include <string>
#include <string_view>

namespace ilmr::rpc {

struct Address {
  enum class Kind { kUnix, kTcp };
  Kind kind = Kind::kUnix;
  std::string text;  // as given, for messages
  std::string path;  // kUnix
  std::string host;  // kTcp: 127.0.0.1 when not given; [v6] loses its brackets
  std::string port;  // kTcp: digits (0: any free port, for Listen)
};

// `unix:PATH` (PATH fits sockaddr_un) or `tcp:HOST:PORT`; nullopt with
// `error` set otherwise.
std::optional<Address> ParseAddress(std::string_view text, std::string& error);

struct ListenOptions {
  int backlog = 16;
};
// A listening socket on `a`. Unix: the socket file is made owner-only
// (0600); a file left by an earlier run (nobody answers on it) is replaced,
// one a live server answers on is refused. TCP: SO_REUSEADDR; the host may
// be a name.
int Listen(const Address& a, std::string& error, ListenOptions opts = {});
// The port a TCP socket is bound to (Listen with port 0 picks one).
int BoundPort(int fd);
// A waiting client of `listen_fd` (non-blocking, close-on-exec, TCP_NODELAY
// on TCP), or -1 when none is waiting.
int Accept(int listen_fd);

struct ConnectOptions {
  // TCP: only a numeric loopback host (127.0.0.0/8, ::1) is reached.
  bool loopback_only = false;
};
// A connected socket to `a` (the connect itself blocks; the socket is then
// non-blocking), or -1 with `error` set.
int Connect(const Address& a, std::string& error, ConnectOptions opts = {});

// O_NONBLOCK and FD_CLOEXEC on `fd`; false when fcntl fails.
bool SetNonBlocking(int fd);
// TCP_NODELAY on `fd` (a no-op failure on a Unix socket).
bool NoDelay(int fd);
// True for an IPv4 127.0.0.0/8 or IPv6 ::1 address.
bool IsLoopback(const sockaddr* addr);

}  // namespace ilmr::rpc
