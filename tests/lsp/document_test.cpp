// Document text, edits and LSP positions (tools/lsp/document.h) and file
// URIs (uri.h): UTF-16 and UTF-8 columns around non-ASCII text, clamping of
// out-of-range positions, incremental edits.
#include "tools/lsp/document.h"

#include <gtest/gtest.h>

#include "tools/lsp/uri.h"

namespace ilmr::lsp {
namespace {

constexpr auto U16 = PositionEncoding::Utf16;
constexpr auto U8 = PositionEncoding::Utf8;

TEST(LspDocument, ColumnsCountUtf16UnitsOrBytes) {
  // ä: 2 bytes, 1 unit; 🤖: 4 bytes, 2 units (a surrogate pair).
  Document d("file:///t", "x\n\xc3\xa4\xf0\x9f\xa4\x96y\n", 1);
  uint32_t y = 2 + 2 + 4;
  EXPECT_EQ(d.At(y, U16).line, 1u);
  EXPECT_EQ(d.At(y, U16).character, 3u);
  EXPECT_EQ(d.At(y, U8).character, 6u);
  EXPECT_EQ(d.Offset({1, 3}, U16), y);
  EXPECT_EQ(d.Offset({1, 6}, U8), y);
  // Inside the surrogate pair or inside a UTF-8 sequence: the character's start.
  EXPECT_EQ(d.Offset({1, 2}, U16), 4u);
  EXPECT_EQ(d.Offset({1, 4}, U8), 4u);
}

TEST(LspDocument, OutOfRangePositionsClamp) {
  Document d("file:///t", "ab\r\ncd", 1);
  EXPECT_EQ(d.Offset({0, 99}, U16), 2u);  // before the \r\n
  EXPECT_EQ(d.Offset({9, 0}, U16), 6u);   // end of text
  EXPECT_EQ(d.At(999, U16).line, 1u);
  EXPECT_EQ(d.At(999, U16).character, 2u);
  EXPECT_EQ(d.Line(0), "ab");
}

TEST(LspDocument, IncrementalEdits) {
  Document d("file:///t", "speed(0.3)\nturn(left)\n", 1);
  d.Replace({1, 5}, {1, 9}, "right", U16);
  EXPECT_EQ(d.Text(), "speed(0.3)\nturn(right)\n");
  d.Replace({0, 0}, {0, 0}, "// ü\n", U16);
  EXPECT_EQ(d.LineCount(), 4u);
  // Reversed range: still one replacement.
  d.Replace({2, 4}, {2, 0}, "TURN", U16);
  EXPECT_EQ(d.Line(2), "TURN(right)");
  // A range past the end appends.
  d.Replace({40, 0}, {50, 0}, "stop\n", U16);
  EXPECT_EQ(d.Text().substr(d.Text().size() - 5), "stop\n");
}

TEST(LspUri, PercentEncodingRoundTrips) {
  EXPECT_EQ(UriToPath("file:///home/a%20b/x.ilmr"), "/home/a b/x.ilmr");
  EXPECT_EQ(UriToPath("file://localhost/srv/x"), "/srv/x");
  EXPECT_FALSE(UriToPath("untitled:Untitled-1").has_value());
  EXPECT_EQ(PathToUri("/home/Größe x.ilmr"), "file:///home/Gr%C3%B6%C3%9Fe%20x.ilmr");
  EXPECT_EQ(UriToPath(PathToUri("/home/Größe x.ilmr")), "/home/Größe x.ilmr");
  EXPECT_EQ(UriToPath("file:///bad%zz%"), "/bad%zz%");
}

}  // namespace
}  // namespace ilmr::lsp
