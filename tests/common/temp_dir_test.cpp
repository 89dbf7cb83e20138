// TempDir (tests/common/temp_dir.h): a fresh folder under $TMPDIR, files
// written into it, everything removed with it, and moving hands the folder
// over without removing it twice.
#include "tests/common/temp_dir.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <type_traits>
#include <utility>

#include "tests/common/source_files.h"

namespace ilmr::test {
namespace {

namespace fs = std::filesystem;

static_assert(!std::is_copy_constructible_v<TempDir> && !std::is_copy_assignable_v<TempDir>);
static_assert(std::is_nothrow_move_constructible_v<TempDir> &&
              std::is_nothrow_move_assignable_v<TempDir>);

TEST(TempDir, IsAFreshFolderUnderTheTemporaryDirectory) {
  const TempDir a("ilmr-temp-dir-test"), b("ilmr-temp-dir-test");
  EXPECT_TRUE(fs::is_directory(a.Path()));
  EXPECT_TRUE(fs::is_empty(a.Path()));
  EXPECT_NE(a.Path(), b.Path());
  EXPECT_TRUE(fs::equivalent(a.Path().parent_path(), fs::temp_directory_path())) << a.Path();
  EXPECT_EQ(a.Path().filename().string().rfind("ilmr-temp-dir-test-", 0), 0u) << a.Path();
}

TEST(TempDir, RemovesEverythingInItWhenItGoes) {
  fs::path kept;
  {
    const TempDir dir;
    kept = dir.Path();
    const std::string file = dir.Write("deep/er/file.txt", std::string("a\0b", 3));
    EXPECT_EQ(file, dir.File("deep/er/file.txt"));
    EXPECT_EQ(ReadText(file), std::string("a\0b", 3));
  }
  EXPECT_FALSE(fs::exists(kept));
}

TEST(TempDir, MovingHandsTheFolderOver) {
  TempDir a;
  const fs::path p = a.Path();
  TempDir b(std::move(a));
  EXPECT_TRUE(a.Path().empty());
  EXPECT_EQ(b.Path(), p);
  TempDir c;
  const fs::path old = c.Path();
  c = std::move(b);
  EXPECT_FALSE(fs::exists(old)) << "the folder c held is removed when it takes another";
  EXPECT_EQ(c.Path(), p);
  EXPECT_TRUE(fs::is_directory(p));
}

TEST(TempDir, FollowsTmpdir) {
  const TempDir outer;
  const char* old = std::getenv("TMPDIR");
  const std::string saved = old != nullptr ? old : "";
  ::setenv("TMPDIR", outer.Path().c_str(), 1);
  {
    const TempDir inner;
    EXPECT_TRUE(fs::equivalent(inner.Path().parent_path(), outer.Path())) << inner.Path();
  }
  if (old != nullptr) {
    ::setenv("TMPDIR", saved.c_str(), 1);
  } else {
    ::unsetenv("TMPDIR");
  }
  EXPECT_TRUE(fs::is_empty(outer.Path()));
}

}  // namespace
}  // namespace ilmr::test
