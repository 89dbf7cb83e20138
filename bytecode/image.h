// Program images (.ilmrb): the binary form of a Program, versioned and
// little-endian. Layout:
//   header   magic "ILMRB\0" (6 bytes), u16 format version, u64 robot-model
//            fingerprint, u32 main block, u32 section count       (24 bytes)
//   sections u32 tag (four ASCII letters), u32 payload length, payload;
//            one each of CODE, KONS, STRS, VARS, FILE, SITE, BLKS, SKIL, LINE
//            in that order, nothing after the last. (Version 2 added LINE,
//            the line table: u32 pc + position per entry.)
// Every payload starts with a u32 item count; strings are u32 length + bytes;
// doubles are their IEEE-754 bits as u64. ReadImage trusts no length: counts
// are checked against the bytes left before anything is allocated, every
// section must be consumed exactly, and the result passes Verify.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "bytecode/program.h"
#include "grammar/result.h"

namespace ilmr {

inline constexpr uint16_t kImageVersion = 2;
inline constexpr size_t kImageHeaderBytes = 24;

std::vector<uint8_t> WriteImage(const Program& program);
// The program, or why the bytes are no valid image (the CLI reports it as
// ImageInvalid). Never crashes on any input.
Result<Program> ReadImage(std::span<const uint8_t> bytes);

}  // namespace ilmr
