// Directive comments name a task's robot and world; prose does not.
#include "frontend/lexer_directive.h"

#include <gtest/gtest.h>

namespace ilmr {
namespace {

TEST(LeadingDirective, ReadsKeyValueCommentsBeforeTheFirstStatement) {
  EXPECT_EQ(LeadingDirective("// robot: WorkPartner\ngoahead(1)\n", "robot"), "workpartner");
  EXPECT_EQ(LeadingDirective("// a task\n\n//   world:  yard  \n", "world"), "yard");
  EXPECT_EQ(LeadingDirective("// robot: moro\n// world: office\n", "world"), "office");
}

TEST(LeadingDirective, IgnoresProseAndCommentsAfterTheFirstStatement) {
  EXPECT_EQ(LeadingDirective("// World: office. Robot: moro.\n", "robot"), "");
  EXPECT_EQ(LeadingDirective("// see the robot: moro\n", "robot"), "");
  EXPECT_EQ(LeadingDirective("goahead(1)\n// robot: moro\n", "robot"), "");
  EXPECT_EQ(LeadingDirective("// robots: moro\n", "robot"), "");
  EXPECT_EQ(LeadingDirective("", "robot"), "");
}

}  // namespace
}  // namespace ilmr
