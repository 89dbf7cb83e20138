// Golden-trace comparison: the text trace of a run against
// tests/vm/golden/<name>.trace. With ILMR_UPDATE_GOLDEN=1 in the environment
// the file is (re)written instead and the test passes.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace ilmr::test {

inline std::string GoldenPath(const std::string& name) {
  return std::string(ILMR_SOURCE_DIR) + "/tests/vm/golden/" + name + ".trace";
}

inline void ExpectGolden(const std::string& name, const std::string& actual) {
  const std::string path = GoldenPath(name);
  const char* update = std::getenv("ILMR_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream out(path, std::ios::binary);
    out << actual;
    ASSERT_TRUE(out.good()) << "cannot write " << path;
    return;
  }
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in.good()) << "missing golden file " << path << "; run with ILMR_UPDATE_GOLDEN=1";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), actual) << "trace differs from " << path
                              << "; rerun with ILMR_UPDATE_GOLDEN=1 if intended";
}

}  // namespace ilmr::test
