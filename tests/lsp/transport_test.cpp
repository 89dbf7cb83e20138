// Content-Length framing (tools/lsp/transport.h) over a pipe: several
// messages in one write, split writes, missing and unreadable lengths, an
// oversized body answered before it is skipped, end of input.
#include "tools/lsp/transport.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

namespace ilmr::lsp {
namespace {

struct Pipe {
  int fds[2];
  Pipe() { EXPECT_EQ(::pipe(fds), 0); }
  ~Pipe() {
    ::close(fds[0]);
    if (fds[1] >= 0) ::close(fds[1]);
  }
  void Write(const std::string& s) {
    ASSERT_EQ(::write(fds[1], s.data(), s.size()), ssize_t(s.size()));
  }
  void Close() {
    ::close(fds[1]);
    fds[1] = -1;
  }
};

TEST(LspTransport, ReadsFramesBackToBack) {
  Pipe p;
  p.Write("Content-Length: 2\r\n\r\n{}content-length:  3\r\nContent-Type: x\r\n\r\n[1]");
  p.Close();
  Transport t(p.fds[0], -1);
  auto a = t.Read();
  ASSERT_TRUE(a);
  EXPECT_EQ(a->body, "{}");
  auto b = t.Read();
  ASSERT_TRUE(b);
  EXPECT_EQ(b->error, "");
  EXPECT_EQ(b->body, "[1]");
  EXPECT_FALSE(t.Read());
}

TEST(LspTransport, BadHeadersAreErrorsAndReadingGoesOn) {
  Pipe p;
  p.Write(
      "Content-Type: a\r\n\r\nContent-Length: x1\r\n\r\nnonsense line\r\nContent-Length: 1\r\n\r\n1"
      "Content-Length: 2\r\n\r\nok");
  p.Close();
  Transport t(p.fds[0], -1);
  EXPECT_EQ(t.Read()->error, "message without a Content-Length header");
  EXPECT_EQ(t.Read()->error, "unreadable Content-Length `x1`");
  EXPECT_EQ(t.Read()->error, "malformed header line");
  EXPECT_EQ(t.Read()->body, "ok");
}

TEST(LspTransport, OversizedBodyIsAnsweredThenSkipped) {
  Pipe p;
  size_t n = kMaxLspMessageBytes + 1;
  p.Write("Content-Length: " + std::to_string(n) + "\r\n\r\n");
  Transport t(p.fds[0], -1);
  auto f = t.Read();
  ASSERT_TRUE(f);
  EXPECT_NE(f->error.find("beyond the limit"), std::string::npos);
  EXPECT_EQ(f->skip, n);
  // The peer stops sending: skipping ends at end of input, no hang.
  p.Write(std::string(1000, 'x'));
  p.Close();
  t.Skip(f->skip);
  EXPECT_FALSE(t.Read());
}

TEST(LspTransport, HeaderLineBeyondTheLimit) {
  Pipe p;
  p.Write("X-Long: " + std::string(kMaxLspHeaderBytes + 10, 'a') +
          "\r\nContent-Length: 2\r\n\r\n{}Content-Length: 2\r\n\r\nok");
  p.Close();
  Transport t(p.fds[0], -1);
  EXPECT_EQ(t.Read()->error, "header line longer than the limit");
  EXPECT_EQ(t.Read()->body, "ok");
}

TEST(LspTransport, TruncatedBodyIsEndOfInput) {
  Pipe p;
  p.Write("Content-Length: 10\r\n\r\n{\"a\"");
  p.Close();
  Transport t(p.fds[0], -1);
  EXPECT_FALSE(t.Read());
}

}  // namespace
}  // namespace ilmr::lsp
