// Golden disassembly of key constructs: each tests/bytecode/golden/X.ilmr is
// compiled and its disassembly compared with X.disasm. With
// ILMR_UPDATE_GOLDEN=1 the .disasm files are rewritten instead. The robot
// model's fingerprint is masked so model tweaks do not churn the files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "bytecode/disasm.h"
#include "compile_helpers.h"

namespace ilmr {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<fs::path> GoldenSources() {
  std::vector<fs::path> out;
  for (const auto& e :
       fs::directory_iterator(fs::path(ILMR_SOURCE_DIR) / "tests/bytecode/golden")) {
    if (e.path().extension() == ".ilmr") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string GoldenDisasm(const fs::path& src) {
  Program p = testing::CompileText(Slurp(src), src.filename().string());
  std::string text = Disassemble(p);
  return std::regex_replace(text, std::regex("model=[0-9a-f]{16}"), "model=<fingerprint>");
}

TEST(Golden, DisassemblyMatches) {
  const bool update = std::getenv("ILMR_UPDATE_GOLDEN") != nullptr &&
                      std::string(std::getenv("ILMR_UPDATE_GOLDEN")) == "1";
  const auto sources = GoldenSources();
  ASSERT_GE(sources.size(), 8u);
  for (const fs::path& src : sources) {
    SCOPED_TRACE(src.filename().string());
    const std::string actual = GoldenDisasm(src);
    fs::path expected_path = src;
    expected_path.replace_extension(".disasm");
    if (update) {
      std::ofstream(expected_path, std::ios::binary) << actual;
      continue;
    }
    ASSERT_TRUE(fs::exists(expected_path)) << "run with ILMR_UPDATE_GOLDEN=1 to create it";
    EXPECT_EQ(actual, Slurp(expected_path));
  }
}

}  // namespace
}  // namespace ilmr
