// The synthetic windows (g2p/model/synthetic.h): a pixels -> deltas mapping a net can learn.
#include "g2p/model/synthetic.h"

#include <gtest/gtest.h>

#include <vector>

#include "g2p/core/error.h"

namespace g2p::model {
namespace {

// mean column of the bright (blob) pixels of frame t
double BlobColumn(const data::Window& w, int s, int t) {
  double sum = 0;
  int n = 0;
  const uint8_t* frame = w.rgb.data() + size_t(t) * s * s * 3;
  for (int y = 0; y < s; ++y)
    for (int x = 0; x < s; ++x)
      if (frame[(size_t(y) * s + x) * 3] >= 200) sum += x, ++n;
  return n > 0 ? sum / n : -1;
}

TEST(SyntheticWindows, AlternateLeftRightWithTheBlobOnTheirSide) {
  const data::WindowShape shape{3, 4, 32, 16};
  const auto windows = MakeSyntheticWindows(shape, 6, 9);
  ASSERT_EQ(windows.size(), 6);
  EXPECT_EQ(windows.shape(), shape);
  for (int i = 0; i < 6; ++i) {
    data::Window w;
    windows.Get(i, &w);
    const bool left = i % 2 == 0;
    EXPECT_EQ(w.gesture, left ? "left" : "right");
    EXPECT_EQ(windows.GestureOf(i), w.gesture);
    ASSERT_EQ(w.rgb.size(), 3u * 32 * 32 * 3);
    ASSERT_EQ(w.occupancy.size(), 3u * 16 * 16);
    ASSERT_EQ(w.deltas.size(), 8u);
    const double column = BlobColumn(w, 32, 0);
    ASSERT_GE(column, 0) << "no blob in window " << i;
    if (left)
      EXPECT_LT(column, 16.0) << i;
    else
      EXPECT_GT(column, 16.0) << i;
    for (int8_t v : w.occupancy) EXPECT_TRUE(v == 0 || v == 100 || v == -1);
    EXPECT_GE(w.tau[0], 0.5f);
    EXPECT_LE(w.tau[0], 6.0f);
    std::vector<float> expected(8);
    SyntheticDeltas(left ? 1 : -1, w.tau[0] - 3.0f, 4, expected.data());
    EXPECT_EQ(w.deltas, expected) << i;
  }
}

TEST(SyntheticWindows, FullyDeterminedByTheSeed) {
  const data::WindowShape shape{2, 2, 16, 16};
  const auto a = MakeSyntheticWindows(shape, 3, 1), b = MakeSyntheticWindows(shape, 3, 1),
             c = MakeSyntheticWindows(shape, 3, 2);
  data::Window wa, wb, wc;
  a.Get(2, &wa);
  b.Get(2, &wb);
  c.Get(2, &wc);
  EXPECT_EQ(wa.rgb, wb.rgb);
  EXPECT_EQ(wa.occupancy, wb.occupancy);
  EXPECT_EQ(wa.tau, wb.tau);
  EXPECT_NE(wa.rgb, wc.rgb);
  EXPECT_THROW(MakeSyntheticWindows(shape, 0, 1), Error);
  EXPECT_THROW(MakeSyntheticWindows({2, 2, 2, 16}, 1, 1), Error);
}

TEST(SyntheticDeltas, ForwardDependsOnTauSidewaysOnTheSide) {
  float d[4];
  SyntheticDeltas(1, 0.0f, 2, d);
  EXPECT_FLOAT_EQ(d[0], 0.05f);
  EXPECT_FLOAT_EQ(d[1], 0.03f);
  EXPECT_FLOAT_EQ(d[2], 0.05f);
  SyntheticDeltas(-1, 0.5f, 2, d);
  EXPECT_FLOAT_EQ(d[0], 0.055f);
  EXPECT_FLOAT_EQ(d[3], -0.03f);
  SyntheticDeltas(1, 7.0f, 1, d);  // clamped to u = 1
  EXPECT_FLOAT_EQ(d[0], 0.06f);
  SyntheticDeltas(1, -7.0f, 1, d);  // clamped to u = -1
  EXPECT_FLOAT_EQ(d[0], 0.04f);
}

}  // namespace
}  // namespace g2p::model
