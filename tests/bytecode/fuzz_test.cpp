// 10,000 randomly mutated images (bit flips, byte overwrites, truncations,
// length-field corruptions, splices of two images; most resealed with a
// matching checksum) with a fixed seed: each is
// rejected with a message or accepted as a program that verifies and
// disassembles — never a crash, hang or sanitizer report. Bases are the
// hand-assembled sample and the compiled golden tasks.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "bytecode/compile.h"
#include "bytecode/disasm.h"
#include "bytecode/image.h"
#include "bytecode/verify.h"
#include "sample_program.h"

namespace ilmr {
namespace {

constexpr int kMutations = 10000;

std::vector<std::vector<uint8_t>> BaseImages() {
  std::vector<std::vector<uint8_t>> out{WriteImage(testing::SampleProgram())};
  const std::filesystem::path dir =
      std::filesystem::path(ILMR_SOURCE_DIR) / "tests/bytecode/golden";
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".ilmr") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    SourceManager sm;
    DiagnosticEngine diags;
    CompileOptions opts;
    opts.skill_dirs = {std::string(ILMR_SOURCE_DIR) + "/stdlib_skills"};
    auto p = CompileFile(f.string(), opts, sm, diags);
    if (p) out.push_back(WriteImage(*p));
  }
  return out;
}

// Byte offsets of every section's length field, found by walking the headers.
std::vector<size_t> LengthFields(const std::vector<uint8_t>& img) {
  std::vector<size_t> out;
  size_t at = kImageHeaderBytes;
  while (at + 8 <= img.size()) {
    out.push_back(at + 4);
    uint32_t len = img[at + 4] | img[at + 5] << 8 | img[at + 6] << 16 | uint32_t(img[at + 7]) << 24;
    out.push_back(at + 8);  // the section's first count
    at += 8 + len;
  }
  return out;
}

std::vector<uint8_t> Mutate(const std::vector<std::vector<uint8_t>>& bases, std::mt19937_64& rng) {
  std::vector<uint8_t> img = bases[rng() % bases.size()];
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !img.empty(); ++e) {
    switch (rng() % 6) {
      case 0:
        img[rng() % img.size()] ^= uint8_t(1u << (rng() % 8));
        break;
      case 1:
        img[rng() % img.size()] = uint8_t(rng());
        break;
      case 2:
        img.resize(rng() % img.size());
        break;
      case 3: {
        auto fields = LengthFields(img);
        if (fields.empty()) break;
        size_t at = fields[rng() % fields.size()];
        uint32_t v = static_cast<uint32_t>(rng() % 3 == 0 ? rng() : rng() % 64);
        for (int i = 0; i < 4 && at + i < img.size(); ++i) img[at + i] = uint8_t(v >> (8 * i));
        break;
      }
      case 4: {
        const auto& other = bases[rng() % bases.size()];
        size_t cut = rng() % img.size();
        size_t from = rng() % other.size();
        img.resize(cut);
        img.insert(img.end(), other.begin() + from, other.end());
        break;
      }
      case 5: {
        // A code word set to a random opcode or small operand.
        size_t at = kImageHeaderBytes + 12 + 4 * (rng() % 64);
        if (at + 4 <= img.size()) img[at] = uint8_t(rng() % (uint32_t(OpCode::kCount) + 4));
        break;
      }
    }
  }
  // Three in four are resealed, so that the structural checks behind the
  // checksum are exercised too (the fourth tests the checksum itself).
  if (rng() % 4 != 0) SealImage(img);
  return img;
}

TEST(Fuzz, MutatedImagesAreRejectedCleanlyOrVerify) {
  const auto bases = BaseImages();
  for (const auto& b : bases) ASSERT_TRUE(ReadImage(b).ok()) << ReadImage(b).error();
  std::mt19937_64 rng(20030510);
  int accepted = 0;
  for (int i = 0; i < kMutations; ++i) {
    std::vector<uint8_t> img = Mutate(bases, rng);
    auto p = ReadImage(img);
    if (p) {
      ++accepted;
      ASSERT_TRUE(Verify(*p).ok()) << "mutation " << i;
      ASSERT_FALSE(Disassemble(*p).empty());
    } else {
      ASSERT_FALSE(p.error().empty()) << "mutation " << i;
    }
  }
  // Most mutations must be caught; some (a flipped constant, a renamed
  // variable) are legitimately still valid programs.
  EXPECT_LT(accepted, kMutations / 2);
  RecordProperty("accepted", accepted);
  std::printf("%d of %d mutated images accepted (and verified)\n", accepted, kMutations);
}

}  // namespace
}  // namespace ilmr
