// File reading with errors as values.
#include "grammar/result.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "grammar/limits.h"

namespace ilmr {

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{std::strerror(errno)};
  in.seekg(0, std::ios::end);
  auto size = in.tellg();
  if (size < 0) return Error{"cannot determine the file size"};
  if (static_cast<size_t>(size) > limits::kMaxSourceBytes) {
    return Error{"file is larger than " + std::to_string(limits::kMaxSourceBytes) + " bytes"};
  }
  in.seekg(0);
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), size);
  if (!in) return Error{"read failed"};
  return text;
}

}  // namespace ilmr
