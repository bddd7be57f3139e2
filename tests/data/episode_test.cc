#include "g2p/data/episode.h"

#include <gtest/gtest.h>

#include <string>

#include "data_test_support.h"
#include "g2p_test_support.h"

namespace g2p::data {
namespace {

using test_support::ErrorOf;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(EpisodeTest, LengthDurationAndName) {
  Episode e = MakeEpisode(42, 31, "left", "train");
  EXPECT_EQ(e.length(), 31);
  EXPECT_NEAR(e.duration_s(), 3.0, 1e-12);  // 30 intervals of dt = 0.1 s
  EXPECT_EQ(e.name(), "demo_42");
  e.dt = 0.2;
  EXPECT_NEAR(e.duration_s(), 6.0, 1e-12);
  EXPECT_EQ(Episode{}.length(), 0);
  EXPECT_EQ(Episode{}.duration_s(), 0.0);
  Episode one = MakeEpisode(0, 1, "left", "train");
  EXPECT_EQ(one.duration_s(), 0.0);
}

TEST(EpisodeTest, ValidateAcceptsAConsistentEpisodeWithOrWithoutPerson) {
  Episode e = MakeEpisode(3, 5, "circle", "valid");
  EXPECT_EQ(ErrorOf([&] { e.Validate(); }), "<no error>");
  e.person.clear();  // the privileged track is optional
  EXPECT_EQ(ErrorOf([&] { e.Validate(); }), "<no error>");
}

TEST(EpisodeTest, ValidateNamesTheEpisodeAndTheField) {
  const Episode good = MakeEpisode(7, 4, "left", "train");
  auto error = [&](auto edit) {
    Episode e = good;
    edit(e);
    return ErrorOf([&] { e.Validate(); });
  };
  EXPECT_TRUE(Contains(error([](Episode& e) { e.pose.clear(); }), "demo_7: no samples"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.pose.push_back(1.0); }), "not a multiple of 3"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.grid_size = 0; }), "grid_size must be > 0"));
  const std::string rgb = error([](Episode& e) { e.rgb.pop_back(); });
  EXPECT_TRUE(Contains(rgb, "demo_7: obs/rgb has 767 values, expected 768 for T = 4")) << rgb;
  EXPECT_TRUE(Contains(error([](Episode& e) { e.occupancy.push_back(0); }), "obs/occupancy"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.goal.pop_back(); }), "obs/goal"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.actions.resize(2); }), "actions has 2 values"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.person.resize(3); }), "person has 3 values"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.split = "test"; }),
                       "split must be train or valid, got 'test'"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.gesture.clear(); }), "gesture is empty"));
}

TEST(EpisodeTest, AppendChannelsBuildsOneTrackPerChannel) {
  const Episode e = WithChannels(MakeEpisode(2, 3, "left", "train"));
  ASSERT_EQ(e.channels.size(), 2u);
  EXPECT_EQ(e.channels[0].name, "speed");
  EXPECT_EQ(e.channels[0].dim, 2);
  EXPECT_EQ(e.channels[0].mirror, (std::vector<float>{1.f, -1.f}));
  EXPECT_EQ(e.channels[0].values, (std::vector<float>{0, 0, 1, -1, 2, -2}));
  EXPECT_EQ(e.channels[1].mirror, (std::vector<float>{1.f}));  // unset: +1
  EXPECT_EQ(e.channels[1].values, (std::vector<float>{20, 21, 22}));
  EXPECT_EQ(ErrorOf([&] { e.Validate(); }), "<no error>");
}

TEST(EpisodeTest, ChannelsThatChangeOrDoNotFitAreErrors) {
  Episode e = MakeEpisode(4, 2, "left", "train");
  const float one = 1.f, two[2] = {1.f, 2.f};
  std::vector<Channel> a, b;
  SetChannel(&a, "bump", std::span<const float>(&one, 1));
  SetChannel(&b, "bump", two);
  e.AppendChannels(a);
  EXPECT_TRUE(Contains(ErrorOf([&] { e.AppendChannels(b); }), "channel 0 is 'bump' (2 values)"));
  EXPECT_TRUE(Contains(ErrorOf([&] { e.AppendChannels({}); }), "0 channels at sample 1"));
  // one sample of two: the track is short
  EXPECT_TRUE(Contains(ErrorOf([&] { e.Validate(); }),
                       "demo_4: obs/bump has 1 values, expected 2 for T = 2 and dim 1"));
  e.AppendChannels(a);
  EXPECT_EQ(ErrorOf([&] { e.Validate(); }), "<no error>");
  Episode twice = e;
  twice.channels.push_back(e.channels[0]);
  EXPECT_TRUE(Contains(ErrorOf([&] { twice.Validate(); }), "the channel appears twice"));
  Episode reserved = e;
  reserved.channels[0].name = "pose";
  EXPECT_TRUE(Contains(ErrorOf([&] { reserved.Validate(); }), "'pose' is reserved"));
  Episode signs = e;
  signs.channels[0].mirror = {0.5f};
  EXPECT_TRUE(Contains(ErrorOf([&] { signs.Validate(); }), "mirror signs must be +1 or -1"));
}

}  // namespace
}  // namespace g2p::data
