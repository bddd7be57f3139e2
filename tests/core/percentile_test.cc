#include "g2p/core/percentile.h"

#include <gtest/gtest.h>

#include <vector>

namespace g2p {
namespace {

TEST(Percentile, EmptyIsZeroAndOneValueIsEveryQuantile) {
  EXPECT_EQ(Percentile({}, 0.5), 0.0);
  EXPECT_EQ(Percentile({7.5}, 0.0), 7.5);
  EXPECT_EQ(Percentile({7.5}, 0.99), 7.5);
}

TEST(Percentile, NearestRankOfASortedCopy) {
  const std::vector<double> v = {9, 1, 5, 3, 7};  // sorted: 1 3 5 7 9
  EXPECT_EQ(Percentile(v, 0.5), 5.0) << "the median";
  EXPECT_EQ(Percentile(v, 0.0), 1.0);
  EXPECT_EQ(Percentile(v, 1.0), 9.0) << "the maximum";
  EXPECT_EQ(Percentile(v, 0.25), 3.0);
  EXPECT_EQ(Percentile(v, 0.3), 3.0) << "rank 0.3 * 4 = 1.2 rounds to 1";
  EXPECT_EQ(Percentile(v, 0.4), 5.0) << "rank 1.6 rounds to 2";
  EXPECT_EQ(v, (std::vector<double>{9, 1, 5, 3, 7})) << "the input is not reordered";
  // an even count: rank (n - 1) q rounded half up
  EXPECT_EQ(Percentile({4, 1, 3, 2}, 0.5), 3.0);  // rank 1.5 -> 2
  EXPECT_EQ(Percentile({4, 1, 3, 2}, 0.49), 2.0);  // rank 1.47 -> 1
}

TEST(Percentile, QuantileIsClampedToZeroOne) {
  const std::vector<double> v = {2, -1, 8};
  EXPECT_EQ(Percentile(v, -0.5), -1.0);
  EXPECT_EQ(Percentile(v, 3.0), 8.0);
  std::vector<double> many(1000);
  for (int i = 0; i < 1000; ++i) many[i] = 999 - i;
  EXPECT_EQ(Percentile(many, 0.99), 989.0);  // rank 989.01 -> 989
}

}  // namespace
}  // namespace g2p
