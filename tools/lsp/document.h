// An open text document of the language server: its text, version and line
// table, edits applied as the client sends them (whole text or ranges), and
// the conversion between byte offsets (what the frontend's SourceRange holds)
// and LSP positions, whose `character` counts UTF-16 code units or UTF-8
// bytes depending on the encoding negotiated at initialize. Positions past
// the end of a line or of the document are clamped, as LSP 3.17 asks.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "grammar/enum_names.h"

namespace ilmr::lsp {

// The position encodings of LSP 3.17 (`positionEncodings`), by their names.
// clang-format off
#define ILMR_POSITION_ENCODINGS(X) X(Utf16, "utf-16") X(Utf8, "utf-8")
// clang-format on
enum class PositionEncoding : uint8_t { ILMR_POSITION_ENCODINGS(ILMR_ENUMERATOR) };
inline constexpr std::string_view kEncodingNames[] = {ILMR_POSITION_ENCODINGS(ILMR_ENUM_NAME)};
std::string_view EncodingName(PositionEncoding e);

// An LSP Position: 0-based line and character (in the negotiated encoding).
struct Position {
  uint32_t line = 0;
  uint32_t character = 0;
};

class Document {
 public:
  Document(std::string uri, std::string text, int64_t version);

  const std::string& Uri() const { return uri_; }
  std::string_view Text() const { return text_; }
  int64_t Version() const { return version_; }
  void SetVersion(int64_t v) { version_ = v; }
  uint32_t LineCount() const { return static_cast<uint32_t>(line_starts_.size()); }

  // Replaces the whole text.
  void SetText(std::string text);
  // Replaces [from, to) (clamped, swapped when reversed) with `text`.
  void Replace(Position from, Position to, std::string_view text, PositionEncoding enc);

  // Byte offset of a position; characters past the line's end give its end
  // (before any `\r\n`), lines past the last give the end of the text.
  uint32_t Offset(Position p, PositionEncoding enc) const;
  // Position of a byte offset (clamped to the text).
  Position At(uint32_t offset, PositionEncoding enc) const;
  // The line's text without its line ending.
  std::string_view Line(uint32_t line) const;
  uint32_t LineStart(uint32_t line) const;

 private:
  void Reindex();

  std::string uri_;
  std::string text_;
  int64_t version_ = 0;
  std::vector<uint32_t> line_starts_;
};

// Length of `s` in the encoding's code units.
uint32_t EncodedLength(std::string_view s, PositionEncoding enc);

}  // namespace ilmr::lsp
