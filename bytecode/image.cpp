// Writing and reading .ilmrb images (layout in image.h). The writer appends
// little-endian fields to a byte vector; the reader is a bounds-checked
// cursor whose every read can fail, so a corrupt image gives one message.
#include "bytecode/image.h"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <cstring>
#include <optional>
#include <string>

#include "bytecode/verify.h"
#include "grammar/limits.h"

namespace ilmr {
namespace {

constexpr uint8_t kMagic[6] = {'I', 'L', 'M', 'R', 'B', 0};

// The sections in file order; one table, read by the writer and the reader.
enum class Section : uint8_t {
  Code,
  Constants,
  Strings,
  Variables,
  Files,
  Sites,
  Blocks,
  Skills,
  Lines
};
constexpr const char* kSectionTags[] = {"CODE", "KONS", "STRS", "VARS", "FILE",
                                        "SITE", "BLKS", "SKIL", "LINE"};
constexpr size_t kSectionCount = std::size(kSectionTags);

uint32_t Tag(const char* t) {
  return uint32_t(uint8_t(t[0])) | uint32_t(uint8_t(t[1])) << 8 | uint32_t(uint8_t(t[2])) << 16 |
         uint32_t(uint8_t(t[3])) << 24;
}

constexpr std::array<uint32_t, 256> kCrcTable = [] {
  std::array<uint32_t, 256> t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}();

uint32_t LoadU32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// ---- writer -------------------------------------------------------------------

class Writer {
 public:
  void U8(uint8_t v) { out_.push_back(v); }
  void U16(uint16_t v) { Le(v, 2); }
  void U32(uint32_t v) { Le(v, 4); }
  void U64(uint64_t v) { Le(v, 8); }
  void F64(double v) { U64(std::bit_cast<uint64_t>(v)); }
  void Str(const std::string& s) {
    U32(static_cast<uint32_t>(s.size()));
    out_.insert(out_.end(), s.begin(), s.end());
  }
  void Pos(const SourcePos& p) {
    U32(p.file);
    U32(p.line);
    U32(p.col);
  }
  size_t Size() const { return out_.size(); }
  void PatchU32(size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) out_[at + i] = uint8_t(v >> (8 * i));
  }
  std::vector<uint8_t> Take() { return std::move(out_); }

 private:
  void Le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out_.push_back(uint8_t(v >> (8 * i)));
  }
  std::vector<uint8_t> out_;
};

void WritePayload(Writer& w, const Program& p, Section s) {
  switch (s) {
    case Section::Code:
      w.U32(static_cast<uint32_t>(p.code.size()));
      for (uint32_t word : p.code) w.U32(word);
      break;
    case Section::Constants:
      w.U32(static_cast<uint32_t>(p.constants.size()));
      for (double c : p.constants) w.F64(c);
      break;
    case Section::Strings:
    case Section::Variables:
    case Section::Files: {
      const auto& v = s == Section::Strings     ? p.strings
                      : s == Section::Variables ? p.variables
                                                : p.files;
      w.U32(static_cast<uint32_t>(v.size()));
      for (const std::string& str : v) w.Str(str);
      break;
    }
    case Section::Sites:
      w.U32(static_cast<uint32_t>(p.sites.size()));
      for (const CallSite& c : p.sites) {
        w.U16(static_cast<uint16_t>(c.command));
        w.U8(c.form);
        w.U32(static_cast<uint32_t>(c.binding));
        w.U32(c.text);
        w.Pos(c.pos);
        w.U32(static_cast<uint32_t>(c.args.size()));
        for (const SiteArg& a : c.args) {
          w.U8(static_cast<uint8_t>(a.kind));
          w.U8(a.param);
          w.U32(a.index);
          w.F64(a.number);
          w.U32(a.word);
        }
      }
      break;
    case Section::Blocks:
      w.U32(static_cast<uint32_t>(p.blocks.size()));
      for (const BlockInfo& b : p.blocks) {
        w.U32(b.entry);
        w.U8(static_cast<uint8_t>(b.kind));
        w.U32(static_cast<uint32_t>(b.binding));
        w.U32(b.label);
        w.Pos(b.pos);
        w.U8(b.priority ? 1 : 0);
        w.U32(b.next);
      }
      break;
    case Section::Skills:
      w.U32(static_cast<uint32_t>(p.skills.size()));
      for (const SkillInfo& k : p.skills) {
        w.U32(k.name);
        w.U32(k.nparams);
        w.U32(k.block);
      }
      break;
    case Section::Lines:
      w.U32(static_cast<uint32_t>(p.lines.size()));
      for (const LineEntry& l : p.lines) {
        w.U32(l.pc);
        w.Pos(l.pos);
      }
      break;
  }
}

// ---- reader -------------------------------------------------------------------

// Minimum encoded size of one item of each section, to bound counts.
constexpr size_t kMinItemBytes[] = {
    4, 8, 4, 4, 4, 2 + 1 + 4 + 4 + 12 + 4, 4 + 1 + 4 + 4 + 12 + 1 + 4, 12, 4 + 12};
