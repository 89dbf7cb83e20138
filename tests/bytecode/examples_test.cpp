// Every grammar/examples/valid task compiles, verifies, and survives
// Program -> image -> Program unchanged (and the image is byte-stable).
#include <gtest/gtest.h>

#include <filesystem>

#include "bytecode/disasm.h"
#include "bytecode/image.h"
#include "bytecode/verify.h"
#include "compile_helpers.h"

namespace ilmr {
namespace {

namespace fs = std::filesystem;

TEST(Examples, EveryValidExampleRoundTripsThroughAnImage) {
  std::vector<fs::path> files;
  for (const auto& e :
       fs::directory_iterator(fs::path(ILMR_SOURCE_DIR) / "grammar/examples/valid")) {
    if (e.path().extension() == ".ilmr") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.filename().string());
    SourceManager sm;
    DiagnosticEngine diags;
    auto p = CompileFile(f.string(), testing::StdlibOptions(), sm, diags);
    ASSERT_TRUE(p.ok()) << p.error();
    ASSERT_TRUE(Verify(*p).ok());
    std::vector<uint8_t> bytes = WriteImage(*p);
    auto back = ReadImage(bytes);
    ASSERT_TRUE(back.ok()) << back.error();
    EXPECT_EQ(*back, *p);
    EXPECT_EQ(WriteImage(*back), bytes);
    EXPECT_EQ(Disassemble(*back), Disassemble(*p));
  }
}

}  // namespace
}  // namespace ilmr
