// The gesture table (g2p/core/gesture.h): names, orders, mirror images, model folders.
#include "g2p/core/gesture.h"

#include <gtest/gtest.h>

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
                                                   Gesture::kLeft, Gesture::kRight}));
  EXPECT_EQ(StudyGestureNames(), (std::vector<std::string>{"circle", "follow", "left", "right"}));
  EXPECT_EQ(CollectGestures(), (std::vector<Gesture>{Gesture::kLeft, Gesture::kRight,
                                                     Gesture::kCircle, Gesture::kFollow,
                                                     Gesture::kNone}));
}

TEST(GestureTable, MirrorImagesAndModels) {
  EXPECT_EQ(InfoOf(Gesture::kLeft).mirror, "right");
  EXPECT_EQ(InfoOf(Gesture::kRight).mirror, "left");
  EXPECT_EQ(InfoOf(Gesture::kCircle).mirror, "");  // a clockwise circle answers nothing
  EXPECT_EQ(InfoOf(Gesture::kFollow).mirror, "follow");
  EXPECT_EQ(InfoOf(Gesture::kLeft).model, "left_right");
  EXPECT_EQ(InfoOf(Gesture::kRight).model, "left_right");
  EXPECT_EQ(InfoOf(Gesture::kCircle).model, "circle");
  EXPECT_EQ(InfoOf(Gesture::kNone).model, "");
}

}  // namespace
}  // namespace g2p
