// File reading with errors as values. Only regular files are read: a FIFO
// would block the reader forever, a directory has no text, and a device such
// as /dev/zero never ends, so each is refused by name before any byte is read.
#include "grammar/result.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "grammar/limits.h"

namespace ilmr {
namespace {

// What a non-regular file is, for the message.
const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// Closes the descriptor on every path out of ReadFile.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

Result<std::string> ReadFile(const std::string& path) {
  return ReadFile(path, limits::kMaxSourceBytes);
}

Result<std::string> ReadFile(const std::string& path, size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer.
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) return Error{std::strerror(errno)};
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) return Error{std::strerror(errno)};
  if (!S_ISREG(st.st_mode)) {
    return Error{std::string("it is ") + KindOf(st.st_mode) + ", not a regular file"};
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    return Error{"file is larger than " + std::to_string(max_bytes) + " bytes"};
  }
  std::string text(static_cast<size_t>(st.st_size), '\0');
  size_t got = 0;
  while (got < text.size()) {
    ssize_t n = ::read(f.fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Error{std::string("read failed: ") + std::strerror(errno)};
    if (n == 0) break;  // the file shrank while being read
    got += static_cast<size_t>(n);
  }
  text.resize(got);
  return text;
}

}  // namespace ilmr
