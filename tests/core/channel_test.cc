#include "g2p/core/channel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "g2p/core/error.h"
#include "g2p_test_support.h"

namespace g2p {
namespace {

using test_support::ErrorOf;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(ChannelTest, SetChannelAppendsThenReusesTheEntry) {
  std::vector<Channel> obs;
  const float a[2] = {1.f, 2.f}, m[2] = {1.f, -1.f};
  SetChannel(&obs, "odometry", a, m);
  const float bump = 0.f;
  SetChannel(&obs, "bumper", std::span<const float>(&bump, 1));
  ASSERT_EQ(obs.size(), 2u);
  const float* storage = obs[0].values.data();
  const float b[2] = {3.f, 4.f};
  SetChannel(&obs, "odometry", b);  // the same entry, the same storage: no allocation per step
  ASSERT_EQ(obs.size(), 2u);
  EXPECT_EQ(obs[0].values.data(), storage);
  EXPECT_EQ(obs[0].values, (std::vector<float>{3.f, 4.f}));
  EXPECT_EQ(obs[0].mirror, (std::vector<float>{1.f, -1.f}));  // kept from the first call
  ASSERT_NE(FindChannel(obs, "bumper"), nullptr);
  EXPECT_EQ(FindChannel(obs, "bumper")->values, (std::vector<float>{0.f}));
  EXPECT_EQ(FindChannel(obs, "imu"), nullptr);
}

TEST(ChannelTest, BadNamesSizesSignsAndValuesAreErrors) {
  std::vector<Channel> obs;
  const float one = 1.f, two[2] = {1.f, 2.f};
  const std::span<const float> v1(&one, 1);
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "", v1); }), "needs a name"));
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "occupancy", v1); }), "is reserved"));
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "a/b", v1); }), "letters, digits and '_'"));
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "2d", v1); }), "not starting with a digit"));
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "x", {}); }), "has no values"));
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "x", two, v1); }), "mirror has 1 signs for 2"));
  const float half[2] = {1.f, 0.5f};
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "x", two, half); }), "+1 or -1, got 0.5"));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "x", std::span<const float>(&nan, 1)); }),
                       "channel 'x' has a non-finite value"));
  SetChannel(&obs, "x", v1);
  EXPECT_TRUE(Contains(ErrorOf([&] { SetChannel(&obs, "x", two); }), "had 1 values, now 2"));
}

TEST(ChannelTest, MirrorSignsExpandsAnEmptyList) {
  EXPECT_EQ(MirrorSigns({}, 3, "t"), (std::vector<float>{1.f, 1.f, 1.f}));
  const float m[2] = {-1.f, 1.f};
  EXPECT_EQ(MirrorSigns(m, 2, "t"), (std::vector<float>{-1.f, 1.f}));
  EXPECT_TRUE(Contains(ErrorOf([&] { MirrorSigns(m, 3, "obs/x"); }), "obs/x: mirror has 2 signs"));
}

}  // namespace
}  // namespace g2p
