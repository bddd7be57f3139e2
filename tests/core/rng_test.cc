#include "g2p/core/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace g2p {
namespace {

TEST(Rng, SameSeedSameNumbers) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    EXPECT_NE(x, c.NextU64());
  }
}

TEST(Rng, KnownFirstValuesAreStable) {
  // pins the generator: a change here changes every dataset, so it must be deliberate
  Rng rng(0);
  EXPECT_EQ(rng.NextU64(), 0x99ec5f36cb75f2b4ull);
}

TEST(Rng, StreamsAreIndependentOfParentUse) {
  Rng a = Rng::Stream(7, "participant", 3);
  Rng b = Rng::Stream(7, "participant", 3);
  EXPECT_EQ(a.NextU64(), b.NextU64());
  EXPECT_NE(Rng::Stream(7, "participant", 3).NextU64(), Rng::Stream(7, "participant", 4).NextU64());
  EXPECT_NE(Rng::Stream(7, "participant", 3).NextU64(), Rng::Stream(7, "trial", 3).NextU64());
  EXPECT_NE(Rng::Stream(7, "participant", 3).NextU64(), Rng::Stream(8, "participant", 3).NextU64());
}

TEST(Rng, UniformAndNormalMoments) {
  Rng rng(5);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform(2.0, 4.0);
    ASSERT_GE(u, 2.0);
    ASSERT_LT(u, 4.0);
    su += u;
    const double z = rng.Normal(1.0, 2.0);
    sn += z;
    sn2 += z * z;
  }
  EXPECT_NEAR(su / n, 3.0, 0.01);
  EXPECT_NEAR(sn / n, 1.0, 0.02);
  EXPECT_NEAR(sn2 / n - (sn / n) * (sn / n), 4.0, 0.05);
}

TEST(Rng, UniformIntCoversInclusiveRange) {
  Rng rng(9);
  std::vector<int> counts(5, 0);
  for (int i = 0; i < 50000; ++i) ++counts[rng.UniformInt(0, 4)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
  EXPECT_EQ(rng.UniformInt(3, 3), 3);
}

TEST(Rng, ShuffleIsAPermutationAndSeeded) {
  std::vector<int> a(20), b;
  for (int i = 0; i < 20; ++i) a[i] = i;
  b = a;
  Rng r1(11), r2(11);
  r1.Shuffle(a.begin(), a.end());
  r2.Shuffle(b.begin(), b.end());
  EXPECT_EQ(a, b);
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 20; ++i) EXPECT_EQ(sorted[i], i);
  EXPECT_NE(a[0] * 100 + a[1], 1);  // not the identity (fixed seed)
}

}  // namespace
}  // namespace g2p
