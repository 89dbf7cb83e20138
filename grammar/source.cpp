// Line tables for source files: offset -> line:col by binary search.
#include "grammar/source.h"

#include <algorithm>
#include <string>

namespace ilmr {

std::string_view SkipByteOrderMark(std::string_view text) {
  if (text.substr(0, kByteOrderMark.size()) == kByteOrderMark)
    text.remove_prefix(kByteOrderMark.size());
  return text;
}

size_t LineEndLength(std::string_view text, size_t i) {
  if (i >= text.size()) return 0;
  if (text[i] == '\n') return 1;
  if (text[i] == '\r') return i + 1 < text.size() && text[i + 1] == '\n' ? 2 : 1;
  return 0;
}

SourceFile::SourceFile(std::string name, std::string text)
    : name_(std::move(name)), text_(std::move(text)) {
  if (std::string_view(text_).substr(0, kByteOrderMark.size()) == kByteOrderMark)
    text_.erase(0, kByteOrderMark.size());
  line_starts_.push_back(0);
  for (uint32_t i = 0; i < text_.size(); ++i) {
    if (size_t n = LineEndLength(text_, i)) {
      i += static_cast<uint32_t>(n - 1);
      line_starts_.push_back(i + 1);
    }
  }
}

LineCol SourceFile::Position(uint32_t offset) const {
  auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
  uint32_t line = static_cast<uint32_t>(it - line_starts_.begin());
  return {line, offset - line_starts_[line - 1] + 1};
}

uint32_t SourceFile::LineStart(uint32_t line) const {
  if (line == 0) return 0;
  if (line > line_starts_.size()) return static_cast<uint32_t>(text_.size());
  return line_starts_[line - 1];
}

std::string_view SourceFile::LineText(uint32_t line) const {
  uint32_t b = LineStart(line);
  uint32_t e =
      line < line_starts_.size() ? line_starts_[line] : static_cast<uint32_t>(text_.size());
  std::string_view s(text_.data() + b, e - b);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

FileId SourceManager::Add(std::string name, std::string text) {
  files_.push_back(std::make_unique<SourceFile>(std::move(name), std::move(text)));
  return static_cast<FileId>(files_.size() - 1);
}

std::string_view SourceManager::Text(SourceRange r) const {
  if (!r.Valid()) return {};
  std::string_view t = File(r.file).Text();
  if (r.begin > t.size()) return {};
  return t.substr(r.begin, std::min<size_t>(r.end, t.size()) - r.begin);
}

}  // namespace ilmr
