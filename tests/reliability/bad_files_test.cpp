// Bad files, bad outputs and bad option values through the real ilmrc and
// ilmr-run binaries (defects 5, 7, 8, 9, 10 of issue 10): what a user sees,
// with the exit status (0 ok, 1 errors in the input or a failed run, 2 usage
// or I/O errors). Every command runs under `timeout`, so a hang is a failure
// and not a stuck suite.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "grammar/limits.h"
#include "tests/reliability/run_fixture.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

using ilmr::testing_support::Exec;

Exec Sh(const std::string& cmd) {
  return ilmr::testing_support::Sh(cmd, 20);
}

std::string Ilmrc() {
  return std::string(ILMR_BINARY_DIR) + "/tools/ilmrc ";
}
std::string IlmrRun() {
  return std::string(ILMR_BINARY_DIR) + "/tools/run/ilmr-run -q ";
}

class BadFiles : public ilmr::testing_support::TempDirTest {
 protected:
  std::string Fifo(const std::string& name) {
    fs::path p = dir_ / name;
    EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
    return p.string();
  }
};

// ---- defect 8 (M-02): FIFOs, directories and devices as inputs -------------

TEST_F(BadFiles, AFifoTaskIsRefusedNotAHang) {
  const std::string fifo = Fifo("task.ilmr");
  Exec c = Sh(Ilmrc() + "check " + fifo);
  EXPECT_EQ(c.code, 2) << c.out;
  EXPECT_THAT(c.out, HasSubstr("it is a FIFO (named pipe), not a regular file"));
  Exec r = Sh(IlmrRun() + fifo);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("FIFO"));
}

TEST_F(BadFiles, AFifoModelOrWorldIsRefusedNotAHang) {
  const std::string task = Write("t.ilmr", "wait(0.1)\n");
  const std::string fifo = Fifo("model.ini");
  Exec m = Sh(Ilmrc() + "check --robot " + fifo + " " + task);
  EXPECT_NE(m.code, -1) << "timed out";
  EXPECT_THAT(m.out, HasSubstr("it is a FIFO (named pipe)")) << m.out;
  Exec w = Sh(IlmrRun() + "--world " + fifo + " " + task);
  EXPECT_EQ(w.code, 2) << w.out;
  EXPECT_THAT(w.out, HasSubstr("it is a FIFO (named pipe)"));
}

TEST_F(BadFiles, ADirectoryIsCalledADirectory) {
  // It was "larger than 16777216 bytes".
  Exec c = Sh(Ilmrc() + "check " + dir_.string());
  EXPECT_EQ(c.code, 2) << c.out;
  EXPECT_THAT(c.out, HasSubstr("it is a directory, not a regular file"));
  EXPECT_THAT(c.out, Not(HasSubstr("larger than")));
  fs::create_directory(dir_ / "d.ilmrb");
  Exec r = Sh(IlmrRun() + (dir_ / "d.ilmrb").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("it is a directory"));
}

TEST_F(BadFiles, DevZeroIsADeviceNotAnEmptyTask) {
  Exec c = Sh(Ilmrc() + "check /dev/zero");
  EXPECT_EQ(c.code, 2) << c.out;
  EXPECT_THAT(c.out, HasSubstr("it is a character device, not a regular file"));
  const std::string task = Write("t.ilmr", "wait(0.1)\n");
  Exec w = Sh(IlmrRun() + "--world /dev/zero " + task);
  EXPECT_EQ(w.code, 2) << w.out;
  EXPECT_THAT(w.out, HasSubstr("character device"));
}

// ---- defect 5: a limit past the checker never reaches "internal error" -----

