// Addresses and sockets for JSON-RPC (socket.h).
#include "tools/rpc/socket.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>

namespace ilmr::rpc {

namespace {

using AddrInfo = std::unique_ptr<addrinfo, decltype(&freeaddrinfo)>;

sockaddr_un UnixAddr(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return addr;
}

AddrInfo Resolve(const Address& a, int flags) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = flags | AI_NUMERICSERV;
  addrinfo* res = nullptr;
  if (getaddrinfo(a.host.c_str(), a.port.c_str(), &hints, &res) != 0) res = nullptr;
  return AddrInfo(res, &freeaddrinfo);
}

int Fail(std::string& error, std::string message, int fd = -1) {
  if (fd >= 0) close(fd);
  error = std::move(message);
  return -1;
}

// A socket file nobody answers on is a leftover of an earlier run: removed.
// False when a live server answers on it.
bool ClearStaleSocket(const std::string& path) {
  struct stat st {};
  if (lstat(path.c_str(), &st) != 0 || !S_ISSOCK(st.st_mode)) return true;
  sockaddr_un addr = UnixAddr(path);
  int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  bool live = connect(probe, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  close(probe);
  if (live) return false;
  unlink(path.c_str());
  return true;
}

int ListenUnix(const Address& a, std::string& error, const ListenOptions& opts) {
  if (!ClearStaleSocket(a.path))
    return Fail(error, fmt::format("`{}` is in use by another server", a.path));
  sockaddr_un addr = UnixAddr(a.path);
  int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  mode_t old = umask(0177);  // the socket file: owner only
  int rc = bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  umask(old);
  if (fd < 0 || rc != 0 || listen(fd, opts.backlog) != 0)
    return Fail(error, fmt::format("cannot listen on `{}`: {}", a.path, strerror(errno)), fd);
  return fd;
}

int ListenTcp(const Address& a, std::string& error, const ListenOptions& opts) {
  AddrInfo res = Resolve(a, AI_PASSIVE);
  if (!res) return Fail(error, fmt::format("bad address `{}`", a.text));
  int fd = socket(res->ai_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (fd < 0 || bind(fd, res->ai_addr, res->ai_addrlen) != 0 || listen(fd, opts.backlog) != 0)
    return Fail(error, fmt::format("cannot listen on `{}`: {}", a.text, strerror(errno)), fd);
  return fd;
}

int ConnectTcp(const Address& a, std::string& error, const ConnectOptions& opts) {
  AddrInfo res = Resolve(a, opts.loopback_only ? AI_NUMERICHOST : 0);
  if (!res)
    return Fail(error,
                opts.loopback_only
                    ? fmt::format("bad address `{}`: a numeric loopback host and port", a.text)
                    : fmt::format("bad address `{}`", a.text));
  if (opts.loopback_only && !IsLoopback(res->ai_addr))
    return Fail(
        error, fmt::format("`{}` is not a loopback address; only this machine is reached", a.text));
  int fd = socket(res->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0 || connect(fd, res->ai_addr, res->ai_addrlen) != 0)
    return Fail(error, fmt::format("cannot connect to `{}`: {}", a.text, strerror(errno)), fd);
  NoDelay(fd);
  return fd;
}

}  // namespace

std::optional<Address> ParseAddress(std::string_view text, std::string& error) {
  Address a;
  a.text = std::string(text);
  if (text.starts_with("unix:")) {
    a.kind = Address::Kind::kUnix;
    a.path = std::string(text.substr(5));
    if (a.path.empty() || a.path.size() >= sizeof(sockaddr_un{}.sun_path))
      return error = fmt::format("bad unix socket path `{}`", a.path), std::nullopt;
    return a;
  }
  if (!text.starts_with("tcp:"))
    return error = fmt::format("bad address `{}`: expected unix:PATH or tcp:HOST:PORT", text),
           std::nullopt;
  a.kind = Address::Kind::kTcp;
  std::string_view rest = text.substr(4);
  const size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos)
    return error = fmt::format("bad address `{}`: expected tcp:HOST:PORT", text), std::nullopt;
  a.host = colon == 0 ? "127.0.0.1" : std::string(rest.substr(0, colon));
  a.port = std::string(rest.substr(colon + 1));
  if (a.host.size() >= 2 && a.host.front() == '[' && a.host.back() == ']')
    a.host = a.host.substr(1, a.host.size() - 2);
  if (a.port.empty() || !std::all_of(a.port.begin(), a.port.end(), ::isdigit))
    return error = fmt::format("bad address `{}`: the port must be a number", text), std::nullopt;
  return a;
}

int Listen(const Address& a, std::string& error, ListenOptions opts) {
  return a.kind == Address::Kind::kUnix ? ListenUnix(a, error, opts) : ListenTcp(a, error, opts);
}

int BoundPort(int fd) {
  sockaddr_storage bound{};
  socklen_t len = sizeof bound;
  if (getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len) != 0) return -1;
  if (bound.ss_family == AF_INET6) return ntohs(reinterpret_cast<sockaddr_in6*>(&bound)->sin6_port);
  if (bound.ss_family == AF_INET) return ntohs(reinterpret_cast<sockaddr_in*>(&bound)->sin_port);
  return -1;
}

int Accept(int listen_fd) {
  for (;;) {
    int fd = accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd >= 0) {
      NoDelay(fd);
      return fd;
    }
    // A client that gave up between poll and accept: try the next.
    if (errno != ECONNABORTED && errno != EINTR) return -1;
  }
}

int Connect(const Address& a, std::string& error, ConnectOptions opts) {
  int fd = -1;
  if (a.kind == Address::Kind::kTcp) {
    fd = ConnectTcp(a, error, opts);
  } else {
    sockaddr_un addr = UnixAddr(a.path);
    fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0 || connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
      return Fail(error, fmt::format("cannot connect to `{}`: {}", a.text, strerror(errno)), fd);
  }
  if (fd >= 0 && !SetNonBlocking(fd))
    return Fail(error, fmt::format("cannot use `{}`: {}", a.text, strerror(errno)), fd);
  return fd;
}

bool SetNonBlocking(int fd) {
  int flags = fcntl(fd, F_GETFL, 0);
  return flags >= 0 && fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0 &&
         fcntl(fd, F_SETFD, FD_CLOEXEC) == 0;
}

bool NoDelay(int fd) {
  int one = 1;
  return setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one) == 0;
}

bool IsLoopback(const sockaddr* addr) {
  if (addr->sa_family == AF_INET)
    return (ntohl(reinterpret_cast<const sockaddr_in*>(addr)->sin_addr.s_addr) >> 24) == 127;
  if (addr->sa_family == AF_INET6)
    return IN6_IS_ADDR_LOOPBACK(&reinterpret_cast<const sockaddr_in6*>(addr)->sin6_addr);
  return false;
}

}  // namespace ilmr::rpc
