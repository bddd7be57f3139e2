// The gesture table (g2p/core/gesture.h): names, orders, mirror images, model folders.
#include "g2p/core/gesture.h"

#include <gtest/gtest.h>

#include "g2p/core/config.h"
#include "g2p_test_support.h"

namespace g2p {
namespace {

TEST(GestureTable, NamesRoundTripAndUnknownNamesListTheKnownOnes) {
  for (const auto& info : Gestures()) {
    EXPECT_EQ(ParseGesture(info.name), info.gesture);
    EXPECT_EQ(&InfoOf(info.gesture), &info);
  }
  const std::string e = test_support::ErrorOf([] { ParseGesture("wave"); });
  EXPECT_NE(e.find("'wave'"), std::string::npos);
  EXPECT_NE(e.find("none|circle|follow|left|right"), std::string::npos);
}

TEST(GestureTable, StudyAndCollectionOrders) {
  // the study's tables and trial seeds, and the collection's plan, depend on these orders
  EXPECT_EQ(StudyGestures(), (std::vector<Gesture>{Gesture::kCircle, Gesture::kFollow,
                                                   Gesture::kLeft, Gesture::kRight,
                                                   Gesture::kNone}));
  EXPECT_EQ(StudyGestureNames(),
            (std::vector<std::string>{"circle", "follow", "left", "right", "none"}));
  // the paper's tables and statistics keep its four gestures
  EXPECT_EQ(PaperGestureNames(), (std::vector<std::string>{"circle", "follow", "left", "right"}));
  EXPECT_EQ(CollectGestures(),
            (std::vector<Gesture>{Gesture::kLeft, Gesture::kRight, Gesture::kCircle,
                                  Gesture::kFollow, Gesture::kNone}));
}

TEST(GestureTable, MirrorImagesAndModels) {
  EXPECT_EQ(InfoOf(Gesture::kLeft).mirror, "right");
  EXPECT_EQ(InfoOf(Gesture::kRight).mirror, "left");
  EXPECT_EQ(InfoOf(Gesture::kCircle).mirror, "");  // a clockwise circle answers nothing
  EXPECT_EQ(InfoOf(Gesture::kFollow).mirror, "follow");
  EXPECT_EQ(InfoOf(Gesture::kLeft).model, "left_right");
  EXPECT_EQ(InfoOf(Gesture::kRight).model, "left_right");
  EXPECT_EQ(InfoOf(Gesture::kCircle).model, "circle");
  // a per-gesture family meets a person who does not gesture with its left/right network
  EXPECT_EQ(InfoOf(Gesture::kNone).model, "left_right");
}

// A count per gesture as a config block: one key per table row, in the block's order.
struct CountsFile {
  GestureCounts study{GestureCounts::Order::kStudy, "trials", {{Gesture::kLeft, 3}}};
  GestureCounts collect{GestureCounts::Order::kCollect, "episodes", {}, /*min_total=*/1};
  template <class V>
  void Visit(V& v) {
    v("study", study);
    v("collect", collect);
  }
};

TEST(GestureCounts, KeysAreTheTablesNamesInTheBlocksOrder) {
  CountsFile f;
  EXPECT_EQ(f.study[Gesture::kLeft], 3);
  EXPECT_EQ(f.study[Gesture::kCircle], 0) << "gestures without a default start at 0";
  EXPECT_EQ(f.study.gestures(), StudyGestures());
  EXPECT_EQ(f.collect.gestures(), CollectGestures());
  f = ParseConfigString<CountsFile>(
      "study: {circle: 1, follow: 2, right: 4}\ncollect: {none: 5, left: 6}\n", "c.yaml");
  EXPECT_EQ(f.study[Gesture::kCircle], 1);
  EXPECT_EQ(f.study[Gesture::kLeft], 3) << "a key the file leaves out keeps its default";
  EXPECT_EQ(f.study.total(), 1 + 2 + 3 + 4);
  EXPECT_EQ(f.collect[Gesture::kNone], 5);
  EXPECT_EQ(f.collect.total(), 11);
  // written back in the table's orders, with the docs as comments
  const std::string yaml = ToYaml(f);
  EXPECT_LT(yaml.find("circle: 1"), yaml.find("right: 4"));
  EXPECT_LT(yaml.find("left: 6"), yaml.find("none: 5"));
  EXPECT_NE(yaml.find("trials of the circle gesture"), std::string::npos);
  EXPECT_NE(yaml.find("episodes without a gesture"), std::string::npos);
}

TEST(GestureCounts, ErrorsNameTheKey) {
  // a misspelt gesture is no key at all
  EXPECT_NE(test_support::ErrorOf([] {
              ParseConfigString<CountsFile>("study: {nonne: 1}\n", "c.yaml");
            }).find("study.nonne"),
            std::string::npos);
  EXPECT_NE(test_support::ErrorOf([] {
              ParseConfigString<CountsFile>("collect: {lefft: 1}\n", "c.yaml");
            }).find("collect.lefft"),
            std::string::npos);
  CountsFile f;
  f.collect[Gesture::kFollow] = -2;
  EXPECT_NE(test_support::ErrorOf([&] { f.collect.Validate(); }).find("follow: -2"),
            std::string::npos);
  f.collect[Gesture::kFollow] = 0;
  EXPECT_NE(test_support::ErrorOf([&] { f.collect.Validate(); }).find("at least 1 needed"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p
