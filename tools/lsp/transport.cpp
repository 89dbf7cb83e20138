// Content-Length framing over file descriptors (transport.h).
#include "tools/lsp/transport.h"

#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <charconv>

#include "grammar/ascii.h"
#include "grammar/limits.h"

namespace ilmr::lsp {

static_assert(kMaxLspMessageBytes == 4 * limits::kMaxSourceBytes,
              "the body limit follows the source limit (transport.h)");

namespace {

bool StartsWithNoCase(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (size_t i = 0; i < prefix.size(); ++i) {
    if (AsciiLower(s[i]) != prefix[i]) return false;
  }
  return true;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

}  // namespace

bool Transport::Fill() {
  if (eof_) return false;
  if (pos_ > 0 && pos_ == buf_.size()) {
    buf_.clear();
    pos_ = 0;
  }
  char chunk[65536];
  for (;;) {
    ssize_t n = ::read(in_, chunk, sizeof chunk);
    if (n > 0) {
      buf_.append(chunk, static_cast<size_t>(n));
      return true;
    }
    if (n < 0 && errno == EINTR) continue;
    eof_ = true;
    return false;
  }
}

std::optional<std::string> Transport::ReadLine(bool& too_long) {
  std::string line;
  too_long = false;
  for (;;) {
    size_t nl = buf_.find('\n', pos_);
    size_t end = nl == std::string::npos ? buf_.size() : nl;
    if (!too_long) line.append(buf_, pos_, end - pos_);
    if (line.size() > kMaxLspHeaderBytes) {
      too_long = true;
      line.clear();
    }
    pos_ = end;
    if (nl != std::string::npos) {
      ++pos_;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      return line;
    }
    if (!Fill()) return line.empty() && !too_long ? std::nullopt : std::optional(line);
  }
}

size_t Transport::Take(size_t n, std::string* out) {
  size_t got = 0;
  while (got < n) {
    if (pos_ == buf_.size() && !Fill()) break;
    size_t k = std::min(n - got, buf_.size() - pos_);
    if (out) out->append(buf_, pos_, k);
    pos_ += k;
    got += k;
  }
  return got;
}

std::optional<Frame> Transport::Read() {
  std::optional<size_t> length;
  std::string error;
  size_t header_bytes = 0;
  bool saw_header = false;
  for (;;) {
    bool too_long = false;
    auto line = ReadLine(too_long);
    if (!line) return std::nullopt;
    if (too_long) {
      error = "header line longer than the limit";
      continue;
    }
    if (line->empty()) {
      // Stray blank lines between messages are skipped.
      if (!saw_header) continue;
      break;
    }
    saw_header = true;
    header_bytes += line->size();
    if (header_bytes > kMaxLspHeaderBytes) error = "header block longer than the limit";
    if (StartsWithNoCase(*line, "content-length:")) {
      std::string_view v = Trim(std::string_view(*line).substr(15));
      size_t n = 0;
      auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
      if (ec != std::errc() || p != v.data() + v.size()) {
        error = "unreadable Content-Length `" + std::string(v) + "`";
      } else {
        length = n;
      }
    } else if (line->find(':') == std::string::npos) {
      error = "malformed header line";
    }
  }
  Frame f;
  if (!length) {
    f.error = error.empty() ? "message without a Content-Length header" : error;
    return f;
  }
  if (*length > kMaxLspMessageBytes) {
    f.skip = *length;
    f.error = "message of " + std::to_string(*length) + " bytes is beyond the limit of " +
              std::to_string(kMaxLspMessageBytes);
    return f;
  }
  f.body.reserve(*length);
  if (Take(*length, &f.body) < *length) return std::nullopt;
  if (!error.empty()) {
    f.error = error;
    f.body.clear();
  }
  return f;
}

bool Transport::Write(std::string_view json) {
  std::string msg = "Content-Length: " + std::to_string(json.size()) + "\r\n\r\n";
  msg.append(json);
  size_t done = 0;
  while (done < msg.size()) {
    ssize_t n = ::write(out_, msg.data() + done, msg.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

}  // namespace ilmr::lsp
