// Test helpers shared by the suites that read the repository's own files
// (grammar examples, golden files, sources): where the sources are, whole-file
// reads, and the sorted `.ilmr` files of a folder.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace ilmr::test {

inline std::filesystem::path SourceDir() {
  return ILMR_SOURCE_DIR;
}

// The whole file, or empty when it cannot be read.
inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The `.ilmr` files of `dir` whose names start with `prefix`, sorted.
inline std::vector<std::filesystem::path> IlmrFiles(const std::filesystem::path& dir,
                                                    std::string_view prefix = {}) {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::string name = e.path().filename().string();
    if (e.path().extension() == ".ilmr" && name.rfind(prefix, 0) == 0) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace ilmr::test
