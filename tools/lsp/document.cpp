// Document text, edits and the offset <-> position conversion (document.h).
#include "tools/lsp/document.h"

#include <algorithm>

namespace ilmr::lsp {
namespace {

// Byte length of the UTF-8 sequence starting with `lead` (1 for stray bytes,
// so malformed text still advances).
uint32_t SequenceLength(unsigned char lead) {
  if (lead < 0xC0) return 1;
  if (lead < 0xE0) return 2;
  if (lead < 0xF0) return 3;
  return 4;
}

}  // namespace

std::string_view EncodingName(PositionEncoding e) {
  return NameIn(kEncodingNames, e);
}

uint32_t EncodedLength(std::string_view s, PositionEncoding enc) {
  if (enc == PositionEncoding::Utf8) return static_cast<uint32_t>(s.size());
  uint32_t units = 0;
  for (size_t i = 0; i < s.size();) {
    uint32_t n = SequenceLength(static_cast<unsigned char>(s[i]));
    // Four-byte sequences are outside the BMP: a surrogate pair.
    units += n == 4 ? 2 : 1;
    i += n;
  }
  return units;
}

Document::Document(std::string uri, std::string text, int64_t version)
    : uri_(std::move(uri)), text_(std::move(text)), version_(version) {
  Reindex();
}

void Document::SetText(std::string text) {
  text_ = std::move(text);
  Reindex();
}

void Document::Replace(Position from, Position to, std::string_view text, PositionEncoding enc) {
  uint32_t b = Offset(from, enc);
  uint32_t e = Offset(to, enc);
  if (e < b) std::swap(b, e);
  text_.replace(b, e - b, text);
  Reindex();
}

void Document::Reindex() {
  line_starts_.assign(1, 0);
  for (uint32_t i = 0; i < text_.size(); ++i) {
    if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }
}

uint32_t Document::LineStart(uint32_t line) const {
  if (line >= line_starts_.size()) return static_cast<uint32_t>(text_.size());
  return line_starts_[line];
}

std::string_view Document::Line(uint32_t line) const {
  if (line >= line_starts_.size()) return {};
  uint32_t b = line_starts_[line];
  uint32_t e =
      line + 1 < line_starts_.size() ? line_starts_[line + 1] : static_cast<uint32_t>(text_.size());
  std::string_view s(text_.data() + b, e - b);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

uint32_t Document::Offset(Position p, PositionEncoding enc) const {
  if (p.line >= line_starts_.size()) return static_cast<uint32_t>(text_.size());
  std::string_view line = Line(p.line);
  uint32_t base = line_starts_[p.line];
  if (enc == PositionEncoding::Utf8) {
    uint32_t c = std::min<uint32_t>(p.character, static_cast<uint32_t>(line.size()));
    // Never split a multi-byte character: back up to its first byte.
    while (c > 0 && c < line.size() && (static_cast<unsigned char>(line[c]) & 0xC0) == 0x80) --c;
    return base + c;
  }
  uint32_t units = 0;
  size_t i = 0;
  while (i < line.size()) {
    uint32_t n = SequenceLength(static_cast<unsigned char>(line[i]));
    uint32_t w = n == 4 ? 2 : 1;
    if (units + w > p.character) break;
    units += w;
    i += n;
  }
  return base + static_cast<uint32_t>(std::min(i, line.size()));
}

Position Document::At(uint32_t offset, PositionEncoding enc) const {
  offset = std::min<uint32_t>(offset, static_cast<uint32_t>(text_.size()));
  auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
  uint32_t line = static_cast<uint32_t>(it - line_starts_.begin()) - 1;
  uint32_t base = line_starts_[line];
  std::string_view before(text_.data() + base, offset - base);
  return {line, EncodedLength(before, enc)};
}

}  // namespace ilmr::lsp
