// The base protocol of LSP 3.17: messages framed by a `Content-Length:`
// header block over a byte stream (stdin/stdout). Reading never trusts the
// peer: a header block without a length, an unreadable length, a header
// longer than kMaxLspHeaderBytes or a body longer than kMaxLspMessageBytes
// (below)
// gives a Frame with an error (the server replies with a JSON-RPC error and
// reads on); an oversized body is then skipped in bounded chunks, never held.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>

namespace ilmr::lsp {

// The server's input limits. One header line or block of a message; and one
// message body: a didOpen carries a whole document JSON-escaped, so the body
// limit is four times the frontend's source limit (limits::kMaxSourceBytes).
// Beyond it the message is skipped and answered with an error, never held.
inline constexpr size_t kMaxLspHeaderBytes = 8192;
inline constexpr size_t kMaxLspMessageBytes = 4 * (16u << 20);

struct Frame {
  std::string body;   // the JSON text, when error is empty
  std::string error;  // why the frame could not be read
  size_t skip = 0;    // body bytes still to drop (Skip) after answering the error
};

class Transport {
 public:
  // Reads from and writes to file descriptors (0 and 1 for stdio).
  Transport(int in_fd, int out_fd) : in_(in_fd), out_(out_fd) {}
  // The next frame; nullopt at end of input.
  std::optional<Frame> Read();
  // Writes one framed message; false when the peer has gone.
  bool Write(std::string_view json);
  // Drops `n` bytes of input (an oversized body); stops at end of input.
  void Skip(size_t n) { Take(n, nullptr); }
  // Input already read from the descriptor and not yet returned as frames.
  bool Buffered() const { return pos_ < buf_.size(); }

 private:
  // One header line without its `\r\n`; nullopt at end of input. Lines
  // longer than the header limit set `too_long` and are skipped to their end.
  std::optional<std::string> ReadLine(bool& too_long);
  bool Fill();
  // Moves up to `n` body bytes into `out` (or drops them when out is null).
  size_t Take(size_t n, std::string* out);

  int in_;
  int out_;
  std::string buf_;
  size_t pos_ = 0;
  bool eof_ = false;
};

}  // namespace ilmr::lsp
