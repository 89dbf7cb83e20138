// The diagnostic engine's printed forms and did-you-mean.
#include <gtest/gtest.h>

#include "grammar/diagnostics.h"

namespace ilmr {
namespace {

TEST(Diagnostics, TextFormIsFileLineColSeverityMessageId) {
  SourceManager sm;
  FileId f = sm.Add("task.ilmr", "speed(0.3)\ngoahed(3)\n");
  DiagnosticEngine diags;
  diags.Emit(DiagId::CheckUnknownCommand, {f, 11, 17}, "goahed", "; did you mean `goahead`?");
  ASSERT_EQ(diags.ErrorCount(), 1u);
  EXPECT_EQ(FormatText(sm, diags.All()[0]),
            "task.ilmr:2:1: error: unknown command or skill `goahed`; did you mean `goahead`? "
            "[CheckUnknownCommand]");
}

TEST(Diagnostics, JsonFormCarriesRangeIdAndFixit) {
  SourceManager sm;
  FileId f = sm.Add("a \"q\".ilmr", "goahed(3)\n");
  DiagnosticEngine diags;
  auto& d = diags.Emit(DiagId::CheckUnknownCommand, {f, 0, 6}, "goahed", "");
  d.fixit = FixIt{{f, 0, 6}, "goahead"};
  EXPECT_EQ(FormatJson(sm, d),
            R"({"file":"a \"q\".ilmr","range":{"start":{"line":1,"col":1},"end":{"line":1,"col":7}},)"
            R"("severity":"error","id":"CheckUnknownCommand","message":"unknown command or skill `goahed`",)"
            R"("notes":[],"fixit":{"range":{"start":{"line":1,"col":1},"end":{"line":1,"col":7}},"replacement":"goahead"}})");
}

TEST(Diagnostics, DidYouMeanFindsCloseNamesOnly) {
  std::vector<std::string_view> names = {"goahead", "gotoxy", "turn"};
  EXPECT_EQ(DidYouMean("Goahed", names), "; did you mean `goahead`?");
  EXPECT_EQ(DidYouMean("xyzzy", names), "");
}

TEST(Diagnostics, IdsRoundTripThroughNames) {
  for (size_t i = 0; i < static_cast<size_t>(DiagId::kCount); ++i) {
    auto id = static_cast<DiagId>(i);
    EXPECT_EQ(DiagIdFromName(Info(id).name), id);
  }
}

}  // namespace
}  // namespace ilmr
