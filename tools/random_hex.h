// Random identifiers and secrets for the tools' network faces (the planner
// link's token, ilmr-mcp's session ids): bytes from the kernel's CSPRNG
// (getrandom, which blocks only until the pool is first seeded), as hex.
#pragma once

#include <sys/random.h>

#include <cstddef>
#include <string>

namespace ilmr::tools {

// `bytes` random bytes as 2 * bytes lowercase hex digits.
inline std::string RandomHex(size_t bytes) {
  std::string raw(bytes, '\0');
  size_t got = 0;
  while (got < bytes) {
    const ssize_t n = getrandom(raw.data() + got, bytes - got, 0);
    if (n > 0) got += static_cast<size_t>(n);
  }
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * bytes);
  for (unsigned char b : raw) {
    hex += kDigits[b >> 4];
    hex += kDigits[b & 0xf];
  }
  return hex;
}

}  // namespace ilmr::tools