constexpr size_t kArgBytes = 1 + 1 + 4 + 8 + 4;

class Reader {
 public:
  explicit Reader(std::span<const uint8_t> b) : b_(b) {}
  bool Failed() const { return failed_; }
  size_t Left() const { return b_.size() - at_; }
  uint64_t Le(int n) {
    if (failed_ || Left() < size_t(n)) {
      failed_ = true;
      return 0;
    }
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t(b_[at_ + i]) << (8 * i);
    at_ += n;
    return v;
  }
  uint8_t U8() { return static_cast<uint8_t>(Le(1)); }
  uint16_t U16() { return static_cast<uint16_t>(Le(2)); }
  uint32_t U32() { return static_cast<uint32_t>(Le(4)); }
  uint64_t U64() { return Le(8); }
  double F64() { return std::bit_cast<double>(U64()); }
  // A count of items of at least `item_bytes` each; fails when they cannot fit.
  uint32_t Count(size_t item_bytes) {
    uint32_t n = U32();
    if (!failed_ && size_t(n) > Left() / item_bytes) failed_ = true;
    return failed_ ? 0 : n;
  }
  std::string Str() {
    uint32_t n = Count(1);
    if (failed_) return {};
    std::string s(reinterpret_cast<const char*>(b_.data() + at_), n);
    at_ += n;
    return s;
  }
  SourcePos Pos() {
    SourcePos p;
    p.file = U32();
    p.line = U32();
    p.col = U32();
    return p;
  }

 private:
  std::span<const uint8_t> b_;
  size_t at_ = 0;
  bool failed_ = false;
};

void ReadStrings(Reader& r, std::vector<std::string>& out) {
  uint32_t n = r.Count(4);
  out.reserve(n);
  for (uint32_t i = 0; i < n && !r.Failed(); ++i) out.push_back(r.Str());
}

void ReadSites(Reader& r, std::vector<CallSite>& out) {
  uint32_t n = r.Count(kMinItemBytes[size_t(Section::Sites)]);
  out.reserve(n);
  for (uint32_t i = 0; i < n && !r.Failed(); ++i) {
    CallSite c;
    c.command = static_cast<CommandId>(r.U16());
    c.form = r.U8();
    c.binding = static_cast<int32_t>(r.U32());
    c.text = r.U32();
    c.pos = r.Pos();
    uint32_t nargs = r.Count(kArgBytes);
    c.args.reserve(nargs);
    for (uint32_t j = 0; j < nargs && !r.Failed(); ++j) {
      SiteArg a;
      a.kind = static_cast<SiteArg::Kind>(r.U8());
      a.param = r.U8();
      a.index = r.U32();
      a.number = r.F64();
      a.word = r.U32();
      c.args.push_back(a);
    }
    out.push_back(std::move(c));
  }
}

// Reads one block; a priority byte other than 0/1 fails the read.
void ReadBlocks(Reader& r, std::vector<BlockInfo>& out, bool& bad_flag) {
  uint32_t n = r.Count(kMinItemBytes[size_t(Section::Blocks)]);
  out.reserve(n);
  for (uint32_t i = 0; i < n && !r.Failed(); ++i) {
    BlockInfo b;
    b.entry = r.U32();
    b.kind = static_cast<BlockKind>(r.U8());
    b.binding = static_cast<int32_t>(r.U32());
    b.label = r.U32();
    b.pos = r.Pos();
    uint8_t prio = r.U8();
    if (prio > 1) bad_flag = true;
    b.priority = prio == 1;
    b.next = r.U32();
    out.push_back(b);
  }
}

void ReadPayload(Reader& r, Program& p, Section s, bool& bad_flag) {
  switch (s) {
    case Section::Code: {
      uint32_t n = r.Count(4);
      p.code.reserve(n);
      for (uint32_t i = 0; i < n && !r.Failed(); ++i) p.code.push_back(r.U32());
      break;
    }
    case Section::Constants: {
      uint32_t n = r.Count(8);
      p.constants.reserve(n);
      for (uint32_t i = 0; i < n && !r.Failed(); ++i) p.constants.push_back(r.F64());
      break;
    }
    case Section::Strings:
      ReadStrings(r, p.strings);
      break;
    case Section::Variables:
      ReadStrings(r, p.variables);
      break;
    case Section::Files:
      ReadStrings(r, p.files);
      break;
    case Section::Sites:
      ReadSites(r, p.sites);
      break;
    case Section::Blocks:
      ReadBlocks(r, p.blocks, bad_flag);
      break;
    case Section::Skills: {
      uint32_t n = r.Count(kMinItemBytes[size_t(Section::Skills)]);
      p.skills.reserve(n);
      for (uint32_t i = 0; i < n && !r.Failed(); ++i) {
        SkillInfo k;
        k.name = r.U32();
        k.nparams = r.U32();
        k.block = r.U32();
        p.skills.push_back(k);
      }
      break;
    }
    case Section::Lines: {
      uint32_t n = r.Count(kMinItemBytes[size_t(Section::Lines)]);
      p.lines.reserve(n);
      for (uint32_t i = 0; i < n && !r.Failed(); ++i) {
        LineEntry l;
        l.pc = r.U32();
        l.pos = r.Pos();
        p.lines.push_back(l);
      }
      break;
    }
  }
}

