#include "g2p/data/window.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace g2p::data {
namespace {

Window WindowOf(const std::string& gesture, double since_onset, float tau_x) {
  Window w;
  w.gesture = gesture;
  w.since_onset_s = since_onset;
  w.tau = {tau_x, -1.0f};
  w.deltas = {0.1f, 0.2f};
  return w;
}

TEST(WindowShapeTest, DefaultsAndEquality) {
  const WindowShape s;
  EXPECT_EQ(s, (WindowShape{10, 10, 64, 64}));
  EXPECT_FALSE(s == (WindowShape{10, 10, 64, 32}));
  EXPECT_LT(kNoOnset, -1e6) << "no real onset time can be mistaken for 'unknown'";
  EXPECT_EQ(Window{}.since_onset_s, kNoOnset);
}

TEST(InMemoryWindowsTest, HoldsWindowsInOrderWithTheirOnsetAndGesture) {
  InMemoryWindows windows(WindowShape{2, 3, 8, 6});
  EXPECT_EQ(windows.size(), 0);
  EXPECT_EQ(windows.shape(), (WindowShape{2, 3, 8, 6}));
  windows.Add(WindowOf("left", 1.5, 3.0f));
  windows.Add(WindowOf("right", kNoOnset, 4.0f));
  ASSERT_EQ(windows.size(), 2);
  Window out;
  windows.Get(1, &out);
  EXPECT_EQ(out.gesture, "right");
  EXPECT_EQ(out.tau[0], 4.0f);
  EXPECT_EQ(out.deltas, (std::vector<float>{0.1f, 0.2f}));
  EXPECT_EQ(windows.SinceOnset(0), 1.5);
  EXPECT_EQ(windows.SinceOnset(1), kNoOnset);
  EXPECT_EQ(windows.GestureOf(0), "left");
  // every window its own demonstration (the WindowSource default)
  EXPECT_EQ(windows.DemoOf(0), 0);
  EXPECT_EQ(windows.DemoOf(1), 1);
  EXPECT_THROW(windows.Get(2, &out), std::out_of_range);
  EXPECT_THROW(windows.SinceOnset(-1), std::out_of_range);
}

// a source that implements only the required members gets the documented defaults
class BareSource : public WindowSource {
 public:
  WindowShape shape() const override { return {}; }
  int64_t size() const override { return 3; }
  void Get(int64_t, Window* out) const override { *out = Window{}; }
};

TEST(WindowSourceTest, DefaultsAreUnknownOnsetNoGestureOneDemoPerWindow) {
  const BareSource s;
  EXPECT_EQ(s.SinceOnset(2), kNoOnset);
  EXPECT_EQ(s.GestureOf(2), "");
  EXPECT_EQ(s.DemoOf(2), 2);
}

}  // namespace
}  // namespace g2p::data
