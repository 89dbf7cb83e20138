// The command catalog is the seed's Table 7: 33 commands in four categories,
// each findable by name in any case, each with help and an example.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "grammar/command_catalog.h"

namespace ilmr {
namespace {

TEST(Catalog, HasTheSeedsThirtyThreeCommands) {
  EXPECT_EQ(Catalog().size(), 33u);
  int counts[4] = {};
  for (const auto& c : Catalog()) ++counts[static_cast<int>(c.category)];
  EXPECT_EQ(counts[static_cast<int>(CommandCategory::Define)], 11);
  EXPECT_EQ(counts[static_cast<int>(CommandCategory::Movement)], 8);
  EXPECT_EQ(counts[static_cast<int>(CommandCategory::Action)], 5);
  EXPECT_EQ(counts[static_cast<int>(CommandCategory::Control)], 9);
}

TEST(Catalog, MovementCommandsAreExactlyTheMovementCategoryAndTakeTheLock) {
  for (const auto& c : Catalog()) {
    EXPECT_EQ(c.movement, c.category == CommandCategory::Movement) << c.name;
  }
}

TEST(Catalog, LookupIsCaseInsensitive) {
  EXPECT_EQ(FindCommand("GotoXY"), CommandId::GotoXY);
  EXPECT_EQ(FindCommand("FOLLOWWALL"), CommandId::FollowWall);
  EXPECT_EQ(FindCommand("endif"), std::nullopt);
  EXPECT_EQ(FindCommand("nosuch"), std::nullopt);
}

TEST(Catalog, EveryRowIsDocumented) {
  std::set<std::string> names;
  for (const auto& c : Catalog()) {
    EXPECT_FALSE(c.help.empty()) << c.name;
    EXPECT_FALSE(c.example.empty()) << c.name;
    EXPECT_FALSE(c.forms.empty()) << c.name;
    EXPECT_TRUE(names.insert(std::string(c.name)).second) << "duplicate " << c.name;
    for (const auto& f : c.forms) {
      for (const auto& p : f.params) {
        EXPECT_FALSE(p.help.empty()) << c.name << " " << p.name;
        EXPECT_NE(p.accept, 0) << c.name << " " << p.name;
        EXPECT_EQ((p.accept & kAcceptKeyword) != 0, !p.choices.empty()) << c.name << " " << p.name;
      }
    }
  }
}

TEST(Catalog, ChoicesMatchWholeWordsOnly) {
  const auto& p = Spec(CommandId::FollowWall).forms[0].params[0];
  EXPECT_TRUE(IsChoice(p, "LEFT"));
  EXPECT_TRUE(IsChoice(p, "middle"));
  EXPECT_FALSE(IsChoice(p, "lef"));
  EXPECT_FALSE(IsChoice(p, "left|right"));
}

}  // namespace
}  // namespace ilmr
