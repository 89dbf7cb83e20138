// Source files and ranges: the one place that turns byte offsets into the
// line:col positions every diagnostic, AST node and trace event carries.
// Files are owned by a SourceManager; everything else holds a FileId and
// byte offsets, so ranges stay valid and cheap to copy.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace ilmr {

using FileId = uint32_t;
inline constexpr FileId kNoFile = UINT32_MAX;

// A half-open byte range [begin, end) in one file.
struct SourceRange {
  FileId file = kNoFile;
  uint32_t begin = 0;
  uint32_t end = 0;

  bool Valid() const { return file != kNoFile; }
  static SourceRange Join(SourceRange a, SourceRange b) {
    if (!a.Valid()) return b;
    if (!b.Valid()) return a;
    return {a.file, a.begin < b.begin ? a.begin : b.begin, a.end > b.end ? a.end : b.end};
  }
};

// 1-based line and column; columns count bytes, as compilers print them.
struct LineCol {
  uint32_t line = 0;
  uint32_t col = 0;
};

// The UTF-8 byte-order mark some editors put first in a text file. Every
// text input (task, skill, ROBO.INI, world) skips it: SourceFile drops it on
// construction, so offsets and columns count from the first real character.
inline constexpr std::string_view kByteOrderMark = "\xEF\xBB\xBF";
// `text` without a leading byte-order mark.
std::string_view SkipByteOrderMark(std::string_view text);
// Line ends are `\n`, `\r\n` and a lone `\r` (old Mac files), in every text
// input. The length of the line end starting at `text[i]` (1 or 2), or 0
// when there is none.
size_t LineEndLength(std::string_view text, size_t i);

// A file's text and line table. A leading byte-order mark is dropped.
class SourceFile {
 public:
  SourceFile(std::string name, std::string text);
  const std::string& Name() const { return name_; }
  std::string_view Text() const { return text_; }
  LineCol Position(uint32_t offset) const;
  // Offset of the first byte of 1-based `line` (clamped to the file).
  uint32_t LineStart(uint32_t line) const;
  uint32_t LineCount() const { return static_cast<uint32_t>(line_starts_.size()); }
  std::string_view LineText(uint32_t line) const;

 private:
  std::string name_;
  std::string text_;
  std::vector<uint32_t> line_starts_;
};

class SourceManager {
 public:
  FileId Add(std::string name, std::string text);
  const SourceFile& File(FileId id) const { return *files_.at(id); }
  size_t FileCount() const { return files_.size(); }
  LineCol Begin(SourceRange r) const { return File(r.file).Position(r.begin); }
  LineCol End(SourceRange r) const { return File(r.file).Position(r.end); }
  std::string_view Text(SourceRange r) const;

 private:
  std::vector<std::unique_ptr<SourceFile>> files_;
};

}  // namespace ilmr