std::optional<std::string> ReadHeader(Reader& r, Program& p) {
  for (uint8_t m : kMagic) {
    if (r.U8() != m) return std::string("not an ILMR program image (bad magic)");
  }
  uint16_t version = r.U16();
  if (r.Failed()) return std::string("truncated header");
  if (version != kImageVersion) {
    return fmt::format("format version {}; this toolchain reads version {}", version,
                       kImageVersion);
  }
  p.model_fingerprint = r.U64();
  p.main_block = r.U32();
  uint32_t sections = r.U32();
  if (r.Failed()) return std::string("truncated header");
  if (sections != kSectionCount) {
    return fmt::format("{} sections; a version {} image has {}", sections, kImageVersion,
                       kSectionCount);
  }
  return std::nullopt;
}

std::optional<std::string> ReadSections(std::span<const uint8_t> bytes, Program& p) {
  Reader r(bytes);
  if (auto e = ReadHeader(r, p)) return e;
  size_t at = kImageHeaderBytes;
  for (size_t i = 0; i < kSectionCount; ++i) {
    Reader h(bytes.subspan(at));
    uint32_t tag = h.U32();
    uint32_t len = h.U32();
    if (h.Failed()) return fmt::format("truncated before section {}", kSectionTags[i]);
    if (tag != Tag(kSectionTags[i])) {
      return fmt::format("expected section {} at byte {}", kSectionTags[i], at);
    }
    at += 8;
    if (len > bytes.size() - at) {
      return fmt::format("section {} claims {} bytes, only {} are left", kSectionTags[i], len,
                         bytes.size() - at);
    }
    Reader body(bytes.subspan(at, len));
    bool bad_flag = false;
    ReadPayload(body, p, static_cast<Section>(i), bad_flag);
    if (body.Failed())
      return fmt::format("section {} is truncated or its counts are corrupt", kSectionTags[i]);
    if (bad_flag)
      return fmt::format("section {} has a flag byte other than 0 or 1", kSectionTags[i]);
    if (body.Left() != 0) {
      return fmt::format("section {} has {} bytes after its contents", kSectionTags[i],
                         body.Left());
    }
    at += len;
  }
  if (at != bytes.size()) return fmt::format("{} bytes after the last section", bytes.size() - at);
  return std::nullopt;
}

}  // namespace

std::vector<uint8_t> WriteImage(const Program& p) {
  Writer w;
  for (uint8_t m : kMagic) w.U8(m);
  w.U16(kImageVersion);
  w.U64(p.model_fingerprint);
  w.U32(p.main_block);
  w.U32(static_cast<uint32_t>(kSectionCount));
  for (size_t i = 0; i < kSectionCount; ++i) {
    w.U32(Tag(kSectionTags[i]));
    const size_t len_at = w.Size();
    w.U32(0);
    WritePayload(w, p, static_cast<Section>(i));
    w.PatchU32(len_at, static_cast<uint32_t>(w.Size() - len_at - 4));
  }
  std::vector<uint8_t> out = w.Take();
  const uint32_t crc = Crc32(out);
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(crc >> (8 * i)));
  return out;
}

uint32_t Crc32(std::span<const uint8_t> bytes) {
  uint32_t c = 0xFFFFFFFFu;
  for (uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void SealImage(std::vector<uint8_t>& image) {
  if (image.size() < kImageTrailerBytes) return;
  const size_t n = image.size() - kImageTrailerBytes;
  const uint32_t crc = Crc32(std::span(image).first(n));
  for (size_t i = 0; i < 4; ++i) image[n + i] = uint8_t(crc >> (8 * i));
}

Result<Program> ReadImage(std::span<const uint8_t> bytes) {
  if (bytes.size() > limits::kMaxImageBytes) {
    return Error{
        fmt::format("image is {} bytes; the limit is {}", bytes.size(), limits::kMaxImageBytes)};
  }
  Program p;
  {
    // Magic and version first, so a wrong file or an old image says so
    // rather than "checksum mismatch".
    Reader r(bytes);
    if (auto e = ReadHeader(r, p)) return Error{*e};
  }
  if (bytes.size() < kImageHeaderBytes + kImageTrailerBytes) return Error{"truncated image"};
  const auto body = bytes.first(bytes.size() - kImageTrailerBytes);
  const uint32_t stored = LoadU32(bytes.data() + body.size());
  const uint32_t actual = Crc32(body);
  if (stored != actual) {
    return Error{fmt::format(
        "checksum mismatch (stored {:08x}, computed {:08x}): the image is corrupt or truncated",
        stored, actual)};
  }
  if (auto e = ReadSections(body, p)) return Error{*e};
  auto v = Verify(p);
  if (!v) return Error{v.error()};
  return p;
}

}  // namespace ilmr
