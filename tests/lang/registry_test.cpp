// The diagnostic registry does not drift from its users (Carbon's check that
// each diagnostic is emitted and tested): every id in diagnostics.def is
// emitted somewhere in the sources (as `DiagId::Name`) and named by some test
// or example expectation.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "grammar/diagnostics.h"
#include "grammar/result.h"

namespace ilmr {
namespace {

namespace fs = std::filesystem;

// All text of the C++ sources (or, for tests, also golden and example files)
// under `dirs`, concatenated.
std::string Corpus(std::initializer_list<const char*> dirs, bool any_text) {
  std::string all;
  for (const char* d : dirs) {
    fs::path root = fs::path(ILMR_SOURCE_DIR) / d;
    if (!fs::exists(root)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
      if (!e.is_regular_file()) continue;
      std::string ext = e.path().extension().string();
      bool code = ext == ".cpp" || ext == ".h";
      if (!code && !(any_text && (ext == ".ilmr" || ext == ".trace" || ext == ".disasm"))) continue;
      if (auto text = ReadFile(e.path().string())) all += *text;
    }
  }
  return all;
}

TEST(DiagnosticRegistry, EveryIdIsEmittedAndTested) {
  const std::string sources = Corpus({"grammar", "frontend", "model", "hal", "bytecode", "vm",
                                      "runtime", "simulator", "ros2", "host", "tools", "docs/gen"},
                                     false);
  const std::string tests = Corpus({"tests", "grammar/examples"}, true);
  ASSERT_FALSE(sources.empty());
  for (size_t i = 0; i < static_cast<size_t>(DiagId::kCount); ++i) {
    const std::string name(Info(static_cast<DiagId>(i)).name);
    EXPECT_NE(sources.find("DiagId::" + name), std::string::npos) << name << " is never emitted";
    // The registry's own round-trip test names every id generically; look for
    // the name itself outside that.
    EXPECT_NE(tests.find(name), std::string::npos) << name << " is named by no test";
  }
}

}  // namespace
}  // namespace ilmr
