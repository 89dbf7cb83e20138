// Program images (.ilmrb): the binary form of a Program, versioned and
// little-endian. Layout:
//   header   magic "ILMRB\0" (6 bytes), u16 format version, u64 robot-model
//            fingerprint, u32 main block, u32 section count       (24 bytes)
//   sections u32 tag (four ASCII letters), u32 payload length, payload;
//            one each of CODE, KONS, STRS, VARS, FILE, SITE, BLKS, SKIL, LINE
//            in that order (version 2 added LINE, the line table: u32 pc +
//            position per entry)
//   trailer  u32 CRC-32 of every byte before it (IEEE 802.3 polynomial,
//            reflected, as zlib's crc32 and `gzip`); nothing after it
//            (version 3 added the trailer).
// Every payload starts with a u32 item count; strings are u32 length + bytes;
// doubles are their IEEE-754 bits as u64. ReadImage trusts no length: after
// magic and version it checks the CRC (so any flipped bit, and any burst of
// up to 32 bits, is rejected before parsing), counts are checked against the
// bytes left before anything is allocated, every section must be consumed
// exactly, and the result passes Verify. docs/RUNTIME.md has the table.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bytecode/program.h"
#include "grammar/result.h"

namespace ilmr {

// Version 2 added the line table, version 3 the CRC-32 trailer; older
// images are refused.
inline constexpr uint16_t kImageVersion = 3;
inline constexpr size_t kImageHeaderBytes = 24;
inline constexpr size_t kImageTrailerBytes = 4;

std::vector<uint8_t> WriteImage(const Program& program);
// The program, or why the bytes are no valid image (the CLI reports it as
// ImageInvalid). Never crashes on any input.
Result<Program> ReadImage(std::span<const uint8_t> bytes);

// CRC-32 (IEEE, reflected, init and final xor 0xFFFFFFFF) of `bytes`.
uint32_t Crc32(std::span<const uint8_t> bytes);
// Rewrites the trailer of an image edited in place (tests, fuzzers) so its
// checksum matches again; an image shorter than the trailer is left as is.
void SealImage(std::vector<uint8_t>& image);

}  // namespace ilmr
