#include "grammar/files.h"

#include <dirent.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>

namespace ilmr {

Result<std::vector<std::string>> FilesIn(const std::string& dir, std::string_view ext) {
  namespace fs = std::filesystem;
  std::unique_ptr<DIR, int (*)(DIR*)> d(::opendir(dir.c_str()), ::closedir);
  if (!d) return Error{std::strerror(errno)};
  std::vector<std::string> files;
  for (;;) {
    errno = 0;
    const dirent* e = ::readdir(d.get());
    if (e == nullptr) {
      if (errno != 0) return Error{std::strerror(errno)};
      break;
    }
    const std::string_view name = e->d_name;
    if (name == "." || name == "..") continue;
    const fs::path path = fs::path(dir) / name;
    if (!ext.empty() && path.extension() != ext) continue;
    std::error_code ec;  // fs::is_regular_file(p, ec) is a stat(2); it allocates nothing
    if (!fs::is_regular_file(path, ec)) continue;
    files.push_back(path.string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace ilmr
