// Addresses and sockets (tools/rpc/socket.h): a Unix socket in a TempDir
// and loopback TCP on a port the kernel picks; every wait is a bounded poll.
#include "tools/rpc/socket.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "tests/common/temp_dir.h"

namespace ilmr::rpc {
namespace {

// A client of `listen_fd`, accepted within a second (-1 if none came).
int AcceptWithin(int listen_fd) {
  pollfd p{listen_fd, POLLIN, 0};
  if (poll(&p, 1, 1000) != 1) return -1;
  return Accept(listen_fd);
}

bool NonBlockingAndCloseOnExec(int fd) {
  return (fcntl(fd, F_GETFL) & O_NONBLOCK) != 0 && (fcntl(fd, F_GETFD) & FD_CLOEXEC) != 0;
}

bool HasNoDelay(int fd) {
  int on = 0;
  socklen_t len = sizeof on;
  return getsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, &len) == 0 && on != 0;
}

// Sends `text` one way and reads it back on the other within a second.
std::string RoundTrip(int from, int to, const std::string& text) {
  EXPECT_EQ(send(from, text.data(), text.size(), MSG_NOSIGNAL), static_cast<ssize_t>(text.size()));
  pollfd p{to, POLLIN, 0};
  if (poll(&p, 1, 1000) != 1) return {};
  char buf[256];
  ssize_t n = recv(to, buf, sizeof buf, 0);
  return n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
}

TEST(Address, UnixAndTcpForms) {
  std::string error;
  auto u = ParseAddress("unix:/run/x.sock", error);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->kind, Address::Kind::kUnix);
  EXPECT_EQ(u->path, "/run/x.sock");
  auto t = ParseAddress("tcp:127.0.0.1:7000", error);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->kind, Address::Kind::kTcp);
  EXPECT_EQ(t->host, "127.0.0.1");
  EXPECT_EQ(t->port, "7000");
  EXPECT_EQ(ParseAddress("tcp::0", error)->host, "127.0.0.1");
  EXPECT_EQ(ParseAddress("tcp:[::1]:80", error)->host, "::1");
}

TEST(Address, EachBadFormSaysWhatWasExpected) {
  const std::pair<const char*, const char*> cases[] = {
      {"unix:", "bad unix socket path ``"},
      {"ssh:robot", "bad address `ssh:robot`: expected unix:PATH or tcp:HOST:PORT"},
      {"tcp:7000", "bad address `tcp:7000`: expected tcp:HOST:PORT"},
      {"tcp:h:", "bad address `tcp:h:`: the port must be a number"},
      {"tcp:h:http", "bad address `tcp:h:http`: the port must be a number"},
  };
  for (const auto& [text, message] : cases) {
    std::string error;
    EXPECT_FALSE(ParseAddress(text, error)) << text;
    EXPECT_EQ(error, message);
  }
  std::string error;
  EXPECT_FALSE(ParseAddress("unix:" + std::string(200, 'x'), error));
}

TEST(Socket, UnixListenIsOwnerOnlyAndTalksBothWays) {
  test::TempDir dir("ilmr-rpc");
  std::string error;
  auto a = ParseAddress("unix:" + dir.File("s.sock"), error);
  ASSERT_TRUE(a) << error;
  int l = Listen(*a, error);
  ASSERT_GE(l, 0) << error;
  EXPECT_TRUE(NonBlockingAndCloseOnExec(l));
  struct stat st {};
  ASSERT_EQ(stat(a->path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600);
  EXPECT_EQ(Accept(l), -1);  // nobody waiting: no block
  int c = Connect(*a, error);
  ASSERT_GE(c, 0) << error;
  EXPECT_TRUE(NonBlockingAndCloseOnExec(c));
  int s = AcceptWithin(l);
  ASSERT_GE(s, 0);
  EXPECT_TRUE(NonBlockingAndCloseOnExec(s));
  EXPECT_EQ(RoundTrip(c, s, "ping\n"), "ping\n");
  EXPECT_EQ(RoundTrip(s, c, "pong\n"), "pong\n");
  // A live server's socket is not taken over.
  EXPECT_EQ(Listen(*a, error), -1);
  EXPECT_EQ(error, "`" + a->path + "` is in use by another server");
  close(s);
  close(c);
  close(l);
  // One nobody answers on (a crashed run's) is replaced.
  error.clear();
  l = Listen(*a, error);
  EXPECT_GE(l, 0) << error;
  close(l);
  unlink(a->path.c_str());
}

TEST(Socket, LoopbackTcpHasNoDelayOnBothEnds) {
  std::string error;
  auto a = ParseAddress("tcp:127.0.0.1:0", error);
  ASSERT_TRUE(a);
  int l = Listen(*a, error);
  ASSERT_GE(l, 0) << error;
  const int port = BoundPort(l);
  ASSERT_GT(port, 0);
  auto to = ParseAddress("tcp:127.0.0.1:" + std::to_string(port), error);
  int c = Connect(*to, error, ConnectOptions{true});
  ASSERT_GE(c, 0) << error;
  int s = AcceptWithin(l);
  ASSERT_GE(s, 0);
  EXPECT_TRUE(HasNoDelay(c));
  EXPECT_TRUE(HasNoDelay(s));
  EXPECT_TRUE(NonBlockingAndCloseOnExec(c));
  EXPECT_TRUE(NonBlockingAndCloseOnExec(s));
  EXPECT_EQ(RoundTrip(c, s, "{}\n"), "{}\n");
  close(s);
  close(c);
  close(l);
}

TEST(Socket, ConnectErrorsAreValues) {
  test::TempDir dir("ilmr-rpc");
  std::string error;
  auto none = ParseAddress("unix:" + dir.File("none.sock"), error);
  EXPECT_EQ(Connect(*none, error), -1);
  EXPECT_EQ(error.rfind("cannot connect to `unix:", 0), 0u) << error;
  auto far = ParseAddress("tcp:10.0.0.1:7000", error);
  EXPECT_EQ(Connect(*far, error, ConnectOptions{true}), -1);
  EXPECT_EQ(error, "`tcp:10.0.0.1:7000` is not a loopback address; only this machine is reached");
  auto named = ParseAddress("tcp:example.org:7000", error);
  EXPECT_EQ(Connect(*named, error, ConnectOptions{true}), -1);
  EXPECT_EQ(error, "bad address `tcp:example.org:7000`: a numeric loopback host and port");
}

}  // namespace
}  // namespace ilmr::rpc
