// The one place tests keep the files they write: TempDir, a fresh folder
// made by mkdtemp(3) under $TMPDIR (else /tmp) and removed with everything
// in it when the object goes, so a test run leaves nothing behind. A test
// that needs files holds one (a local, or a fixture member); a helper that
// hands out paths to many tests of one executable keeps one per process
// (a function-local static, removed at exit; ctest runs each discovered
// test in a process of its own). No test writes to a fixed path in /tmp.
#pragma once

#include <stdlib.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

namespace ilmr::test {

class TempDir {
 public:
  // `prefix` starts the folder's name (PREFIX-XXXXXX), so a folder left by
  // a killed test says whose it was.
  explicit TempDir(std::string_view prefix = "ilmr-test") {
    std::string tmpl = (std::filesystem::temp_directory_path() / prefix).string() + "-XXXXXX";
    if (::mkdtemp(tmpl.data()) == nullptr)
      throw std::filesystem::filesystem_error("mkdtemp", tmpl,
                                              std::error_code(errno, std::generic_category()));
    path_ = tmpl;
  }
  ~TempDir() { Remove(); }

  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  TempDir(TempDir&& other) noexcept : path_(std::exchange(other.path_, {})) {}
  TempDir& operator=(TempDir&& other) noexcept {
    if (this != &other) {
      Remove();
      path_ = std::exchange(other.path_, {});
    }
    return *this;
  }

  // The folder (empty once moved from).
  const std::filesystem::path& Path() const { return path_; }
  // `name` inside the folder, as a string (for options that take one).
  std::string File(std::string_view name) const { return (path_ / name).string(); }
  // Writes `text` (bytes as they are) to `name` inside the folder, making
  // the folders on the way; returns the file's path.
  std::string Write(std::string_view name, std::string_view text) const {
    const std::filesystem::path p = path_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary)
        .write(text.data(), static_cast<std::streamsize>(text.size()));
    return p.string();
  }

 private:
  void Remove() noexcept {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
    path_.clear();
  }

  std::filesystem::path path_;
};

}  // namespace ilmr::test