TEST_F(BadFiles, SeventyThousandVariablesAreACheckErrorNotAnInternalError) {
  std::string text;
  for (int i = 0; i < 70000; ++i) text += "v" + std::to_string(i) + " = 1\n";
  const std::string task = Write("vars.ilmr", text);
  Exec c = Sh(Ilmrc() + "check " + task);
  EXPECT_EQ(c.code, 1);
  EXPECT_THAT(c.out, HasSubstr("[CheckTooManyVariables]"));
  Exec k = Sh(Ilmrc() + "compile " + task + " -o " + (dir_ / "vars.ilmrb").string());
  EXPECT_EQ(k.code, 1);
  EXPECT_FALSE(fs::exists(dir_ / "vars.ilmrb"));
  Exec r = Sh(IlmrRun() + task);
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("[CheckTooManyVariables]"));
  EXPECT_THAT(r.out, Not(HasSubstr("internal error")));
}

// ---- defect 7 (B-03): a flipped bit in an image file -----------------------

TEST_F(BadFiles, AFlippedBitInAnImageIsAChecksumMismatch) {
  const std::string task = Write("t.ilmr", "speed(0.2)\nwait(0.5)\n");
  const std::string image = (dir_ / "t.ilmrb").string();
  ASSERT_EQ(Sh(Ilmrc() + "compile " + task + " -o " + image).code, 0);
  ASSERT_EQ(Sh(Ilmrc() + "disasm " + image).code, 0);
  {
    std::fstream f(image, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(60);
    char c = 0;
    f.get(c);
    f.seekp(60);
    f.put(static_cast<char>(c ^ 0x10));
  }
  Exec d = Sh(Ilmrc() + "disasm " + image);
  EXPECT_EQ(d.code, 1) << d.out;
  EXPECT_THAT(d.out, HasSubstr("checksum mismatch"));
  Exec r = Sh(IlmrRun() + image);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_THAT(r.out, HasSubstr("checksum mismatch"));
}

// ---- defect 9: failed writes are errors naming the file --------------------

TEST_F(BadFiles, OutputsIntoAMissingFolderFailBeforeTheRun) {
  const std::string task = Write("t.ilmr", "wait(0.1)\n");
  for (std::string opt : {"--trace", "--events"}) {
    const std::string out = (dir_ / "no/such/folder/out").string();
    Exec r = Sh(IlmrRun() + opt + " " + out + " " + task);
    EXPECT_EQ(r.code, 2) << opt << "\n" << r.out;
    EXPECT_THAT(r.out, HasSubstr("cannot write `" + out + "`")) << opt;
    EXPECT_THAT(r.out, Not(HasSubstr("completed"))) << opt;
  }
}

TEST_F(BadFiles, AFullDiskIsAnErrorForEveryOutput) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string task = Write("t.ilmr", "wait(0.1)\n");
  for (std::string opt : {"--report", "--trace", "--events", "--plot"}) {
    Exec r = Sh(IlmrRun() + opt + " /dev/full " + task);
    EXPECT_EQ(r.code, 2) << opt << "\n" << r.out;
    EXPECT_THAT(r.out, HasSubstr("cannot write `/dev/full`")) << opt << "\n" << r.out;
  }
  Exec k = Sh(Ilmrc() + "compile " + task + " -o /dev/full");
  EXPECT_EQ(k.code, 2) << k.out;
  EXPECT_THAT(k.out, HasSubstr("/dev/full"));
}

// ---- defect 10: option values ---------------------------------------------

TEST_F(BadFiles, NonFiniteOrOutOfRangeOptionValuesAreUsageErrors) {
  const std::string task = Write("t.ilmr", "wait(0.1)\n");
  for (std::string bad :
       {"--max-time nan", "--max-time inf", "--max-time -1", "--max-time 0", "--max-time 1e999",
        "--seed 18446744073709551616", "--seed -1", "--seed 1.5", "--seed nan"}) {
    Exec r = Sh(IlmrRun() + bad + " " + task);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.out;
    EXPECT_THAT(r.out, Not(HasSubstr("completed"))) << bad;
  }
  Exec ok = Sh(IlmrRun() + "--seed 18446744073709551615 --max-time 5 " + task);
  EXPECT_EQ(ok.code, 0) << ok.out;
}

}  // namespace
