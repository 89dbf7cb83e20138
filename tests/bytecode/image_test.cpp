// Program images: round trip, and each header/section corruption rejected
// with a clear message.
#include "bytecode/image.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "grammar/limits.h"
#include "sample_program.h"

namespace ilmr {
namespace {

using ::testing::HasSubstr;

std::string ReadError(const std::vector<uint8_t>& bytes) {
  auto r = ReadImage(bytes);
  return r.ok() ? std::string("<accepted>") : r.error();
}

TEST(Image, RoundTripsTheSample) {
  Program p = testing::SampleProgram();
  std::vector<uint8_t> bytes = WriteImage(p);
  ASSERT_GE(bytes.size(), kImageHeaderBytes);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 5), "ILMRB");
  EXPECT_EQ(bytes[5], 0);
  auto back = ReadImage(bytes);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(*back, p);
  EXPECT_EQ(back->model_fingerprint, 0x1234abcd5678ef00ull);
  EXPECT_EQ(WriteImage(*back), bytes);
}

TEST(Image, IsLittleEndian) {
  std::vector<uint8_t> bytes = WriteImage(testing::SampleProgram());
  EXPECT_EQ(bytes[6], kImageVersion & 0xff);
  EXPECT_EQ(bytes[7], kImageVersion >> 8);
  EXPECT_EQ(bytes[8], 0x00);  // fingerprint low byte
  EXPECT_EQ(bytes[15], 0x12);
  EXPECT_EQ(std::string(bytes.begin() + 24, bytes.begin() + 28), "CODE");
}

TEST(Image, RejectsBadHeader) {
  std::vector<uint8_t> bytes = WriteImage(testing::SampleProgram());
  auto bad = bytes;
  bad[0] = 'X';
  EXPECT_THAT(ReadError(bad), HasSubstr("bad magic"));
  bad = bytes;
  bad[6] = 9;
  EXPECT_THAT(ReadError(bad), HasSubstr("format version 9"));
  bad = bytes;
  bad[20] = 3;
  EXPECT_THAT(ReadError(bad), HasSubstr("3 sections"));
  EXPECT_THAT(ReadError({}), HasSubstr("bad magic"));
  EXPECT_THAT(ReadError(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 10)),
              HasSubstr("truncated header"));
}

TEST(Image, RejectsEveryTruncation) {
  std::vector<uint8_t> bytes = WriteImage(testing::SampleProgram());
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + n);
    EXPECT_FALSE(ReadImage(cut).ok()) << "accepted a cut at " << n;
  }
}

// The structural checks behind the checksum: each corruption is resealed
// (SealImage) so that the parser, not the CRC, has to catch it.
TEST(Image, RejectsTrailingBytesAndLyingLengths) {
  std::vector<uint8_t> bytes = WriteImage(testing::SampleProgram());
  auto extra = bytes;
  extra.insert(extra.end() - kImageTrailerBytes, 0);
  SealImage(extra);
  EXPECT_THAT(ReadError(extra), HasSubstr("1 bytes after the last section"));
  auto huge = bytes;
  huge[28] = 0xff;  // CODE length
  huge[29] = 0xff;
  huge[30] = 0xff;
  huge[31] = 0x7f;
  SealImage(huge);
  EXPECT_THAT(ReadError(huge), HasSubstr("section CODE claims"));
  auto count = bytes;
  count[32] = 0xff;  // CODE word count
  count[33] = 0xff;
  SealImage(count);
  EXPECT_THAT(ReadError(count), HasSubstr("section CODE is truncated or its counts are corrupt"));
  auto tag = bytes;
  tag[24] = 'X';
  SealImage(tag);
  EXPECT_THAT(ReadError(tag), HasSubstr("expected section CODE"));
}

// Defect 7 of issue 10: 36.5 % of single-bit flips of a valid image loaded
// as a different valid program. With the CRC-32 trailer every one of them
// is refused.
TEST(Image, EverySingleBitFlipIsRejected) {
  std::vector<uint8_t> bytes = WriteImage(testing::SampleProgram());
  ASSERT_TRUE(ReadImage(bytes).ok());
  size_t accepted = 0;
  for (size_t i = 0; i < bytes.size() * 8; ++i) {
    auto flipped = bytes;
    flipped[i / 8] ^= uint8_t(1u << (i % 8));
    if (ReadImage(flipped).ok()) ++accepted;
  }
  EXPECT_EQ(accepted, 0u) << "of " << bytes.size() * 8 << " flips";
  auto one = bytes;
  one[40] ^= 4;
  EXPECT_THAT(ReadError(one), HasSubstr("checksum mismatch"));
}

TEST(Image, TrailerIsTheCrc32OfEverythingBefore) {
  // The standard check value of CRC-32/ISO-HDLC.
  const std::string check = "123456789";
  EXPECT_EQ(Crc32(std::span(reinterpret_cast<const uint8_t*>(check.data()), check.size())),
            0xCBF43926u);
  std::vector<uint8_t> bytes = WriteImage(testing::SampleProgram());
  const size_t n = bytes.size() - kImageTrailerBytes;
  const uint32_t stored =
      bytes[n] | bytes[n + 1] << 8 | bytes[n + 2] << 16 | uint32_t(bytes[n + 3]) << 24;
  EXPECT_EQ(stored, Crc32(std::span(bytes).first(n)));
}

TEST(Image, VersionOneImagesAreRefusedByVersion) {
  std::vector<uint8_t> bytes = WriteImage(testing::SampleProgram());
  bytes[6] = 1;
  EXPECT_THAT(ReadError(bytes), HasSubstr("format version 1; this toolchain reads version 3"));
}

TEST(Image, ReadImageVerifies) {
  Program p = testing::SampleProgram();
  p.main_block = 99;
  EXPECT_THAT(ReadError(WriteImage(p)), HasSubstr("main block 99"));
}

}  // namespace
}  // namespace ilmr

namespace ilmr {
namespace {

TEST(Image, SizeAtTheLimitIsParsedAndOnePastIsRefused) {
  std::vector<uint8_t> big(limits::kMaxImageBytes + 1, 0);
  EXPECT_THAT(ReadError(big), ::testing::HasSubstr("the limit is"));
  big.pop_back();
  EXPECT_THAT(ReadError(big), ::testing::HasSubstr("bad magic"));
}

}  // namespace
}  // namespace ilmr
